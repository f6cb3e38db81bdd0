#pragma once
// What the fuzz targets share: each input is handed to a reader as the file it would read.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

namespace accrete::fuzz {

// Writes the input to `name` in this process's own temporary folder (created on first use,
// reused for every input) and returns its path. The readers take paths, as the planner's
// inputs and a plan folder's files are files.
std::filesystem::path writeInput(const uint8_t* data, size_t size, std::string_view name);

// This process's temporary folder: a plan folder for the folder readers.
const std::filesystem::path& inputFolder();

} // namespace accrete::fuzz
