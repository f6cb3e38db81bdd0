#pragma once

#include "cli_options.h"

#include <filesystem>

namespace accrete::app {

enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,     // a bug: an invariant broke
  kExitInput = 2,        // bad input file or options
  kExitEnvironment = 3,  // no display, no EGL device
  kExitVerifyFailed = 4, // a plan written in full that breaks a check of verify
  kExitTimeLimit = 5,    // --time-limit reached: nothing written
  kExitCancelled = 130,  // Ctrl-C
};

int runPlan(const CommandLine& cl);
int runRender(const CommandLine& cl);
int runGui(const CommandLine& cl);
int runVerify(const CommandLine& cl);

// The bundled default model (assets/), found next to the binary's source tree or install.
std::filesystem::path defaultModelPath();

// Where `accrete plan MODEL` writes without --out (and the window's first export folder):
// MODEL's stem + ".accrete" in the working folder.
std::filesystem::path defaultOutputFolder(const std::filesystem::path& model);

// Prints "accrete: error: <message>" as one line on stderr.
void printError(const std::string& message);

} // namespace accrete::app
