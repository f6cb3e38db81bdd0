#pragma once

#include "accrete/render/image.h"

#include <filesystem>

namespace accrete::golden {

// How far a rendering may stray from its golden image. Small but nonzero, so that a golden
// made on llvmpipe still passes on another driver with slightly different rasterisation.
struct GoldenTolerance {
  int perChannel = 3;                  // a channel may differ by this much without counting
  double maxDifferingFraction = 0.002; // fraction of pixels allowed to differ beyond that
};

// True when ACCRETE_UPDATE_GOLDENS=1 is set: compareWithGolden then (re)writes goldens.
bool updateGoldensRequested();

// Compares actual with the PNG at golden. Returns 0 when it matches within tolerance, 1 when
// not (or when the golden is missing): then actual and a diff image are written into
// failureDir as <golden stem>.actual.png / .diff.png and their paths printed to stderr. With
// ACCRETE_UPDATE_GOLDENS=1 it writes actual to golden instead and returns 0.
int compareWithGolden(const render::Image& actual, const std::filesystem::path& golden,
                      const std::filesystem::path& failureDir, GoldenTolerance tolerance = {});

} // namespace accrete::golden
