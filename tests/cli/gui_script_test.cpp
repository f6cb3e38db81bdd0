// Scripted GUI sessions (`accrete gui MODEL --script FILE`) under a private Xvfb: the window,
// panels included, after setting parameters, waiting for the plan and its verification,
// stepping to its failures and choosing views, compared with the goldens in tests/cli/golden/;
// and the failures `failure next|previous` move to are those of the exported report.json, in
// its order. First, without a display, a script that misuses the verify overlay's commands is
// one line naming the file and line. Exits 77 (skipped) without xvfb-run.
//   accrete_gui_script_test <golden-dir> <failure-dir>
#include "golden.h"
#include "run_process.h"
#include "temp_dir.h"

#include "accrete/render/image.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

using namespace accrete;

namespace {

// What the window prints for the `index`th failure of the failing checks (check order, then
// each check's locations), as report.json's verify section gives them; empty when there is no
// such failure. The value is left out: the report rounds it.
std::string failureLine(const nlohmann::json& verify, int index) {
  int total = 0;
  for (const auto& name : verify["failed"])
    total += int(verify["checks"][name.get<std::string>()]["locations"].size());
  int at = 0;
  for (const auto& name : verify["failed"]) {
    const nlohmann::json& locations = verify["checks"][name.get<std::string>()]["locations"];
    if (index >= at + int(locations.size())) {
      at += int(locations.size());
      continue;
    }
    const nlohmann::json& l = locations[size_t(index - at)];
    return "failure " + std::to_string(index + 1) + " of " + std::to_string(total) + ": " +
           name.get<std::string>() + ", sample " + std::to_string(l.value("sample", int64_t(-1))) +
           ", layer " + std::to_string(l["layer"].get<int>()) + ": " +
           l["what"].get<std::string>() + " (value ";
  }
  return {};
}

// A script with `line` as its second line fails before any window opens, with `error`.
int badScript(const std::string& line, const std::string& error) {
  test::TempDir dir("badscript");
  std::ofstream(dir / "bad.txt") << "wait\n" << line << "\n";
  const test::ProcessResult r = test::runProcess(
      ACCRETE_BINARY, {"gui", std::string(ACCRETE_ASSETS) + "/hook.stl", "--script", "bad.txt"},
      dir.path());
  const std::vector<std::string> expected = {"accrete: error: bad.txt: line 2: " + error};
  const bool ok = r.exitCode == 2 && r.errLines() == expected;
  std::printf("%-4s '%s' is one line: %s", ok ? "ok" : "FAIL", line.c_str(), r.err.c_str());
  return ok ? 0 : 1;
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: accrete_gui_script_test GOLDEN_DIR FAILURE_DIR\n");
    return 2;
  }
  const int badScripts = badScript("failure sideways", "'failure' expects next or previous") +
                         badScript("failure", "'failure' takes 1 argument(s)") +
                         badScript("failures maybe", "'failures' expects on or off");
  if (badScripts != 0)
    return 1;
  const std::string xvfbRun = ACCRETE_XVFB_RUN;
  if (xvfbRun.empty() || !std::filesystem::exists(xvfbRun)) {
    std::printf("skipped: xvfb-run is not installed\n");
    return 77;
  }
  const std::filesystem::path goldens = argv[1], failures = argv[2];
  test::TempDir dir("script");
  // The layers of the governed growth (whose plan of the default model verify finds failures
  // in; the default growth's holds every check); Δf raised, the growing field cut open; the
  // robot mid-print; back to the default Δf, its spirals at the first failure the verification
  // finds (then round to the last), and that plan exported (last: its message names a temporary
  // folder).
  std::ofstream(dir / "session.txt") << "timings off  # reproducible panels\n"
                                        "set strategy pg-sp-gcfa\n"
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
                                        "set delta-f 1\n"
                                        "wait\n"
                                        "view spirals\n"
                                        "clip off\n"
                                        "failures on\n"
                                        "failure next\n"
                                        "screenshot failures.png\n"
                                        "failure previous\n"
                                        "failure previous\n"
                                        "export out\n"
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
  auto check = [&](bool ok, const std::string& what) {
    std::printf("%-4s %s\n", ok ? "ok" : "FAIL", what.c_str());
    failed += ok ? 0 : 1;
  };
  // The export holds the verification the window stepped through.
  const nlohmann::json report =
      nlohmann::json::parse(test::readFileBytes(dir / "out" / "report.json"), nullptr, false);
  const bool verified =
      !report.is_discarded() && report.contains("verify") && !report["verify"]["failed"].empty();
  check(verified, "the export has failing checks");
  if (verified) {
    const nlohmann::json& verify = report["verify"];
    int total = 0;
    for (const auto& name : verify["failed"])
      total += int(verify["checks"][name.get<std::string>()]["locations"].size());
    const std::string first = failureLine(verify, 0), last = failureLine(verify, total - 1);
    check(r.out.find("script: line 20: " + first) != std::string::npos,
          "'failure next' moved to the first failure: " + first);
    check(r.out.find("script: line 22: " + last) != std::string::npos,
          "'failure previous' went round to the last: " + last);
    check(r.out.find("script: line 23: " + failureLine(verify, total - 2)) != std::string::npos,
          "and then to the one before it");
  }
  for (const char* name : {"layers", "failures", "field", "robot"}) {
    const std::string golden = std::string("gui_hook_") + name + ".png";
    const int c = golden::compareWithGolden(render::readPng(dir / (std::string(name) + ".png")),
                                            goldens / golden, failures);
    std::printf("%-24s %s\n", golden.c_str(), c == 0 ? "ok" : "DIFFERS");
    failed += c;
  }
  return failed == 0 ? 0 : 1;
}
