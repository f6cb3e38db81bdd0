#pragma once

#include "accrete/core/progress.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace accrete::app {

// Progress on stderr: on a terminal a bar; otherwise (a log, a batch job) one line per stage as
// it ends, "accrete: surfaces done in 4.77 s", with no escape codes, so that a slow stage can
// be told from a stuck one. Nothing when not enabled. Ctrl-C cancels the running stage through
// the same object.
class TerminalProgress : public core::Progress {
public:
  explicit TerminalProgress(bool enabled);
  ~TerminalProgress() override;

  // Erases the bar, so that what is printed next starts on a clean line.
  void clear();

protected:
  void onChange(std::string_view stage, double fraction, bool finished) override;

private:
  bool enabled_, terminal_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point lastDraw_{}, stageStart_{};
  std::string stage_;
};

// Cancels `progress` once `seconds` have passed (--time-limit), from a thread of its own, and
// remembers the stage it stopped.
class CancelAfter {
public:
  CancelAfter(core::Progress& progress, double seconds);
  ~CancelAfter();
  bool expired() const { return expired_.load(); }
  std::string stage() const;

private:
  core::Progress& progress_;
  std::atomic<bool> expired_{false};
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::string stage_;
  std::thread thread_;
};

// Routes SIGINT and SIGTERM to progress->cancel() while alive; a second signal ends the process.
class CancelOnSignal {
public:
  explicit CancelOnSignal(core::Progress& progress);
  ~CancelOnSignal();
};

} // namespace accrete::app
