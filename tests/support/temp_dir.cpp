#include "temp_dir.h"

#include <unistd.h>

#include <algorithm>
#include <iterator>

namespace accrete::test {

TempDir::TempDir(const std::string& tag) {
  static int counter = 0;
  path_ =
      std::filesystem::temp_directory_path() /
      ("accrete-test-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

size_t TempDir::entryCount() const {
  return size_t(std::distance(std::filesystem::directory_iterator(path_),
                              std::filesystem::directory_iterator()));
}

std::vector<std::string> entries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

} // namespace accrete::test
