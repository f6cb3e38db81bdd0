#include "accrete/core/errors.h"

#include <string>

namespace accrete::core {

void failAssertion(const char* condition, const char* message, const char* file, int line) {
  std::string text("internal error: ");
  text += message;
  text += " (";
  text += condition;
  text += ") at ";
  text += file;
  text += ':';
  text += std::to_string(line);
  throw InternalError(text);
}

} // namespace accrete::core
