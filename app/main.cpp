#include "commands.h"

#include "accrete/core/errors.h"
#include "accrete/core/version.h"

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace accrete;
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    const app::CommandLine cl = app::parseCommandLine(args);
    switch (cl.command) {
    case app::Command::Help:
      std::fputs(app::usage().c_str(), stdout);
      return app::kExitOk;
    case app::Command::Version:
      std::printf("accrete %s\n", core::kVersion);
      return app::kExitOk;
    case app::Command::Plan:
      return app::runPlan(cl);
    case app::Command::Render:
      return app::runRender(cl);
    case app::Command::Verify:
      return app::runVerify(cl);
    case app::Command::Gui:
      return app::runGui(cl);
    }
  } catch (const core::Error& e) {
    app::printError(e.describe());
    return app::kExitInput;
  } catch (const core::Cancelled&) {
    app::printError("cancelled");
    return app::kExitCancelled;
  } catch (const std::bad_alloc&) {
    app::printError("out of memory (try a larger --nozzle or a lower --max-voxels)");
    return app::kExitInternal;
  } catch (const core::InternalError& e) {
    app::printError(e.what());
    return app::kExitInternal;
  } catch (const std::exception& e) {
    app::printError(std::string("internal error: ") + e.what());
    return app::kExitInternal;
  }
  return app::kExitInternal;
}
