#pragma once

#include <filesystem>

namespace accrete::core {

// An output folder written all at once: files go into a hidden sibling folder, which replaces
// the target only on commit(). A run that fails or is cancelled leaves the target as it was.
class StagingFolder {
public:
  // Checks that `target` can be written before any work is done: its parent must exist, and
  // an existing target must be a folder holding report.json (an earlier result), so that no
  // other folder of the user's is ever replaced. Throws Error otherwise.
  explicit StagingFolder(std::filesystem::path target);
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
