// Screenshot regressions of `accrete render` on the bundled model, compared with the goldens in
// tests/cli/golden/. Exits 77 (skipped) without an EGL device.
//   accrete_cli_screenshots <golden-dir> <failure-dir>
#include "golden.h"
#include "run_process.h"
#include "temp_dir.h"

#include "accrete/render/camera.h"
#include "accrete/render/context.h"
#include "accrete/render/image.h"

#include <cstdio>
#include <fstream>

using namespace accrete;

namespace {

const std::filesystem::path kModel = std::filesystem::path(ACCRETE_ASSETS) / "hook.stl";

bool run(const std::vector<std::string>& args, const std::filesystem::path& cwd) {
  const test::ProcessResult r = test::runProcess(ACCRETE_BINARY, args, cwd);
  // A plan that verify finds breaking a check is still written in full (exit status 4).
  const bool ok = r.exitCode == 0 || (args.front() == "plan" && r.exitCode == 4);
  if (!ok)
    std::fprintf(stderr, "accrete %s failed (%d): %s", args.front().c_str(), r.exitCode,
                 r.err.c_str());
  return ok;
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: accrete_cli_screenshots GOLDEN_DIR FAILURE_DIR\n");
    return 2;
  }
  const std::filesystem::path goldens = argv[1], failures = argv[2];
  if (!render::headlessAvailable()) {
    std::printf("skipped: no EGL device or context here\n");
    return 77;
  }
  test::TempDir dir("shots");
  int failed = 0;
  auto check = [&](const std::string& name, const std::filesystem::path& png) {
    const int r =
        golden::compareWithGolden(render::readPng(png), goldens / (name + ".png"), failures);
    std::printf("%-24s %s\n", name.c_str(), r == 0 ? "ok" : "DIFFERS");
    failed += r;
  };

  const std::vector<std::string> size = {"--size", "640x400", "--quiet"};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), size.begin(), size.end());
    return args;
  };

  // The model and its voxels, straight from the model file.
  if (!run(with({"render", kModel.string(), "--view", "model", "--out", "model.png"}),
           dir.path()) ||
      !run(with({"render", kModel.string(), "--view", "voxels", "--out", "voxels.png"}),
           dir.path()))
    return 1;
  check("hook_model", dir / "model.png");
  check("hook_voxels", dir / "voxels.png");

  // Rendering a plan's folder gives the very same picture as rendering the model.
  if (!run({"plan", kModel.string(), "--out", "plan", "--quiet"}, dir.path()) ||
      !run(with({"render", "plan", "--view", "voxels", "--out", "from-folder.png"}), dir.path()))
    return 1;
  if (test::readFileBytes(dir / "from-folder.png") != test::readFileBytes(dir / "voxels.png")) {
    std::printf("%-24s DIFFERS from the model's rendering\n", "plan folder");
    ++failed;
  }

  // The decomposition's fields (§4): G and F~ of the default plan, and what the greedy front
  // misses, from the plan folders.
  if (!run({"plan", kModel.string(), "--out", "greedy", "--strategy", "gcfa", "--quiet",
            "--no-verify"},
           dir.path()))
    return 1;
  const std::pair<const char*, std::vector<std::string>> fields[] = {
      {"hook_field_growing", {"render", "plan", "--view", "field", "--field", "growing"}},
      {"hook_field_peeling", {"render", "plan", "--view", "field", "--field", "peeling"}},
      {"hook_field_missed_gcfa", {"render", "greedy", "--view", "field", "--field", "missed"}},
      {"hook_layers_greedy_40", {"render", "greedy", "--view", "layers", "--layer", "40"}},
      {"hook_layers_all", {"render", "plan", "--view", "layers"}},
      // The tool-paths (§5): spirals up to layer 8 and that layer's orientations, and all of
      // them seen from a saved camera close to the foot.
      {"hook_toolpaths_8_needles",
       {"render", "plan", "--view", "toolpaths", "--layer", "8", "--needles"}},
      {"hook_toolpaths_all_close",
       {"render", "plan", "--view", "toolpaths", "--camera", "close.json"}},
      // Where the plan's verification fails (the report's verify section), as the window shows.
      {"hook_toolpaths_8_failures",
       {"render", "plan", "--view", "toolpaths", "--layer", "8", "--failures"}},
      // The robot (§5.3): the arm at sample 3000 holding the part printed so far under the
      // nozzle, and at the last sample.
      {"hook_robot_3000", {"render", "plan", "--view", "robot", "--sample", "3000"}},
      {"hook_robot_last", {"render", "plan", "--view", "robot"}},
  };
  render::Camera close;
  close.eye = {-40.0f, -45.0f, 30.0f};
  close.target = {-10.0f, 0.0f, 12.0f};
  render::saveCamera(close, dir / "close.json");
  for (const auto& [name, args] : fields) {
    std::vector<std::string> all = with(args);
    all.insert(all.end(), {"--out", std::string(name) + ".png"});
    if (!run(all, dir.path()))
      return 1;
    check(name, dir / (std::string(name) + ".png"));
  }

  // A saved camera is honoured: the overhang seen from below, a coarser nozzle, hollowed.
  render::Camera below;
  below.eye = {45.0f, -70.0f, -12.0f};
  below.target = {0.0f, 0.0f, 22.0f};
  render::saveCamera(below, dir / "below.json");
  if (!run(with({"render", kModel.string(), "--view", "voxels", "--camera", "below.json",
                 "--nozzle", "2", "--hollow", "1.5", "--out", "below.png"}),
           dir.path()))
    return 1;
  check("hook_voxels_below_hollow", dir / "below.png");

  // Identical bytes from a second run.
  if (!run(with({"render", kModel.string(), "--view", "voxels", "--out", "again.png"}), dir.path()))
    return 1;
  if (test::readFileBytes(dir / "again.png") != test::readFileBytes(dir / "voxels.png")) {
    std::printf("%-24s DIFFERS between two runs\n", "determinism");
    ++failed;
  }
  return failed == 0 ? 0 : 1;
}
