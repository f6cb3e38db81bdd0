#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace accrete::test {

struct ProcessResult {
  int exitCode = -1; // -1 when killed by a signal
  int signal = 0;    // the signal that ended it, or 0
  std::string out;
  std::string err;

  // stderr's lines but the progress lines a stage prints as it ends when stderr is not a
  // terminal ("accrete: load done in 0.01 s"), which stageLines gives.
  std::vector<std::string> errLines() const;
  std::vector<std::string> stageLines() const;
  std::vector<std::string> outLines() const;
};

// The whole content of a file; empty when it cannot be read.
std::string readFileBytes(const std::filesystem::path& path);

// Runs program with args in cwd, stdin closed, and collects its output. With interruptWhen
// set, it is polled every 10 ms while the program runs and SIGINT is sent once it returns true.
ProcessResult runProcess(const std::string& program, const std::vector<std::string>& args,
                         const std::filesystem::path& cwd = {},
                         const std::function<bool()>& interruptWhen = {});

} // namespace accrete::test
