#include "run_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace accrete::test {

namespace {

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

bool isStageLine(const std::string& line) {
  static const std::regex stage("accrete: [a-z_]+ done in [0-9]+\\.[0-9]{2} s");
  return std::regex_match(line, stage);
}

} // namespace

std::vector<std::string> ProcessResult::errLines() const {
  std::vector<std::string> lines = linesOf(err);
  lines.erase(std::remove_if(lines.begin(), lines.end(), isStageLine), lines.end());
  return lines;
}

std::vector<std::string> ProcessResult::stageLines() const {
  std::vector<std::string> lines = linesOf(err);
  lines.erase(std::remove_if(lines.begin(), lines.end(),
                             [](const std::string& l) { return !isStageLine(l); }),
              lines.end());
  return lines;
}

std::vector<std::string> ProcessResult::outLines() const {
  return linesOf(out);
}

std::string readFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

ProcessResult runProcess(const std::string& program, const std::vector<std::string>& args,
                         const std::filesystem::path& cwd,
                         const std::function<bool()>& interruptWhen) {
  static int counter = 0;
  const std::filesystem::path base =
      std::filesystem::temp_directory_path() /
      ("accrete-run-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  const std::string outPath = base.string() + ".out", errPath = base.string() + ".err";
  const pid_t pid = ::fork();
  if (pid < 0)
    throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0)
      ::_exit(126);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const std::string& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  if (interruptWhen) {
    bool sent = false;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
      if (!sent && interruptWhen()) {
        ::kill(pid, SIGINT);
        sent = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  } else {
    ::waitpid(pid, &status, 0);
  }
  ProcessResult r;
  if (WIFEXITED(status))
    r.exitCode = WEXITSTATUS(status);
  if (WIFSIGNALED(status))
    r.signal = WTERMSIG(status);
  r.out = readFileBytes(outPath);
  r.err = readFileBytes(errPath);
  std::filesystem::remove(outPath);
  std::filesystem::remove(errPath);
  return r;
}

} // namespace accrete::test
