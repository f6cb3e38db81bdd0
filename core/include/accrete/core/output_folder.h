#pragma once

#include <filesystem>
#include <string_view>

namespace accrete::core {

// Throws Error unless `target` can become an output folder: its parent must exist, and an
// existing target must be a folder holding report.json (an earlier result), so that no other
// file or folder of the user's is ever replaced. `retry` ends the message of a target that is
// in the way ("choose another --out" on the command line).
void checkOutputFolder(const std::filesystem::path& target,
                       std::string_view retry = "choose another --out");

// An output folder written all at once: files go into a hidden sibling folder, which replaces
// the target only on commit(). A run that fails or is cancelled leaves the target as it was.
class StagingFolder {
public:
  // Checks `target` (checkOutputFolder) before any work is done and creates the hidden
  // sibling. Throws Error otherwise.
  explicit StagingFolder(std::filesystem::path target,
                         std::string_view retry = "choose another --out");
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }

  // Puts the staged folder in place of the target (an earlier result is removed).
  void commit();

private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

} // namespace accrete::core
