#pragma once

#include <chrono>

namespace accrete::core {

// Peak resident memory of this process in MiB since start or since the last resetPeakMemory().
double peakMemoryMb();
// Current resident memory in MiB.
double currentMemoryMb();
// Restarts the peak at the current resident size (Linux: /proc/self/clear_refs), so that each
// stage can report its own peak. Returns false where that is not supported.
bool resetPeakMemory();

class Stopwatch {
public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

private:
  std::chrono::steady_clock::time_point start_;
};

} // namespace accrete::core
