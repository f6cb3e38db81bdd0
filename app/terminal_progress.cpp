#include "terminal_progress.h"

#include <unistd.h>

#include <csignal>
#include <cstdio>

namespace accrete::app {

TerminalProgress::TerminalProgress(bool enabled)
    : enabled_(enabled), terminal_(::isatty(STDERR_FILENO)) {}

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
  if (!terminal_) {
    if (stage != stage_) {
      stage_ = std::string(stage);
      stageStart_ = now;
    }
    if (finished) {
      const double seconds = std::chrono::duration<double>(now - stageStart_).count();
      std::fprintf(stderr, "accrete: %.*s done in %.2f s\n", static_cast<int>(stage.size()),
                   stage.data(), seconds);
      std::fflush(stderr);
      stage_.clear();
    }
    return;
  }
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

CancelAfter::CancelAfter(core::Progress& progress, double seconds) : progress_(progress) {
  thread_ = std::thread([this, seconds] {
    std::unique_lock<std::mutex> lock(mutex_);
    if (wake_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return done_; }))
      return;
    stage_ = progress_.stage();
    expired_ = true;
    progress_.cancel();
  });
}

CancelAfter::~CancelAfter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::string CancelAfter::stage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stage_;
}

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
