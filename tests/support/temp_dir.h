#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace accrete::test {

// A fresh empty folder under the system's temporary folder, removed with everything in it by
// the destructor.
class TempDir {
public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // How many files and folders it holds.
  size_t entryCount() const;

private:
  std::filesystem::path path_;
};

// The names of what `dir` holds, sorted.
std::vector<std::string> entries(const std::filesystem::path& dir);

} // namespace accrete::test
