#pragma once

#include <atomic>
#include <mutex>
#include <string>
#include <string_view>

namespace accrete::core {

// Progress of a long computation, reported by stages and observed by the CLI bar or the GUI.
// Stages call update() from any thread; it throws Cancelled once cancel() has been requested,
// so a stage stops at its next report without further checks of its own.
class Progress {
public:
  virtual ~Progress() = default;

  // Starts a named stage ("load", "voxelize", ...); fraction restarts at 0.
  void beginStage(std::string_view name);
  // Reports the fraction [0, 1] of the current stage done. Thread-safe. Throws Cancelled.
  void update(double fraction);
  // Marks the current stage finished.
  void endStage();

  // Asks the running stage to stop; safe from any thread or a signal handler.
  void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelRequested() const { return cancelled_.load(std::memory_order_relaxed); }
  // Throws Cancelled when a cancel was requested.
  void checkCancel() const;

  std::string stage() const;
  double fraction() const { return fraction_.load(std::memory_order_relaxed); }

protected:
  // Called under a lock when a stage starts, advances by at least 1/200, or ends.
  virtual void onChange(std::string_view stage, double fraction, bool finished) {}

private:
  std::atomic<bool> cancelled_{false};
  std::atomic<double> fraction_{0.0};
  mutable std::mutex mutex_;
  std::string stage_;
  double lastShown_ = -1.0;
};

// Null-safe helpers for stages that take an optional Progress*.
inline void reportProgress(Progress* progress, double fraction) {
  if (progress)
    progress->update(fraction);
}
inline void checkCancel(const Progress* progress) {
  if (progress)
    progress->checkCancel();
}

} // namespace accrete::core
