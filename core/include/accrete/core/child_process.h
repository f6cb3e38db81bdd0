#pragma once

// Library work that a damaged input can crash, abort or loop forever in (assimp's readers,
// CGAL's repair of a self-intersecting mesh, both found by fuzzing) runs in a child process of
// its own: what it cannot survive becomes an error naming the input, never the end of the
// planner or of the window with the user's work in it, and a cancel stops it.

#include "accrete/core/errors.h"

#include <csignal>
#include <cstdint>
#include <functional>
#include <new>
#include <string>
#include <vector>

namespace accrete::core {

class Progress;

// "Segmentation fault", "Aborted".
std::string signalName(int signal);

// One end of the pipe between the child and us: whole buffers, retried on short writes; a read
// wakes every 100 ms to honour a cancel. Every call is false at an early end.
class ChildPipe {
public:
  ChildPipe(int fd, const Progress* progress) : fd_(fd), progress_(progress) {}

  bool write(const void* data, size_t size);
  bool read(void* data, size_t size);

  template <class T>
  bool writeVector(const std::vector<T>& v) {
    const uint64_t n = v.size();
    return write(&n, sizeof n) && write(v.data(), n * sizeof(T));
  }
  // Refuses more than `maxBytes` (16 GB unless told) before allocating.
  template <class T>
  bool readVector(std::vector<T>& v, uint64_t maxBytes = uint64_t(1) << 34) {
    uint64_t n = 0;
    if (!read(&n, sizeof n) || n > maxBytes / sizeof(T))
      return false;
    v.resize(size_t(n));
    return read(v.data(), size_t(n) * sizeof(T));
  }
  bool writeText(const std::string& text) {
    return writeVector(std::vector<char>(text.begin(), text.end()));
  }
  bool readText(std::string& text) {
    std::vector<char> bytes;
    if (!readVector(bytes, uint64_t(1) << 20))
      return false;
    text.assign(bytes.begin(), bytes.end());
    return true;
  }

private:
  int fd_;
  const Progress* progress_;
};

struct ChildLimits {
  // Bytes the child may allocate beyond what this process holds when it forks (RLIMIT_DATA);
  // 0 leaves it unbounded.
  uint64_t memoryBudget = 0;
  // Seconds of processor time the child may use (RLIMIT_CPU), so that work which never ends on
  // a damaged input ends without a cancel; 0 leaves it unbounded.
  uint64_t cpuSeconds = 0;
};

// How the child ended, once the parent side has read what it sent.
struct ChildEnd {
  bool complete = false; // both sides' bodies returned true
  int signal = 0;        // the signal that ended the child, 0 when it exited
};

// Forks; the child, quiet (stderr to /dev/null) and with the default handlers of the crash
// signals, runs `child` on the pipe's write end and exits; we run `parent` on the read end and
// wait for the child. A cancel in `parent` (Cancelled) kills and reaps the child before it
// leaves. Throws Error(`file`) when no child can be started.
ChildEnd runChild(const std::function<bool(ChildPipe&)>& child,
                  const std::function<bool(ChildPipe&)>& parent, const ChildLimits& limits,
                  const Progress* progress, const std::string& file);

// Runs `compute` in a child and returns its result, sent by `send(result, pipe)` and read back
// by `receive(pipe, result)`. What `compute` throws is thrown here as the same kind (Error,
// LibraryError, bad_alloc; any other Error, RepairableError included, as Error); a crash is
// LibraryError("<library> crashed <doing> (<signal>)"), running out of `limits.cpuSeconds`
// LibraryError("<library> did not finish <doing> within N s of processor time (is it damaged?)"),
// any other early end LibraryError("<library>'s process ended early while <doing>"), where `doing`
// reads "reading it", "repairing it".
template <class Result, class Compute, class Send, class Receive>
Result computeInChild(Compute&& compute, Send&& send, Receive&& receive, const char* library,
                      const char* doing, const ChildLimits& limits, const Progress* progress,
                      const std::string& file = {}) {
  char status = 0;
  std::string message;
  Result result{};
  const ChildEnd end = runChild(
      [&](ChildPipe& pipe) {
        char sent = 'K';
        std::string text;
        Result r{};
        try {
          r = compute();
        } catch (const LibraryError& e) {
          sent = 'L';
          text = e.what();
        } catch (const Error& e) {
          sent = 'E';
          text = e.what();
        } catch (const std::bad_alloc&) {
          sent = 'M';
        } catch (const std::exception& e) {
          sent = 'L';
          text = std::string(library) + " failed " + doing + ": " + e.what();
        }
        return pipe.write(&sent, 1) && (sent == 'K' ? send(r, pipe) : pipe.writeText(text));
      },
      [&](ChildPipe& pipe) {
        return pipe.read(&status, 1) &&
               (status == 'K' ? receive(pipe, result) : pipe.readText(message));
      },
      limits, progress, file);
  if (end.signal == SIGXCPU)
    throw LibraryError(std::string(library) + " did not finish " + doing + " within " +
                           std::to_string(limits.cpuSeconds) +
                           " s of processor time (is it damaged?)",
                       file);
  if (end.signal != 0)
    throw LibraryError(
        std::string(library) + " crashed " + doing + " (" + signalName(end.signal) + ")", file);
  if (!end.complete)
    throw LibraryError(std::string(library) + "'s process ended early while " + doing, file);
  switch (status) {
  case 'K':
    return result;
  case 'M':
    throw std::bad_alloc();
  case 'L':
    throw LibraryError(message, file);
  default:
    throw Error(message, file);
  }
}

} // namespace accrete::core
