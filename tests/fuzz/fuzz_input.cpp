#include "fuzz_input.h"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace accrete::fuzz {

namespace {
std::filesystem::path folder;
}

const std::filesystem::path& inputFolder() {
  return folder;
}

std::filesystem::path writeInput(const uint8_t* data, size_t size, std::string_view name) {
  if (folder.empty()) {
    folder = std::filesystem::temp_directory_path() / ("accrete-fuzz-" + std::string(name));
    std::filesystem::remove_all(folder);
    std::filesystem::create_directories(folder);
  }
  const std::filesystem::path path = folder / std::string(name);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f)
    std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size)
    std::abort();
  std::fclose(f);
  return path;
}

} // namespace accrete::fuzz
