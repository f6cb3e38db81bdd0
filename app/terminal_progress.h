#pragma once

#include "accrete/core/progress.h"

#include <chrono>
#include <string>

namespace accrete::app {

// A progress bar on stderr, drawn only when stderr is a terminal so that logs and error
// output stay clean. Ctrl-C cancels the running stage through the same object.
class TerminalProgress : public core::Progress {
public:
  explicit TerminalProgress(bool enabled);
  ~TerminalProgress() override;

  // Erases the bar, so that what is printed next starts on a clean line.
  void clear();

protected:
  void onChange(std::string_view stage, double fraction, bool finished) override;

private:
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point lastDraw_{};
};

// Routes SIGINT and SIGTERM to progress->cancel() while alive; a second signal ends the process.
class CancelOnSignal {
public:
  explicit CancelOnSignal(core::Progress& progress);
  ~CancelOnSignal();
};

} // namespace accrete::app
