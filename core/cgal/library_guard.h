#pragma once

// CGAL's failures (a violated precondition, corefinement meeting an intersection it does not
// handle) as core::LibraryError, in our words, so that no library exception leaves a stage.

#include "accrete/core/errors.h"

#include <new>
#include <string>

namespace accrete::core::cgal {

// One line of CGAL's multi-line message ("CGAL ERROR: ...\nExpr: ...\nFile: ...").
inline std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n')
      c = ' ';
  while (!text.empty() && text.back() == ' ')
    text.pop_back();
  return text;
}

// Runs `work`; what CGAL throws becomes LibraryError("CGAL could not <task>: <its message>").
template <class Work>
auto guarded(const char* task, Work&& work) -> decltype(work()) {
  try {
    return work();
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw LibraryError(std::string("CGAL could not ") + task + ": " + oneLine(e.what()));
  }
}

} // namespace accrete::core::cgal
