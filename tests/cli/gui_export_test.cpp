// The window's Open, drops and Export, through scripted sessions under a private Xvfb. A model
// opened (by `open`, or dropped through XDND) is planned from scratch and verified; its export
// holds every file `accrete plan` writes, byte for byte, and the same report.json but for what
// measures the run and the model's path. An export onto a file, or before the plan is
// complete, fails with one line and leaves everything as it was; a model that fails to load is
// one line, not a crash, and leaves the plan on screen. Exits 77 (skipped) without xvfb-run.
//   accrete_gui_export_test
#include "run_process.h"
#include "temp_dir.h"

#include "accrete/render/image.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

using namespace accrete;
using test::entries;

namespace {

const std::filesystem::path kModel = std::filesystem::path(ACCRETE_ASSETS) / "hook.stl";
const std::filesystem::path kData = ACCRETE_TEST_DATA;
// Everything `accrete plan` writes; report.json differs in its timings, memory and the model's
// path.
const std::vector<std::string> kOutputs = {"joints.csv",    "layers.ply",  "model.ply",
                                           "print.gcode",   "report.json", "robot.script",
                                           "toolpaths.csv", "voxels.ply"};

int failures = 0;

// `json` without what measures the run (seconds, peak memory), which no two runs share.
nlohmann::json withoutMeasurements(nlohmann::json json) {
  if (json.is_array())
    for (nlohmann::json& item : json)
      item = withoutMeasurements(std::move(item));
  if (!json.is_object())
    return json;
  for (auto it = json.begin(); it != json.end();) {
    const std::string& key = it.key();
    if (key == "seconds" || key.rfind("seconds_", 0) == 0 || key == "peak_rss_mb") {
      it = json.erase(it);
    } else {
      *it = withoutMeasurements(std::move(*it));
      ++it;
    }
  }
  return json;
}

void check(bool ok, std::string what) {
  while (!what.empty() && what.back() == '\n') // messages may end with a process's stderr
    what.pop_back();
  std::printf("%-4s %s\n", ok ? "ok" : "FAIL", what.c_str());
  failures += ok ? 0 : 1;
}

// Runs `command` (sh, with `args` as $1...) under a private Xvfb and reports the command's own
// exit status: xvfb-run's removal of its authority folder can fail while other servers come and
// go, and that is not what these tests are about.
test::ProcessResult underXvfb(const test::TempDir& dir, const std::string& command,
                              const std::vector<std::string>& args) {
  const std::string marker = "exit status ";
  std::vector<std::string> all = {"-a",      "-s", "-screen 0 1280x800x24",
                                  "/bin/sh", "-c", command + "\necho \"" + marker + "$?\"",
                                  "sh"};
  all.insert(all.end(), args.begin(), args.end());
  test::ProcessResult r = test::runProcess(ACCRETE_XVFB_RUN, all, dir.path());
  const size_t at = r.out.rfind(marker);
  r.exitCode = at == std::string::npos ? -1 : std::atoi(r.out.c_str() + at + marker.size());
  if (at != std::string::npos)
    r.out.erase(at);
  std::string err;
  for (const std::string& line : r.errLines())
    if (line.rfind("xvfb-run: ", 0) != 0)
      err += line + "\n";
  r.err = err;
  return r;
}

test::ProcessResult runSession(const test::TempDir& dir, const std::string& script,
                               const std::vector<std::string>& options = {}) {
  std::ofstream(dir / "session.txt") << script;
  std::vector<std::string> args = {ACCRETE_BINARY, "gui", kModel.string()};
  args.insert(args.end(), options.begin(), options.end());
  args.insert(args.end(), {"--script", "session.txt"});
  return underXvfb(dir, "\"$@\"", args);
}

// Open a copy of the default model (as a drop with a second, ignored file), export it, then
// export onto the screenshot just taken: the first export must equal `accrete plan`'s folder,
// the second must fail with one line and leave the screenshot alone.
void exportMatchesThePlanCommand() {
  test::TempDir dir("guiexport");
  std::filesystem::copy_file(kModel, dir / "part.stl");
  std::filesystem::copy_file(kModel, dir / "other.stl");
  const test::ProcessResult r = runSession(dir, "timings off\n"
                                                "open part.stl other.stl\n"
                                                "wait\n"
                                                "export out\n"
                                                "screenshot shot.png\n"
                                                "export shot.png\n");
  std::printf("%s", r.out.c_str());
  check(r.out.find("script: line 2: opened part.stl; ignored 1 more dropped file: other.stl\n") !=
            std::string::npos,
        "the second dropped file is said to be ignored");
  check(r.exitCode == 2, "the export onto a file ends the session with status 2 (got " +
                             std::to_string(r.exitCode) + ")");
  check(r.errLines() == std::vector<std::string>{"accrete: error: session.txt: line 6: shot.png: "
                                                 "exists and is not a folder; choose another "
                                                 "folder"},
        "the export onto a file is one line naming it: " + r.err);
  const render::Image shot = render::readPng(dir / "shot.png");
  check(shot.width == 1280 && shot.height == 800, "the file exported onto is still the screenshot");
  check(entries(dir.path()) ==
            std::vector<std::string>{"other.stl", "out", "part.stl", "session.txt", "shot.png"},
        "no staging folder or partial output is left beside them");
  if (!std::filesystem::is_directory(dir / "out")) {
    check(false, "the export wrote out/");
    return;
  }
  check(entries(dir / "out") == kOutputs, "the export holds every output of `accrete plan`");

  const test::ProcessResult plan = test::runProcess(
      ACCRETE_BINARY, {"plan", kModel.string(), "--out", "reference", "--quiet"}, dir.path());
  // The bundled model's plan breaks some of verify's checks (exit status 4): it is still written.
  check(plan.exitCode == 0 || plan.exitCode == 4, "accrete plan of the default model (status " +
                                                      std::to_string(plan.exitCode) +
                                                      "): " + plan.err);
  for (const std::string& name : kOutputs) {
    if (name == "report.json")
      continue;
    const std::string exported = test::readFileBytes(dir / "out" / name);
    check(!exported.empty() && exported == test::readFileBytes(dir / "reference" / name),
          name + " is byte-identical to accrete plan's");
  }
  const nlohmann::json report =
      nlohmann::json::parse(test::readFileBytes(dir / "out" / "report.json"), nullptr, false);
  check(!report.is_discarded() &&
            report["model"]["path"].get<std::string>().find("part.stl") != std::string::npos,
        "report.json is of the opened model");
  const nlohmann::json reference =
      nlohmann::json::parse(test::readFileBytes(dir / "reference" / "report.json"), nullptr, false);
  check(!report.is_discarded() && !reference.is_discarded() &&
            report["options"] == reference["options"] && report["voxels"] == reference["voxels"],
        "report.json has accrete plan's options and grid");
  check(!report.is_discarded() && report.contains("verify") &&
            report["verify"]["checks"].size() == 9 && report["stages"].contains("verify"),
        "report.json has the plan's verification");
  if (report.is_discarded() || reference.is_discarded())
    return;
  nlohmann::json same = withoutMeasurements(report), expected = withoutMeasurements(reference);
  same["model"].erase("path");
  expected["model"].erase("path");
  check(same == expected, "report.json is accrete plan's but for the run's timings, memory and "
                          "the model's path");
}

// An export before any plan is complete is refused, and creates nothing.
void exportBeforeThePlanFails() {
  test::TempDir dir("guiearly");
  const test::ProcessResult r = runSession(dir, "export early\n");
  check(r.exitCode == 2, "an export while planning ends the session with status 2");
  check(r.errLines().size() == 1 &&
            r.errLines()[0].rfind("accrete: error: session.txt: line 1: cannot export: planning",
                                  0) == 0,
        "an export while planning is one line: " + r.err);
  check(entries(dir.path()) == std::vector<std::string>{"session.txt"},
        "an export while planning writes nothing");
}

// A model that fails to load, opened over a finished plan: one line, no crash.
void aBadModelIsOneLine() {
  test::TempDir dir("guibad");
  const std::filesystem::path bad = kData / "bad" / "open.obj";
  const test::ProcessResult r =
      runSession(dir, "wait\nopen " + bad.string() + "\nwait\n", {"--nozzle", "3"});
  check(r.signal == 0 && r.exitCode == 2, "a model that fails to load ends the session with 2");
  check(r.errLines().size() == 1 &&
            r.errLines()[0].rfind("accrete: error: session.txt: line 3: the plan failed: " +
                                      bad.string() + ": mesh is not closed",
                                  0) == 0,
        "a model that fails to load is one line naming it: " + r.err);
}

// A model refused for a defect repairing addresses is planned once repair is on, as the window's
// Repair button turns it on; report.json says what was mended.
void repairPlansARefusedModel() {
  test::TempDir dir("guirepair");
  const std::filesystem::path bad = kData / "bad" / "open.obj";
  const test::ProcessResult r =
      runSession(dir, "open " + bad.string() + "\nset scale 20\nset repair on\nwait\nexport out\n",
                 {"--nozzle", "3"});
  check(r.signal == 0 && r.exitCode == 0, "the repaired model plans: " + r.err);
  const nlohmann::json report =
      nlohmann::json::parse(test::readFileBytes(dir / "out" / "report.json"), nullptr, false);
  check(!report.is_discarded() && report["repair"]["needed"] == true &&
            report["repair"]["holes_filled"] == 1,
        "report.json's repair section says the hole was filled");
}

// Files dropped on the window through XDND: the first model among them is planned, the rest
// are said to be ignored; a model that then fails to load leaves that plan on screen.
void dropsOpenTheFirstModel() {
  const std::string dropper = ACCRETE_XDND_DROP;
  if (dropper.empty()) {
    std::printf("skip drops: no X11 development files to build the XDND source\n");
    return;
  }
  test::TempDir dir("guidrop");
  std::filesystem::copy_file(kModel, dir / "part.stl");
  std::filesystem::copy_file(kModel, dir / "other.stl");
  std::ofstream(dir / "notes.txt") << "not a model\n";
  const std::filesystem::path bad = kData / "bad" / "open.obj";
  std::ofstream(dir / "session.txt") << "timings off\n"
                                        "wait drop\n"
                                        "export out\n"
                                        "wait drop\n"
                                        "export kept\n";
  // The second drop once the first plan is exported, so that it does not cancel that plan.
  std::ofstream(dir / "drops.sh")
      << "\"$1\" gui \"$2\" --nozzle 3 --script session.txt & app=$!\n"
         "\"$3\" Accrete notes.txt part.stl other.stl || { kill $app; exit 1; }\n"
         "while [ ! -f out/report.json ] && kill -0 $app 2>/dev/null; do sleep 0.1; done\n"
         "\"$3\" Accrete \"$4\" || { kill $app; exit 1; }\n"
         "wait $app\n";
  const test::ProcessResult r = underXvfb(dir, "/bin/sh drops.sh \"$@\"",
                                          {ACCRETE_BINARY, kModel.string(), dropper, bad.string()});
  std::printf("%s", r.out.c_str());
  check(r.exitCode == 0, "the session with two drops ends normally: " + r.err);
  check(r.out.find("script: line 2: dropped: opened part.stl; ignored 2 more dropped files: "
                   "notes.txt, other.stl; plan shown\n") != std::string::npos,
        "the first model of a drop is opened, the others are said to be ignored");
  check(r.out.find("script: line 4: dropped: " + bad.string() + ": mesh is not closed") !=
            std::string::npos,
        "a dropped model that fails to load is one line naming it");
  const auto modelOf = [&](const char* folder) {
    const nlohmann::json report =
        nlohmann::json::parse(test::readFileBytes(dir / folder / "report.json"), nullptr, false);
    return report.is_discarded() ? std::string() : report["model"]["path"].get<std::string>();
  };
  check(modelOf("out").find("part.stl") != std::string::npos, "the dropped model was planned");
  const std::string toolpaths = test::readFileBytes(dir / "out" / "toolpaths.csv");
  check(modelOf("kept") == modelOf("out") && !toolpaths.empty() &&
            test::readFileBytes(dir / "kept" / "toolpaths.csv") == toolpaths,
        "after the failed drop the plan on screen is still the dropped model's");
}

} // namespace

int main() {
  const std::string xvfbRun = ACCRETE_XVFB_RUN;
  if (xvfbRun.empty() || !std::filesystem::exists(xvfbRun)) {
    std::printf("skipped: xvfb-run is not installed\n");
    return 77;
  }
  exportMatchesThePlanCommand();
  exportBeforeThePlanFails();
  aBadModelIsOneLine();
  repairPlansARefusedModel();
  dropsOpenTheFirstModel();
  return failures == 0 ? 0 : 1;
}
