#pragma once

#include "../cli_options.h"

namespace accrete::app {

// The inspection window: the plan's views over the shared renderer, the parameters that drive
// a background re-plan, and the figures of each stage. Returns the process exit code.
int runInspector(const CommandLine& cl);

} // namespace accrete::app
