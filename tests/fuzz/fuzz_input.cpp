#include "fuzz_input.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace accrete::fuzz {

const std::filesystem::path& inputFolder() {
  static const std::filesystem::path folder = [] {
    std::filesystem::path p =
        std::filesystem::temp_directory_path() / ("accrete-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    // The folder goes with the process; libFuzzer ends through exit() when it stops cleanly.
    std::atexit([] { std::filesystem::remove_all(inputFolder()); });
    return p;
  }();
  return folder;
}

std::filesystem::path writeInput(const uint8_t* data, size_t size, std::string_view name) {
  const std::filesystem::path path = inputFolder() / std::string(name);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f)
    std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size)
    std::abort();
  std::fclose(f);
  return path;
}

} // namespace accrete::fuzz
