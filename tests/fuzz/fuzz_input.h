#pragma once
// What the fuzz targets share: each input is handed to a reader as the file it would read.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

namespace accrete::fuzz {

// Writes the input to `name` in the target's temporary folder (accrete-fuzz-NAME in the temporary
// directory, created on first use and reused for every input and every run: libFuzzer ends
// without running exit handlers, so a folder per process would be left behind each time) and
// returns its path. The readers take paths, as the planner's inputs and a plan folder's files
// are files. One process per target at a time.
std::filesystem::path writeInput(const uint8_t* data, size_t size, std::string_view name);

// The folder writeInput wrote the last input to: a plan folder for the folder readers.
const std::filesystem::path& inputFolder();

} // namespace accrete::fuzz
