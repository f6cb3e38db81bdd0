#include "accrete/core/output_folder.h"

#include "accrete/core/errors.h"

#include <unistd.h>

#include <atomic>
#include <cstring>
#include <string>
#include <system_error>

namespace accrete::core {

namespace {

std::filesystem::path sibling(const std::filesystem::path& target, const char* tag) {
  static std::atomic<int> counter{0};
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on a chain of string additions.
  std::string name(".");
  name += target.filename().string();
  name += '.';
  name += tag;
  name += '-';
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(counter++);
  return target.parent_path() / name;
}

std::filesystem::path trimmedTarget(std::filesystem::path target) {
  if (target.filename().empty()) // "out/" names the folder "out"
    target = target.parent_path();
  return target;
}

} // namespace

void checkOutputFolder(const std::filesystem::path& target, std::string_view retry) {
  const std::string name = target.string();
  const std::filesystem::path folder = trimmedTarget(target);
  if (folder.empty())
    throw Error("no output folder given");
  const std::filesystem::path parent =
      folder.has_parent_path() ? folder.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec))
    throw Error("output folder's parent does not exist", name);
  if (std::filesystem::exists(folder, ec)) {
    if (!std::filesystem::is_directory(folder, ec))
      throw Error("exists and is not a folder; " + std::string(retry), name);
    if (!std::filesystem::exists(folder / "report.json", ec))
      throw Error("exists and is not an accrete output folder; " + std::string(retry), name);
  }
}

StagingFolder::StagingFolder(std::filesystem::path target, std::string_view retry)
    : target_(trimmedTarget(target)) {
  checkOutputFolder(target, retry);
  const std::string name = target.string();
  std::error_code ec;
  staging_ = sibling(target_, "tmp");
  if (!std::filesystem::create_directory(staging_, ec) || ec)
    throw Error("cannot create output folder: " + ec.message(), name);
}

StagingFolder::~StagingFolder() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);
  }
}

void StagingFolder::commit() {
  const std::string name = target_.string();
  std::error_code ec;
  std::filesystem::path previous;
  if (std::filesystem::exists(target_, ec)) {
    previous = sibling(target_, "old");
    std::filesystem::rename(target_, previous, ec);
    if (ec)
      throw Error("cannot replace the earlier result: " + ec.message(), name);
  }
  std::filesystem::rename(staging_, target_, ec);
  if (ec) {
    if (!previous.empty())
      std::filesystem::rename(previous, target_, ec);
    throw Error("cannot move the result into place", name);
  }
  committed_ = true;
  if (!previous.empty())
    std::filesystem::remove_all(previous, ec);
}

} // namespace accrete::core
