#include "commands.h"
#include "gui/inspector.h"

namespace accrete::app {

int runGui(const CommandLine& cl) {
  return runInspector(cl);
}

} // namespace accrete::app
