#include "accrete/core/progress.h"

#include "accrete/core/errors.h"

#include <algorithm>

namespace accrete::core {

void Progress::beginStage(std::string_view name) {
  checkCancel();
  std::lock_guard lock(mutex_);
  stage_ = name;
  fraction_.store(0.0, std::memory_order_relaxed);
  lastShown_ = 0.0;
  onChange(stage_, 0.0, false);
}

void Progress::update(double fraction) {
  checkCancel();
  fraction = std::clamp(fraction, 0.0, 1.0);
  // Stages report from worker threads in any order; keep the largest fraction seen.
  double seen = fraction_.load(std::memory_order_relaxed);
  while (fraction > seen && !fraction_.compare_exchange_weak(seen, fraction)) {
  }
  if (fraction - lastShown_ < 1.0 / 200.0)
    return;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || fraction - lastShown_ < 1.0 / 200.0)
    return;
  lastShown_ = fraction;
  onChange(stage_, fraction, false);
}

void Progress::endStage() {
  std::lock_guard lock(mutex_);
  fraction_.store(1.0, std::memory_order_relaxed);
  lastShown_ = 1.0;
  onChange(stage_, 1.0, true);
}

void Progress::checkCancel() const {
  if (cancelRequested())
    throw Cancelled();
}

std::string Progress::stage() const {
  std::lock_guard lock(mutex_);
  return stage_;
}

} // namespace accrete::core
