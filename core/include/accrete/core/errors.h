#pragma once

#include <stdexcept>
#include <string>

namespace accrete::core {

// A problem with what the user gave us (a file, an option, a limit). The command line prints
// "accrete: error: <file>: <message>" and exits with code 2; the GUI shows it in a banner.
class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message, std::string file = {})
      : std::runtime_error(message), file_(std::move(file)) {}

  // The file the problem is about; empty when the caller should name the model.
  const std::string& file() const { return file_; }

  // "<file>: <message>", or the message alone when no file is known.
  std::string describe() const { return file_.empty() ? what() : file_ + ": " + what(); }

private:
  std::string file_;
};

// A defect of the model's mesh that --repair addresses (holes, edges of three faces, faces
// turned against their neighbours, shells crossing).
class RepairableError : public Error {
public:
  using Error::Error;
};

// A library (CGAL, assimp, OpenCV) that failed on what it was given: reported as a problem of
// the input, in our words, with the stage it happened in.
class LibraryError : public Error {
public:
  using Error::Error;
};

// Thrown from a stage when its Progress was asked to cancel; nothing it computed is kept.
class Cancelled : public std::runtime_error {
public:
  Cancelled() : std::runtime_error("cancelled") {}
};

// A broken internal invariant: a bug in accrete, never a user error.
class InternalError : public std::logic_error {
public:
  using std::logic_error::logic_error;
};

[[noreturn]] void failAssertion(const char* condition, const char* message, const char* file,
                                int line);

} // namespace accrete::core

#define ACCRETE_ASSERT(condition, message)                                                         \
  do {                                                                                             \
    if (!(condition))                                                                              \
      ::accrete::core::failAssertion(#condition, message, __FILE__, __LINE__);                     \
  } while (false)
