#pragma once

#include <cstdint>
#include <filesystem>
#include <utility>
#include <vector>

namespace accrete::render {

// An 8-bit RGB image, rows top first, no padding: rgb.size() == 3 * width * height.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;

  Image() = default;
  Image(int width, int height); // black
  Image(int width, int height, std::vector<uint8_t> rgb)
      : width(width), height(height), rgb(std::move(rgb)) {}

  bool empty() const { return width == 0 || height == 0; }
  uint8_t* pixel(int x, int y) { return rgb.data() + 3 * (size_t(y) * width + x); }
  const uint8_t* pixel(int x, int y) const { return rgb.data() + 3 * (size_t(y) * width + x); }

  bool operator==(const Image&) const = default;
};

// Writes a PNG. The bytes go to a temporary file in the same folder that is renamed over path
// once complete, so path is never left partial and is untouched when writing fails. The same
// image always gives the same bytes. Throws core::Error naming the file.
void writePng(const Image& image, const std::filesystem::path& path);

// Reads a PNG (or any image OpenCV reads) as 8-bit RGB. Throws core::Error naming the file.
Image readPng(const std::filesystem::path& path);

struct ImageDiff {
  bool sizeMismatch = false;    // the images differ in size; the figures below are then 255/1
  int maxChannelDifference = 0; // the largest |actual - expected| over all channels
  int64_t differingPixels = 0;  // pixels with a channel differing by more than the tolerance
  double differingFraction = 0; // differingPixels / pixel count
  // The expected image faded to grey, with differing pixels in red (brighter = larger); empty
  // on a size mismatch.
  Image diff;

  bool identical() const { return !sizeMismatch && maxChannelDifference == 0; }
};

// Compares two images channel by channel. A pixel differs when any of its channels differs by
// more than perChannelTolerance.
ImageDiff compareImages(const Image& actual, const Image& expected, int perChannelTolerance);

} // namespace accrete::render
