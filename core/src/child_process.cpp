#include "accrete/core/child_process.h"

#include "accrete/core/progress.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace accrete::core {

namespace {

// The process's data segment and private mappings (VmData), which RLIMIT_DATA bounds; 0 when
// /proc does not say.
uint64_t dataBytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmData:", 0) == 0)
      return uint64_t(std::strtoull(line.c_str() + 7, nullptr, 10)) * 1024;
  return 0;
}

} // namespace

std::string signalName(int signal) {
  const char* name = ::strsignal(signal);
  return name != nullptr ? name : "signal " + std::to_string(signal);
}

bool ChildPipe::write(const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return false;
    p += n;
    size -= size_t(n);
  }
  return true;
}

bool ChildPipe::read(void* data, size_t size) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    pollfd wait{fd_, POLLIN, 0};
    const int ready = ::poll(&wait, 1, 100);
    checkCancel(progress_);
    if (ready == 0 || (ready < 0 && errno == EINTR))
      continue;
    if (ready < 0)
      return false;
    const ssize_t n = ::read(fd_, p, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return false;
    p += n;
    size -= size_t(n);
  }
  return true;
}

ChildEnd runChild(const std::function<bool(ChildPipe&)>& child,
                  const std::function<bool(ChildPipe&)>& parent, const ChildLimits& limits,
                  const Progress* progress, const std::string& file) {
  int fds[2];
  if (::pipe(fds) != 0)
    throw Error(std::string("cannot start a process: ") + std::strerror(errno), file);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int saved = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw Error(std::string("cannot start a process: ") + std::strerror(saved), file);
  }
  if (pid == 0) {
    ::close(fds[0]);
    // Quiet and plain: a library's assertion text is not ours to print, and a crash here is
    // reported by the parent, not by the handlers this process inherited.
    for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGXCPU})
      ::signal(sig, SIG_DFL);
    if (const int null = ::open("/dev/null", O_WRONLY); null >= 0)
      ::dup2(null, STDERR_FILENO);
    if (limits.memoryBudget > 0)
      if (const uint64_t held = dataBytes(); held > 0) {
        const rlimit limit{rlim_t(held + limits.memoryBudget), rlim_t(held + limits.memoryBudget)};
        ::setrlimit(RLIMIT_DATA, &limit);
      }
    if (limits.cpuSeconds > 0) { // SIGXCPU at the soft limit, SIGKILL at the hard one
      const rlimit limit{rlim_t(limits.cpuSeconds), rlim_t(limits.cpuSeconds + 2)};
      ::setrlimit(RLIMIT_CPU, &limit);
    }
    ChildPipe pipe(fds[1], nullptr);
    bool sent = false;
    try {
      sent = child(pipe);
    } catch (...) { // the body reports what it can; anything else is a failed child
    }
    ::_exit(sent ? 0 : 1);
  }

  ::close(fds[1]);
  struct Reaper { // the child is always waited for, also when a cancel unwinds from here
    pid_t pid;
    int fd;
    int status = 0;
    bool reaped = false;
    int wait() {
      ::close(fd);
      fd = -1;
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      reaped = true;
      return status;
    }
    ~Reaper() {
      if (!reaped) {
        ::kill(pid, SIGKILL);
        wait();
      }
    }
  } reaper{pid, fds[0]};

  ChildPipe pipe(fds[0], progress);
  const bool received = parent(pipe);
  if (!received) // what is left of a failed exchange is not waited for
    ::kill(pid, SIGKILL);
  const int how = reaper.wait();
  ChildEnd end;
  if (WIFSIGNALED(how) && (received || WTERMSIG(how) != SIGKILL))
    end.signal = WTERMSIG(how);
  end.complete = received && WIFEXITED(how) && WEXITSTATUS(how) == 0;
  return end;
}

} // namespace accrete::core
