// Work that a library may crash or loop forever in runs in a child process: its result comes
// back whole, what it throws comes back as the same kind of error, a crash is an error naming
// the library, and a cancel stops a child that never ends.
#include "accrete/core/child_process.h"
#include "accrete/core/errors.h"
#include "accrete/core/progress.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <numeric>
#include <thread>

using namespace accrete;

namespace {

auto sendInts = [](const std::vector<int>& v, core::ChildPipe& pipe) {
  return pipe.writeVector(v);
};
auto receiveInts = [](core::ChildPipe& pipe, std::vector<int>& v) { return pipe.readVector(v); };

// No child is left behind, running or unreaped.
bool noChildLeft() {
  int status = 0;
  return ::waitpid(-1, &status, WNOHANG) < 0 && errno == ECHILD;
}

} // namespace

TEST(ChildProcess, TheResultComesBackWhole) {
  const std::vector<int> got = core::computeInChild<std::vector<int>>(
      [] {
        std::vector<int> v(3'000'000); // more than a pipe holds at once
        std::iota(v.begin(), v.end(), 0);
        return v;
      },
      sendInts, receiveInts, "lib", "computing it", {}, nullptr);
  ASSERT_EQ(got.size(), 3'000'000u);
  EXPECT_EQ(got.front(), 0);
  EXPECT_EQ(got[1234567], 1234567);
  EXPECT_EQ(got.back(), 2'999'999);
  EXPECT_TRUE(noChildLeft());
}

TEST(ChildProcess, WhatTheWorkThrowsComesBackAsTheSameKind) {
  try {
    core::computeInChild<std::vector<int>>(
        []() -> std::vector<int> { throw core::Error("cannot read mesh: bad face"); }, sendInts,
        receiveInts, "lib", "reading it", {}, nullptr, "part.obj");
    FAIL() << "no error";
  } catch (const core::LibraryError&) {
    FAIL() << "an Error came back as a LibraryError";
  } catch (const core::Error& e) {
    EXPECT_STREQ(e.what(), "cannot read mesh: bad face");
    EXPECT_EQ(e.file(), "part.obj");
  }
  EXPECT_THROW(core::computeInChild<std::vector<int>>(
                   []() -> std::vector<int> { throw core::LibraryError("CGAL could not x"); },
                   sendInts, receiveInts, "lib", "reading it", {}, nullptr),
               core::LibraryError);
  EXPECT_TRUE(noChildLeft());
}

TEST(ChildProcess, ACrashIsAnErrorNamingTheLibraryAndTheSignal) {
  try {
    core::computeInChild<std::vector<int>>([]() -> std::vector<int> { std::abort(); }, sendInts,
                                           receiveInts, "assimp", "reading it", {}, nullptr,
                                           "part.ply");
    FAIL() << "no error";
  } catch (const core::LibraryError& e) {
    EXPECT_STREQ(e.what(), "assimp crashed reading it (Aborted)");
    EXPECT_EQ(e.file(), "part.ply");
  }
  EXPECT_TRUE(noChildLeft());
}

TEST(ChildProcess, ACancelStopsAChildThatNeverEnds) {
  core::Progress progress;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    progress.cancel();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(core::computeInChild<std::vector<int>>(
                   []() -> std::vector<int> {
                     for (;;)
                       ::pause();
                   },
                   sendInts, receiveInts, "lib", "reading it", {}, &progress),
               core::Cancelled);
  canceller.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 5.0);
  EXPECT_TRUE(noChildLeft()); // killed and reaped on the way out
}

TEST(ChildProcess, WorkThatNeverEndsIsStoppedAtItsProcessorTime) {
  core::ChildLimits limits;
  limits.cpuSeconds = 1;
  try {
    core::computeInChild<std::vector<int>>(
        []() -> std::vector<int> {
          volatile uint64_t n = 0;
          for (;;)
            n = n + 1;
        },
        sendInts, receiveInts, "assimp", "reading it", limits, nullptr, "part.obj");
    FAIL() << "no error";
  } catch (const core::LibraryError& e) {
    EXPECT_STREQ(e.what(),
                 "assimp did not finish reading it within 1 s of processor time (is it damaged?)");
  }
  EXPECT_TRUE(noChildLeft());
}
