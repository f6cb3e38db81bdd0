#include "terminal_progress.h"

#include <unistd.h>

#include <csignal>
#include <cstdio>

namespace accrete::app {

TerminalProgress::TerminalProgress(bool enabled) : enabled_(enabled && ::isatty(STDERR_FILENO)) {}

TerminalProgress::~TerminalProgress() {
  clear();
}

void TerminalProgress::clear() {
  if (drawn_) {
    std::fputs("\r\033[2K", stderr);
    std::fflush(stderr);
    drawn_ = false;
  }
}

void TerminalProgress::onChange(std::string_view stage, double fraction, bool finished) {
  if (!enabled_)
    return;
  const auto now = std::chrono::steady_clock::now();
  if (!finished && fraction > 0.0 && now - lastDraw_ < std::chrono::milliseconds(50))
    return;
  lastDraw_ = now;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth + 0.5);
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i)
    bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = '\0';
  std::fprintf(stderr, "\r\033[2K%-10.*s [%s] %3d%%", static_cast<int>(stage.size()), stage.data(),
               bar, static_cast<int>(fraction * 100.0 + 0.5));
  std::fflush(stderr);
  drawn_ = true;
}

namespace {

core::Progress* gSignalTarget = nullptr;

extern "C" void onSignal(int signal) {
  if (gSignalTarget && !gSignalTarget->cancelRequested()) {
    gSignalTarget->cancel(); // a lock-free atomic store: safe in a handler
    return;
  }
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

} // namespace

CancelOnSignal::CancelOnSignal(core::Progress& progress) {
  gSignalTarget = &progress;
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

CancelOnSignal::~CancelOnSignal() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  gSignalTarget = nullptr;
}

} // namespace accrete::app
