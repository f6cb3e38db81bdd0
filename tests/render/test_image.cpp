#include "accrete/core/errors.h"
#include "accrete/render/image.h"

#include "golden.h"

#include <gtest/gtest.h>

#include "temp_dir.h"
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace {

using accrete::render::compareImages;
using accrete::render::Image;
namespace fs = std::filesystem;

Image gradient(int width, int height) {
  Image image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      uint8_t* p = image.pixel(x, y);
      p[0] = uint8_t(x * 255 / std::max(1, width - 1));
      p[1] = uint8_t(y * 255 / std::max(1, height - 1));
      p[2] = uint8_t((x + y) % 256);
    }
  return image;
}

std::vector<char> bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ImageCompare, IdenticalImages) {
  const Image a = gradient(32, 16);
  const auto diff = compareImages(a, a, 0);
  EXPECT_TRUE(diff.identical());
  EXPECT_EQ(diff.maxChannelDifference, 0);
  EXPECT_EQ(diff.differingPixels, 0);
  EXPECT_EQ(diff.differingFraction, 0.0);
  EXPECT_EQ(diff.diff.width, 32);
}

TEST(ImageCompare, ToleranceAndCounts) {
  const Image expected = gradient(20, 10);
  Image actual = expected;
  actual.pixel(3, 4)[1] = uint8_t(actual.pixel(3, 4)[1] ^ 0x0a);             // differs by 10
  actual.pixel(7, 2)[2] = uint8_t(std::min(255, actual.pixel(7, 2)[2] + 2)); // differs by <= 2

  const auto strict = compareImages(actual, expected, 0);
  EXPECT_EQ(strict.maxChannelDifference, 10);
  EXPECT_EQ(strict.differingPixels, 2);
  EXPECT_DOUBLE_EQ(strict.differingFraction, 2.0 / 200.0);
  EXPECT_FALSE(strict.identical());

  const auto loose = compareImages(actual, expected, 5);
  EXPECT_EQ(loose.maxChannelDifference, 10);
  EXPECT_EQ(loose.differingPixels, 1);
  // The differing pixel is red in the diff image, the others grey.
  EXPECT_GE(loose.diff.pixel(3, 4)[0], 128);
  EXPECT_EQ(loose.diff.pixel(3, 4)[1], 0);
  EXPECT_EQ(loose.diff.pixel(0, 0)[0], loose.diff.pixel(0, 0)[1]);

  EXPECT_EQ(compareImages(actual, expected, 10).differingPixels, 0);
}

TEST(ImageCompare, SizeMismatch) {
  const auto diff = compareImages(gradient(10, 10), gradient(10, 11), 255);
  EXPECT_TRUE(diff.sizeMismatch);
  EXPECT_EQ(diff.differingFraction, 1.0);
  EXPECT_FALSE(diff.identical());
}

TEST(Png, RoundTripAndDeterministicBytes) {
  accrete::test::TempDir dir("image");
  const Image image = gradient(37, 23); // odd width: no row padding assumptions
  const fs::path a = dir.path() / "a.png", b = dir.path() / "b.png";
  accrete::render::writePng(image, a);
  accrete::render::writePng(image, b);
  EXPECT_EQ(accrete::render::readPng(a), image);
  EXPECT_EQ(bytes(a), bytes(b));
  EXPECT_EQ(dir.entryCount(), 2u); // no temporary files left behind
}

TEST(Png, ReplacesAnExistingFile) {
  accrete::test::TempDir dir("image");
  const fs::path path = dir.path() / "image.png";
  accrete::render::writePng(gradient(8, 8), path);
  accrete::render::writePng(gradient(16, 4), path);
  EXPECT_EQ(accrete::render::readPng(path).width, 16);
  EXPECT_EQ(dir.entryCount(), 1u);
}

TEST(Png, FailureLeavesTheTargetUntouched) {
  accrete::test::TempDir dir("image");
  // A non-empty directory cannot be replaced by a file: the rename fails after the write.
  const fs::path target = dir.path() / "taken.png";
  fs::create_directories(target / "inside");
  EXPECT_THROW(accrete::render::writePng(gradient(8, 8), target), accrete::core::Error);
  EXPECT_TRUE(fs::is_directory(target / "inside"));
  EXPECT_EQ(dir.entryCount(), 1u); // the temporary file is gone

  try {
    accrete::render::writePng(gradient(8, 8), dir.path() / "missing" / "x.png");
    FAIL();
  } catch (const accrete::core::Error& e) {
    EXPECT_NE(e.file().find("x.png"), std::string::npos);
  }
  EXPECT_THROW(accrete::render::writePng(Image(), dir.path() / "empty.png"), accrete::core::Error);
  EXPECT_FALSE(fs::exists(dir.path() / "empty.png"));
}

TEST(Png, ReadErrorsNameTheFile) {
  accrete::test::TempDir dir("image");
  const fs::path junk = dir.path() / "junk.png";
  std::ofstream(junk) << "not a png";
  try {
    accrete::render::readPng(junk);
    FAIL();
  } catch (const accrete::core::Error& e) {
    EXPECT_EQ(e.file(), junk.string());
  }
  EXPECT_THROW(accrete::render::readPng(dir.path() / "none.png"), accrete::core::Error);
}

TEST(Golden, MatchMismatchAndMissing) {
  accrete::test::TempDir dir("image");
  ::unsetenv("ACCRETE_UPDATE_GOLDENS");
  const Image image = gradient(40, 30);
  const fs::path golden = dir.path() / "goldens" / "scene.png";
  const fs::path failures = dir.path() / "failures";

  // Missing golden: a failure that still writes the actual image.
  EXPECT_EQ(accrete::golden::compareWithGolden(image, golden, failures), 1);
  EXPECT_TRUE(fs::exists(failures / "scene.actual.png"));

  ::setenv("ACCRETE_UPDATE_GOLDENS", "1", 1);
  EXPECT_TRUE(accrete::golden::updateGoldensRequested());
  EXPECT_EQ(accrete::golden::compareWithGolden(image, golden, failures), 0);
  ::unsetenv("ACCRETE_UPDATE_GOLDENS");
  EXPECT_TRUE(fs::exists(golden));

  EXPECT_EQ(accrete::golden::compareWithGolden(image, golden, failures), 0);

  Image changed = image;
  for (int x = 0; x < 40; ++x)
    changed.pixel(x, 5)[0] = uint8_t(255 - changed.pixel(x, 5)[0]);
  fs::remove_all(failures);
  EXPECT_EQ(accrete::golden::compareWithGolden(changed, golden, failures), 1);
  EXPECT_TRUE(fs::exists(failures / "scene.actual.png"));
  EXPECT_TRUE(fs::exists(failures / "scene.diff.png"));
  // One row of 30 is 3.3 % of the pixels: within a looser tolerance it passes.
  EXPECT_EQ(accrete::golden::compareWithGolden(changed, golden, failures, {255, 0.0}), 0);
  EXPECT_EQ(accrete::golden::compareWithGolden(changed, golden, failures, {3, 0.05}), 0);
}

} // namespace
