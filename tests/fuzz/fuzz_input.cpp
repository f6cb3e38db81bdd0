#include "fuzz_input.h"

#include <sanitizer/common_interface_defs.h>

#include <cstdio>
#include <cstdlib>
#include <pthread.h>
#include <string>

namespace accrete::fuzz {

namespace {

std::filesystem::path folder;

// assimp's reading and CGAL's repair run in child processes (child_process.h), whose death is an
// error the parent reports, not a finding. libFuzzer's death callback, inherited by a child,
// would write the input out as a crash of its own: the child forgets it.
[[maybe_unused]] const int forgetDeathInChild =
    pthread_atfork(nullptr, nullptr, [] { __sanitizer_set_death_callback(nullptr); });

} // namespace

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
