#include "accrete/render/image.h"

#include "accrete/core/errors.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace accrete::render {
namespace {

// Views of Image as OpenCV matrices (no copy; OpenCV's channel order is BGR).
cv::Mat asMat(Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC3, image.rgb.data());
}
cv::Mat asMat(const Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.rgb.data()));
}

std::filesystem::path temporaryBeside(const std::filesystem::path& path) {
  // Unique per process and call, hidden, in the same folder so that rename is atomic. (Built by
  // appending: GCC 12 warns falsely about "." + std::string.)
  static std::atomic<unsigned> counter{0};
  std::string name(1, '.');
  name += path.filename().string();
  name += '.';
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(counter++);
  name += ".tmp";
  return path.parent_path() / name;
}

} // namespace

Image::Image(int width, int height)
    : width(width), height(height), rgb(size_t(3) * size_t(width) * size_t(height), 0) {}

void writePng(const Image& image, const std::filesystem::path& path) {
  const std::string file = path.string();
  if (image.empty() || image.rgb.size() != size_t(3) * image.width * image.height)
    throw core::Error("cannot write an empty or inconsistent image", file);

  std::vector<uint8_t> bytes;
  try {
    cv::Mat bgr;
    cv::cvtColor(asMat(image), bgr, cv::COLOR_RGB2BGR);
    // Fixed encoder settings: the same pixels always give the same bytes.
    const std::vector<int> parameters = {cv::IMWRITE_PNG_COMPRESSION, 6, cv::IMWRITE_PNG_STRATEGY,
                                         cv::IMWRITE_PNG_STRATEGY_DEFAULT};
    if (!cv::imencode(".png", bgr, bytes, parameters))
      throw core::Error("PNG encoding failed", file);
  } catch (const cv::Exception& e) {
    throw core::LibraryError("OpenCV could not encode the PNG: " + e.msg, file);
  }

  const std::filesystem::path temporary = temporaryBeside(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out)
      throw core::Error("cannot create a file in " +
                            (path.has_parent_path() ? path.parent_path().string() : "."),
                        file);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw core::Error("writing the PNG failed (disk full?)", file);
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw core::Error("cannot replace the file: " + error.message(), file);
  }
}

Image readPng(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path))
    throw core::Error("no such image file", file);
  try {
    cv::Mat bgr = cv::imread(file, cv::IMREAD_COLOR);
    if (bgr.empty())
      throw core::Error("not a readable image", file);
    if (bgr.depth() != CV_8U)
      bgr.convertTo(bgr, CV_8U);
    Image image(bgr.cols, bgr.rows);
    cv::Mat rgb = asMat(image);
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    return image;
  } catch (const cv::Exception& e) {
    throw core::LibraryError("OpenCV could not read the image: " + e.msg, file);
  }
}

ImageDiff compareImages(const Image& actual, const Image& expected, int perChannelTolerance) {
  ImageDiff result;
  if (actual.width != expected.width || actual.height != expected.height) {
    result.sizeMismatch = true;
    result.maxChannelDifference = 255;
    result.differingPixels = std::max<int64_t>(int64_t(actual.width) * actual.height,
                                               int64_t(expected.width) * expected.height);
    result.differingFraction = 1.0;
    return result;
  }
  if (actual.empty())
    return result;

  const cv::Mat a = asMat(actual), e = asMat(expected);
  // NORM_INF, not PSNR: PSNR of identical images is a finite 361 and hides single-pixel faults.
  result.maxChannelDifference = int(cv::norm(a, e, cv::NORM_INF));

  cv::Mat difference;
  cv::absdiff(a, e, difference);
  cv::Mat perPixel; // the largest channel difference of each pixel
  cv::Mat channels[3];
  cv::split(difference, channels);
  cv::max(channels[0], channels[1], perPixel);
  cv::max(perPixel, channels[2], perPixel);
  const cv::Mat differing = perPixel > perChannelTolerance;
  result.differingPixels = cv::countNonZero(differing);
  result.differingFraction =
      double(result.differingPixels) / (double(actual.width) * actual.height);

  // Expected faded to a light grey, differing pixels in red from 128 (barely) to 255.
  result.diff = Image(actual.width, actual.height);
  for (int y = 0; y < actual.height; ++y) {
    const uint8_t* exp = expected.pixel(0, y);
    const uint8_t* diff = perPixel.ptr<uint8_t>(y);
    const uint8_t* mask = differing.ptr<uint8_t>(y);
    uint8_t* out = result.diff.pixel(0, y);
    for (int x = 0; x < actual.width; ++x, exp += 3, out += 3) {
      if (mask[x]) {
        out[0] = uint8_t(128 + diff[x] / 2);
        out[1] = 0;
        out[2] = 0;
      } else {
        const int grey = (int(exp[0]) + exp[1] + exp[2]) / 3;
        out[0] = out[1] = out[2] = uint8_t(160 + grey * 3 / 8);
      }
    }
  }
  return result;
}

} // namespace accrete::render
