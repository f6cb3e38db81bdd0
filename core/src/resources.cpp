#include "accrete/core/resources.h"

#include <sys/resource.h>

#include <fstream>
#include <string>

namespace accrete::core {

namespace {

// A "Name:   1234 kB" line of /proc/self/status, in MiB; negative when absent.
double statusField(const char* field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  const std::string prefix = std::string(field) + ":";
  while (std::getline(status, line))
    if (line.rfind(prefix, 0) == 0)
      return std::stod(line.substr(prefix.size())) / 1024.0;
  return -1.0;
}

} // namespace

double peakMemoryMb() {
  const double hwm = statusField("VmHWM");
  if (hwm >= 0.0)
    return hwm;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

double currentMemoryMb() {
  return std::max(0.0, statusField("VmRSS"));
}

bool resetPeakMemory() {
  std::ofstream clear("/proc/self/clear_refs");
  if (!clear)
    return false;
  clear << "5";
  clear.flush();
  return static_cast<bool>(clear);
}

} // namespace accrete::core
