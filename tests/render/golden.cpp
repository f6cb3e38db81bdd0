#include "golden.h"

#include "accrete/core/errors.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace accrete::golden {
namespace {

std::filesystem::path failurePath(const std::filesystem::path& failureDir,
                                  const std::filesystem::path& golden, const char* suffix) {
  return failureDir / (golden.stem().string() + suffix);
}

} // namespace

bool updateGoldensRequested() {
  const char* value = std::getenv("ACCRETE_UPDATE_GOLDENS");
  return value && std::strcmp(value, "1") == 0;
}

int compareWithGolden(const render::Image& actual, const std::filesystem::path& golden,
                      const std::filesystem::path& failureDir, GoldenTolerance tolerance) {
  const std::string name = golden.filename().string();
  try {
    if (updateGoldensRequested()) {
      if (golden.has_parent_path())
        std::filesystem::create_directories(golden.parent_path());
      render::writePng(actual, golden);
      std::printf("updated golden %s\n", golden.string().c_str());
      return 0;
    }

    std::filesystem::create_directories(failureDir);
    const std::filesystem::path actualPath = failurePath(failureDir, golden, ".actual.png");
    if (!std::filesystem::exists(golden)) {
      render::writePng(actual, actualPath);
      std::fprintf(stderr,
                   "FAIL %s: golden %s is missing (run with ACCRETE_UPDATE_GOLDENS=1 to create "
                   "it)\n  actual: %s\n",
                   name.c_str(), golden.string().c_str(), actualPath.string().c_str());
      return 1;
    }

    const render::Image expected = render::readPng(golden);
    const render::ImageDiff diff = render::compareImages(actual, expected, tolerance.perChannel);
    const bool pass =
        !diff.sizeMismatch && diff.differingFraction <= tolerance.maxDifferingFraction;
    if (pass) {
      std::printf("ok   %s: max channel difference %d, %.4f%% of pixels beyond %d\n", name.c_str(),
                  diff.maxChannelDifference, 100.0 * diff.differingFraction, tolerance.perChannel);
      return 0;
    }

    render::writePng(actual, actualPath);
    if (diff.sizeMismatch) {
      std::fprintf(stderr, "FAIL %s: size %dx%d, golden is %dx%d\n  actual: %s\n", name.c_str(),
                   actual.width, actual.height, expected.width, expected.height,
                   actualPath.string().c_str());
      return 1;
    }
    const std::filesystem::path diffPath = failurePath(failureDir, golden, ".diff.png");
    render::writePng(diff.diff, diffPath);
    std::fprintf(stderr,
                 "FAIL %s: %.4f%% of pixels differ by more than %d (allowed %.4f%%), max channel "
                 "difference %d\n  actual: %s\n  diff:   %s\n  golden: %s\n",
                 name.c_str(), 100.0 * diff.differingFraction, tolerance.perChannel,
                 100.0 * tolerance.maxDifferingFraction, diff.maxChannelDifference,
                 actualPath.string().c_str(), diffPath.string().c_str(), golden.string().c_str());
    return 1;
  } catch (const core::Error& e) {
    std::fprintf(stderr, "FAIL %s: %s\n", name.c_str(), e.describe().c_str());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "FAIL %s: %s\n", name.c_str(), e.what());
    return 1;
  }
}

} // namespace accrete::golden
