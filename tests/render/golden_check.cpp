// accrete_golden_check <actual.png> <golden.png> <failure-dir> [per-channel] [max-fraction]
//
// The golden comparison as a command, for tests that render through the accrete command line:
// the same tolerance, failure images and ACCRETE_UPDATE_GOLDENS=1 behaviour as
// compareWithGolden. Exit 0 on match, 1 on mismatch, 2 on bad arguments or input.

#include "golden.h"

#include "accrete/core/errors.h"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  if (argc < 4 || argc > 6) {
    std::fprintf(stderr,
                 "usage: %s <actual.png> <golden.png> <failure-dir> [per-channel] "
                 "[max-fraction]\n",
                 argv[0]);
    return 2;
  }
  accrete::golden::GoldenTolerance tolerance;
  try {
    if (argc > 4)
      tolerance.perChannel = std::stoi(argv[4]);
    if (argc > 5)
      tolerance.maxDifferingFraction = std::stod(argv[5]);
  } catch (const std::exception&) {
    std::fprintf(stderr, "accrete_golden_check: error: bad tolerance\n");
    return 2;
  }
  accrete::render::Image actual;
  try {
    actual = accrete::render::readPng(argv[1]);
  } catch (const accrete::core::Error& e) {
    std::fprintf(stderr, "accrete_golden_check: error: %s\n", e.describe().c_str());
    return 2;
  }
  return accrete::golden::compareWithGolden(actual, argv[2], argv[3], tolerance);
}
