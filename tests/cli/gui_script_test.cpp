// Scripted GUI sessions (`accrete gui MODEL --script FILE`) under a private Xvfb: the window,
// panels included, after setting parameters, waiting for the plan and choosing views, compared
// with the goldens in tests/cli/golden/. Exits 77 (skipped) without xvfb-run.
//   accrete_gui_script_test <golden-dir> <failure-dir>
#include "golden.h"
#include "run_process.h"
#include "temp_dir.h"

#include "accrete/render/image.h"

#include <cstdio>
#include <fstream>

using namespace accrete;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: accrete_gui_script_test GOLDEN_DIR FAILURE_DIR\n");
    return 2;
  }
  const std::string xvfbRun = ACCRETE_XVFB_RUN;
  if (xvfbRun.empty() || !std::filesystem::exists(xvfbRun)) {
    std::printf("skipped: xvfb-run is not installed\n");
    return 77;
  }
  const std::filesystem::path goldens = argv[1], failures = argv[2];
  test::TempDir dir("script");
  // The layers of the default plan; Δf raised, the growing field cut open; the robot mid-print.
  std::ofstream(dir / "session.txt") << "timings off  # reproducible panels\n"
                                        "view layers\n"
                                        "wait\n"
                                        "layer 20\n"
                                        "screenshot layers.png\n"
                                        "set delta-f 2\n"
                                        "wait\n"
                                        "view field\n"
                                        "clip y 0\n"
                                        "screenshot field.png\n"
                                        "view robot\n"
                                        "sample 3000\n"
                                        "screenshot robot.png\n"
                                        "quit\n";
  const test::ProcessResult r =
      test::runProcess(xvfbRun,
                       {"-a", "-s", "-screen 0 1280x800x24", ACCRETE_BINARY, "gui",
                        std::string(ACCRETE_ASSETS) + "/hook.stl", "--script", "session.txt"},
                       dir.path());
  if (r.exitCode != 0) {
    std::fprintf(stderr, "the scripted session failed (%d): %s", r.exitCode, r.err.c_str());
    return 1;
  }
  std::printf("%s", r.out.c_str()); // its timings: how long each plan took to show
  int failed = 0;
  for (const char* name : {"layers", "field", "robot"}) {
    const std::string golden = std::string("gui_hook_") + name + ".png";
    const int c = golden::compareWithGolden(render::readPng(dir / (std::string(name) + ".png")),
                                            goldens / golden, failures);
    std::printf("%-24s %s\n", golden.c_str(), c == 0 ? "ok" : "DIFFERS");
    failed += c;
  }
  return failed == 0 ? 0 : 1;
}
