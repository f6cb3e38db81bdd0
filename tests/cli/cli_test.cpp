// The accrete binary as a user runs it: bad input, output folders, the report, determinism.
#include "run_process.h"
#include "shapes.h"
#include "temp_dir.h"

#include "accrete/core/plan_io.h"
#include "accrete/core/ply.h"
#include "accrete/core/table_gcode.h"
#include "accrete/core/ur5_kinematics.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using namespace accrete;
using test::entries;
using test::ProcessResult;
using test::TempDir;

namespace {

const std::filesystem::path kData = ACCRETE_TEST_DATA;
const std::filesystem::path kDefaultModel = std::filesystem::path(ACCRETE_ASSETS) / "hook.stl";

ProcessResult runAccrete(const std::vector<std::string>& args,
                         const std::filesystem::path& cwd = {},
                         const std::function<bool()>& interruptWhen = {}) {
  return test::runProcess(ACCRETE_BINARY, args, cwd, interruptWhen);
}

// The report without the fields that measure the run rather than describe the plan: every
// timing and memory figure, wherever it is.
nlohmann::json withoutMeasurements(nlohmann::json report) {
  if (report.is_object()) {
    for (const char* key : {"seconds", "seconds_total", "peak_rss_mb", "stages"})
      report.erase(key);
    for (const char* key :
         {"seconds_poses", "seconds_pieces", "seconds_travel"}) // the robot stage's parts
      report.erase(key);
    for (auto& [key, value] : report.items())
      value = withoutMeasurements(value);
  }
  return report;
}

// A plan written in full: 0, or 4 when verify finds a check broken (the plan is still there).
bool written(const ProcessResult& r) {
  return r.signal == 0 && (r.exitCode == 0 || r.exitCode == 4);
}

// The bundled model planned with the default options and verified, copied to `to`. The plan is
// made once for the suite (ctest's plan_default_model fixture writes it first; run by hand, the
// first test that needs it does, and again when the binary is newer), and each test works on a
// copy of its own. `verified = false` takes the verification out, as `--no-verify` leaves it.
void copyDefaultPlan(const std::filesystem::path& to, bool verified = true) {
  const std::filesystem::path plan = ACCRETE_DEFAULT_PLAN;
  std::error_code ec;
  const auto stamp = std::filesystem::last_write_time(plan / "report.json", ec);
  if (ec || stamp < std::filesystem::last_write_time(ACCRETE_BINARY)) {
    const ProcessResult r =
        runAccrete({"plan", kDefaultModel.string(), "--out", plan.string(), "-q"});
    ASSERT_TRUE(written(r)) << r.err;
  }
  std::filesystem::copy(plan, to, std::filesystem::copy_options::recursive);
  if (!verified) {
    nlohmann::ordered_json report =
        nlohmann::ordered_json::parse(test::readFileBytes(to / "report.json"));
    report.erase("verify");
    report["stages"].erase("verify");
    std::ofstream(to / "report.json", std::ios::binary | std::ios::trunc) << report.dump(2) << "\n";
  }
}

struct BadInput {
  const char* file;
  const char* problem;
};

class BadInputCorpus : public ::testing::TestWithParam<BadInput> {};

} // namespace

TEST_P(BadInputCorpus, OneLineExitTwoAndNoOutput) {
  TempDir dir("bad");
  const std::filesystem::path input = kData / "bad" / GetParam().file;
  const ProcessResult r = runAccrete({"plan", input.string(), "--out", "result"}, dir.path());
  EXPECT_EQ(r.signal, 0) << "crashed: " << r.err;
  EXPECT_EQ(r.exitCode, 2) << r.err;
  const std::vector<std::string> lines = r.errLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0], "accrete: error: " + input.string() + ": " + GetParam().problem);
  // Nothing was written: no result, no staging folder left behind.
  EXPECT_TRUE(entries(dir.path()).empty());
}

INSTANTIATE_TEST_SUITE_P(
    Files, BadInputCorpus,
    ::testing::Values(
        BadInput{"empty.stl", "file is empty"},
        BadInput{
            "truncated.stl",
            "binary STL is truncated or corrupt (header says 100 triangles, the file holds 30)"},
        BadInput{"random.stl", "binary STL is truncated or corrupt (header says 1061969012 "
                               "triangles, the file holds 80)"},
        BadInput{"open.obj", "mesh is not closed (4 boundary edges); --repair may fix it"},
        BadInput{"nonmanifold.obj", "mesh is not edge-manifold (1 edge shared by more than two "
                                    "triangles); --repair may fix it"},
        BadInput{"misoriented.off", "mesh is not consistently oriented (3 edges used twice in the "
                                    "same direction); --repair may fix it"},
        BadInput{"zero_volume.obj", "mesh has zero volume"},
        BadInput{"nan.stl", "mesh has non-finite coordinates (1 vertex); --repair may fix it"},
        BadInput{"not_a_zip.3mf", "not a readable 3MF package: not a zip archive"},
        // Found by fuzzing: assimp aborted the process on the first and hung on the second.
        BadInput{"damaged.3mf", "not a readable 3MF package: part '3D/3dmodel.model' is damaged"},
        BadInput{"bad_header.ply", "not a valid PLY file: header line 7 is not text"},
        // A face of two corners in an ASCII PLY: assimp's triangulation asserts and aborts the
        // process it runs in, which is not ours.
        BadInput{"assimp_abort.ply", "in the load stage, assimp crashed reading it (Aborted)"},
        BadInput{"crossing_open_shells.off",
                 "mesh is not closed (5 boundary edges); --repair may fix it"},
        BadInput{"missing.stl", "no such file"},
        BadInput{"folder.stl", "is a directory, not a mesh file"}),
    [](const auto& info) {
      std::string n = info.param.file;
      for (char& c : n)
        if (c == '.')
          c = '_';
      return n;
    });

TEST(Cli, HelpAndVersion) {
  ProcessResult r = runAccrete({"--help"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("accrete plan MODEL"), std::string::npos);
  EXPECT_NE(r.out.find("--nozzle MM"), std::string::npos);
  r = runAccrete({"--version"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_EQ(r.out.rfind("accrete 0.", 0), 0u) << r.out;
}

TEST(Cli, UsageErrorsAreOneLine) {
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"plan", kDefaultModel.string(), "--frobnicate"},
       "accrete: error: unknown option --frobnicate (see accrete --help)"},
      {{"plan", kDefaultModel.string(), "--nozzle"}, "accrete: error: --nozzle: missing value"},
      {{"plan", kDefaultModel.string(), "--nozzle", "wide"},
       "accrete: error: --nozzle: expected a number, got 'wide'"},
      {{"plan", kDefaultModel.string(), "--nozzle=-1"},
       "accrete: error: --nozzle: must be greater than 0, got '-1'"},
      {{"plan", kDefaultModel.string(), "--up", "w"},
       "accrete: error: --up: expected x, y, z, -x, -y or -z, got 'w'"},
      {{"plan", kDefaultModel.string(), "--scale", "2", "--scale-to", "50"},
       "accrete: error: --scale and --scale-to cannot be combined"},
      {{"plan"}, "accrete: error: plan: missing MODEL (see accrete --help)"},
      {{"render", kDefaultModel.string()}, "accrete: error: render: missing --out PNG"},
      {{"render", kDefaultModel.string(), "--out", "x.png", "--view", "slices"},
       "accrete: error: --view: expected model, voxels, field, layers, toolpaths or robot, got "
       "'slices'"},
      {{"plan", kDefaultModel.string(), "--rotations", "300"},
       "accrete: error: --rotations: at most 255, got '300'"},
      {{"plan", kDefaultModel.string(), "--nozzle-tip", "450,0"},
       "accrete: error: --nozzle-tip: expected X,Y,Z in mm, got '450,0'"},
      {{"plan", kDefaultModel.string(), "--table", "ab"},
       "accrete: error: --table: expected ac or bc, got 'ab'"},
      {{"plan", kDefaultModel.string(), "--max-layer-height", "-1"},
       "accrete: error: --max-layer-height: must be 0 (no bound) or more, got '-1'"},
      {{"plan", kDefaultModel.string(), "--flow-control", "pressure"},
       "accrete: error: --flow-control: expected speed or analog, got 'pressure'"},
      {{"plan", kDefaultModel.string(), "--extruder-analog-output", "2"},
       "accrete: error: --extruder-analog-output: the standard analog outputs are 0 and 1, got "
       "'2'"},
      {{"plan", kDefaultModel.string(), "--extrusion-letter", "X"},
       "accrete: error: --extrusion-letter: expected one capital letter not used by the program, "
       "got 'X'"},
  };
  for (const auto& [args, message] : cases) {
    TempDir dir("usage");
    const ProcessResult r = runAccrete(args, dir.path());
    EXPECT_EQ(r.exitCode, 2) << message;
    EXPECT_EQ(r.errLines(), std::vector<std::string>{message});
    EXPECT_TRUE(entries(dir.path()).empty());
  }
}

TEST(Cli, PlanWritesTheReportAndVoxels) {
  TempDir dir("plan");
  const ProcessResult r = runAccrete({"plan", kDefaultModel.string(), "--quiet"}, dir.path());
  ASSERT_TRUE(written(r)) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err; // no bar when stderr is not a terminal
  // The default folder is named after the model, in the current directory.
  const std::filesystem::path out = dir / "hook.accrete";
  ASSERT_EQ(entries(dir.path()), std::vector<std::string>{"hook.accrete"});
  EXPECT_EQ(entries(out), (std::vector<std::string>{"joints.csv", "layers.ply", "model.ply",
                                                    "print.gcode", "report.json", "robot.script",
                                                    "toolpaths.csv", "voxels.ply"}));

  const nlohmann::json report = nlohmann::json::parse(test::readFileBytes(out / "report.json"));
  EXPECT_EQ(report.at("accrete_version").get<std::string>().rfind("0.", 0), 0u);
  const nlohmann::json& model = report.at("model");
  EXPECT_EQ(model.at("path"), kDefaultModel.string());
  EXPECT_GT(model.at("vertices").get<int>(), 1000);
  EXPECT_GT(model.at("triangles").get<int>(), 1000);
  EXPECT_GT(model.at("volume_mm3").get<double>(), 1000.0);
  ASSERT_EQ(model.at("bbox_mm").size(), 3u);
  EXPECT_TRUE(model.at("bbox_mm")[2].is_number());

  const nlohmann::json& options = report.at("options");
  for (const char* key : {"up", "scale", "scale_to_mm", "nozzle_mm", "voxel_mm", "hollow_mm",
                          "max_voxels", "platform_mm", "platform_margin_mm", "threads"})
    EXPECT_TRUE(options.contains(key)) << key;
  EXPECT_EQ(options.at("nozzle_mm"), 1.0);
  EXPECT_DOUBLE_EQ(options.at("voxel_mm").get<double>(), 0.8);

  const nlohmann::json& voxels = report.at("voxels");
  EXPECT_DOUBLE_EQ(voxels.at("width_mm").get<double>(), 0.8);
  const int64_t count = voxels.at("count").get<int64_t>();
  EXPECT_GT(count, 1000);
  ASSERT_EQ(voxels.at("grid").size(), 3u);

  for (const char* stage : {"load", "voxelize", "write"}) {
    ASSERT_TRUE(report.at("stages").contains(stage)) << stage;
    EXPECT_TRUE(report["stages"][stage].at("seconds").is_number());
    EXPECT_GT(report["stages"][stage].at("peak_rss_mb").get<double>(), 0.0);
  }
  EXPECT_GT(report.at("peak_rss_mb").get<double>(), 0.0);
  EXPECT_GT(report.at("seconds_total").get<double>(), 0.0);

  // voxels.ply: one vertex per voxel, centres on the grid.
  const core::PlyFile ply = core::readPly(out / "voxels.ply");
  const core::PlyElement* vertex = ply.find("vertex");
  ASSERT_NE(vertex, nullptr);
  EXPECT_EQ(vertex->count, count);
  const auto z = core::plyColumnAsDouble(*vertex, "z", "voxels.ply");
  const auto k = core::plyColumnAsDouble(*vertex, "k", "voxels.ply");
  for (size_t v = 0; v < z.size(); v += 97)
    EXPECT_NEAR(z[v], 0.8 * (k[v] + 0.5), 1e-5);
  const core::PlyFile mesh = core::readPly(out / "model.ply");
  EXPECT_EQ(mesh.find("face")->count, model.at("triangles").get<int64_t>());

  // The working surfaces (§4.5): layers.ply with the layer index per face, and the report.
  const nlohmann::json& surfaces = report.at("surfaces");
  for (const char* key : {"layers", "regions", "triangles", "thickness_ratio"})
    EXPECT_TRUE(surfaces.contains(key)) << key;
  for (const char* key : {"mean", "std", "p05", "p95"})
    EXPECT_TRUE(surfaces.at("thickness_mm").at(key).is_number()) << key;
  for (const char* key : {"contour", "trim", "total"})
    EXPECT_TRUE(surfaces.at("seconds").at(key).is_number()) << key;
  EXPECT_GT(surfaces.at("layers").get<int>(), 10);
  const core::PlyFile layers = core::readPly(out / "layers.ply");
  const core::PlyElement* faces = layers.find("face");
  ASSERT_NE(faces, nullptr);
  EXPECT_EQ(faces->count, surfaces.at("triangles").get<int64_t>());
  const auto index = core::plyColumnAsDouble(*faces, "layer", "layers.ply");
  std::set<int> distinct(index.begin(), index.end());
  EXPECT_EQ(int(distinct.size()), surfaces.at("layers").get<int>());

  // The tool-paths (§5.1-5.2): toolpaths.csv, one row per sample, and the report.
  const nlohmann::json& toolpaths = report.at("toolpaths");
  for (const char* key : {"paths", "length_mm", "jumps", "jump_length_mm", "coverage",
                          "max_orientation_step_deg", "gouging_violations"})
    EXPECT_TRUE(toolpaths.at(key).is_number()) << key;
  for (const char* key : {"geodesic", "spiral", "orient", "total"})
    EXPECT_TRUE(toolpaths.at("seconds").at(key).is_number()) << key;
  EXPECT_GT(toolpaths.at("paths").get<int>(), 10);
  EXPECT_LE(toolpaths.at("max_orientation_step_deg").get<double>(), 10.0 + 1e-6);
  std::istringstream csv(test::readFileBytes(out / "toolpaths.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "layer,region,path,x,y,z,tx,ty,tz,extrusion_mm,thickness_mm,role");
  int64_t rows = 0;
  double extruded = 0.0;
  std::set<std::string> roles;
  const double h = report.at("options").at("layer_height_mm").get<double>();
  while (std::getline(csv, line)) {
    double v[11];
    int used = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%n", &v[0],
                          &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10],
                          &used),
              11)
        << line;
    EXPECT_NEAR(std::sqrt(v[6] * v[6] + v[7] * v[7] + v[8] * v[8]), 1.0, 1e-5) << line;
    // The layer's thickness there: what the bead fills, never more than a bead can be.
    EXPECT_GT(v[10], 0.0) << line;
    EXPECT_LE(v[10], 2.0 * h + 1e-4) << line;
    roles.insert(line.substr(size_t(used)));
    extruded += v[9];
    ++rows;
  }
  EXPECT_EQ(rows, toolpaths.at("samples").get<int64_t>());
  EXPECT_NEAR(extruded, toolpaths.at("extrusion_mm").get<double>(), 1e-3 * extruded);
  EXPECT_TRUE(roles.count("spiral")) << "no spiral on the default model";
  for (const std::string& role : roles)
    EXPECT_TRUE(role == "spiral" || role == "sliver" || role == "gap_fill" || role == "bare_spot" ||
                role == "support")
        << role;
  // The layers' thickness spacing bounded (1.25 layer heights), the bead follows it.
  EXPECT_NEAR(report.at("options").at("max_layer_height_mm").get<double>(), 1.25 * h, 1e-9);
  EXPECT_LE(toolpaths.at("thickness_mm").at("p95").get<double>(), 1.25 * h);
  EXPECT_NEAR(extruded / toolpaths.at("length_mm").get<double>(),
              toolpaths.at("mean_flow_ratio").get<double>(), 1e-3);

  // The plan was verified from its files: every check in the report, the exit status and the
  // last line telling whether they all hold.
  const nlohmann::json& verify = report.at("verify");
  bool all = true;
  for (const char* name : {"resting", "flow", "head_printed", "head_cell", "moves", "completeness",
                           "voxel_order", "surfaces", "consistency"}) {
    const nlohmann::json& c = verify.at("checks").at(name);
    EXPECT_TRUE(c.at("ran").get<bool>()) << name;
    for (const char* key : {"count", "total", "fraction", "worst", "summary", "locations"})
      EXPECT_TRUE(c.contains(key)) << name << " " << key;
    EXPECT_LE(c.at("locations").size(), 100u) << name;
    all &= c.at("passed").get<bool>();
  }
  EXPECT_EQ(verify.at("passed").get<bool>(), all);
  EXPECT_EQ(r.exitCode, all ? 0 : 4);
  // The cell's promise on the default model: the head meets neither the beads nor the plate,
  // every move, printing or travelling, keeps clear with its tip on the segment it prints, and
  // every bead is printed.
  for (const char* name : {"head_printed", "head_cell", "moves", "completeness"})
    EXPECT_TRUE(verify.at("checks").at(name).at("passed").get<bool>())
        << verify.at("checks").at(name).at("summary").get<std::string>();
  EXPECT_TRUE(report.at("stages").contains("verify"));
  const std::vector<std::string> lines = r.outLines();
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back().rfind(all ? "accrete: verify: all 9 checks hold" : "accrete: verify: ", 0),
            0u)
      << lines.back();
  // What the cell cannot print is said before that, with what report.json counts.
  const int64_t unreachable = report.at("robot").at("unreachable").get<int64_t>();
  const std::string said = std::to_string(unreachable) + " samples (";
  const bool told = std::any_of(lines.begin(), lines.end(), [&](const std::string& l) {
    return l.rfind("accrete: " + said, 0) == 0 &&
           l.find("cannot be printed by this cell") != std::string::npos;
  });
  EXPECT_EQ(told, unreachable > 0) << r.out;
}

TEST(Cli, SameInputGivesTheSameBytes) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's allocator ignores glibc's malloc settings; the release "
                  "suite compares the heap layouts";
#endif
  TempDir dir("det");
  // With verify: its section is part of what must not change. The suite's plan of the bundled
  // model (all threads) against one in another process on one thread with another heap layout
  // (glibc's mmap threshold): CGAL's corefinement meets its boxes in the order of their
  // addresses.
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "a"));
  setenv("MALLOC_MMAP_THRESHOLD_", "4096", 1);
  const ProcessResult two =
      runAccrete({"plan", kDefaultModel.string(), "--out", "b", "--threads", "1"}, dir.path());
  unsetenv("MALLOC_MMAP_THRESHOLD_");
  ASSERT_TRUE(written(two)) << two.err;
  for (const char* file : {"voxels.ply", "model.ply", "layers.ply", "toolpaths.csv", "joints.csv",
                           "robot.script", "print.gcode"})
    EXPECT_EQ(test::readFileBytes(dir / "a" / file), test::readFileBytes(dir / "b" / file)) << file;
  nlohmann::json a =
      withoutMeasurements(nlohmann::json::parse(test::readFileBytes(dir / "a" / "report.json")));
  nlohmann::json b =
      withoutMeasurements(nlohmann::json::parse(test::readFileBytes(dir / "b" / "report.json")));
  a["options"].erase("threads");
  b["options"].erase("threads");
  EXPECT_EQ(a, b);
}

TEST(Cli, FailedRunLeavesTheEarlierResult) {
  TempDir dir("keep");
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "out"));
  const std::string before = test::readFileBytes(dir / "out" / "voxels.ply");
  const std::string report = test::readFileBytes(dir / "out" / "report.json");

  // Bad input, and a limit hit midway: the earlier result stays byte for byte.
  ProcessResult r =
      runAccrete({"plan", (kData / "bad" / "open.obj").string(), "--out", "out"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  r = runAccrete({"plan", kDefaultModel.string(), "--out", "out", "--max-voxels", "100"},
                 dir.path());
  EXPECT_EQ(r.exitCode, 2);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find(kDefaultModel.string() + ": "), std::string::npos) << r.err;
  EXPECT_NE(
      r.err.find("exceed the limit of 100 (--max-voxels); use a larger nozzle, e.g. --nozzle"),
      std::string::npos)
      << r.err;
  EXPECT_EQ(test::readFileBytes(dir / "out" / "voxels.ply"), before);
  EXPECT_EQ(test::readFileBytes(dir / "out" / "report.json"), report);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"out"});

  // A successful run replaces it.
  r = runAccrete({"plan", kDefaultModel.string(), "--out", "out", "--nozzle", "2", "--no-verify"},
                 dir.path());
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(test::readFileBytes(dir / "out" / "voxels.ply"), before);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"out"});
}

TEST(Cli, NeverReplacesAFolderThatIsNotAResult) {
  TempDir dir("foreign");
  std::filesystem::create_directory(dir / "notes");
  std::ofstream(dir / "notes" / "todo.txt") << "keep me\n";
  const ProcessResult r =
      runAccrete({"plan", kDefaultModel.string(), "--out", "notes"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(), std::vector<std::string>{"accrete: error: notes: exists and is not an "
                                                   "accrete output folder; choose another --out"});
  EXPECT_EQ(test::readFileBytes(dir / "notes" / "todo.txt"), "keep me\n");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"notes"});
}

TEST(Cli, InterruptCancelsAndLeavesNothing) {
  TempDir dir("cancel");
  // A fine grid of a big sphere takes long enough to be interrupted midway.
  test::writeStlBinary(test::makeSphere({0, 0, 0}, 60.0, 5), dir / "ball.stl");
  // Interrupt once the staging folder exists: the plan is under way and Ctrl-C is handled.
  const auto planning = [&] { return entries(dir.path()).size() > 1; };
  const ProcessResult r =
      runAccrete({"plan", "ball.stl", "--voxel", "0.25", "--out", "out"}, dir.path(), planning);
  if (r.exitCode == 0)
    GTEST_SKIP() << "the plan finished before the interrupt";
  EXPECT_EQ(r.exitCode, 130) << r.err;
  EXPECT_EQ(r.errLines(), std::vector<std::string>{"accrete: error: cancelled"});
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"ball.stl"});
}

TEST(Cli, WithoutATerminalEachStageSaysWhenItEnds) {
  TempDir dir("stages");
  const ProcessResult r =
      runAccrete({"plan", kDefaultModel.string(), "--out", "out", "--no-verify"}, dir.path());
  ASSERT_TRUE(written(r)) << r.err;
  EXPECT_TRUE(r.errLines().empty()) << r.err;
  std::vector<std::string> stages;
  for (const std::string& line : r.stageLines())
    stages.push_back(line.substr(9, line.find(" done in ") - 9));
  EXPECT_EQ(stages, (std::vector<std::string>{"load", "voxelize", "platform", "peel", "grow",
                                              "surfaces", "toolpaths", "robot", "write"}))
      << r.err;
  EXPECT_EQ(r.err.find('\033'), std::string::npos) << "no escape codes in a log";
  // --quiet: none.
  const ProcessResult q = runAccrete(
      {"plan", kDefaultModel.string(), "--out", "q", "--no-verify", "--quiet"}, dir.path());
  ASSERT_TRUE(written(q)) << q.err;
  EXPECT_TRUE(q.err.empty()) << q.err;
}

TEST(Cli, TimeLimitStopsThePlanAndWritesNothing) {
  TempDir dir("limit");
  test::writeStlBinary(test::makeSphere({0, 0, 0}, 60.0, 5), dir / "ball.stl");
  // An earlier plan in the folder stays as it was.
  ASSERT_TRUE(written(runAccrete(
      {"plan", kDefaultModel.string(), "--out", "out", "--no-verify", "--quiet"}, dir.path())));
  const std::string report = test::readFileBytes(dir / "out" / "report.json");
  const std::vector<std::string> before = entries(dir / "out");
  // 14 million voxels: under --max-voxels, whose exact count (at the end of voxelizing) would
  // otherwise race the limit, and far more work than half a second on any machine.
  const ProcessResult r = runAccrete(
      {"plan", "ball.stl", "--voxel", "0.4", "--out", "out", "--time-limit", "0.5", "--quiet"},
      dir.path());
  if (r.exitCode == 0)
    GTEST_SKIP() << "the plan finished within the limit";
  EXPECT_EQ(r.exitCode, 5) << r.err;
  const std::vector<std::string> lines = r.errLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("accrete: error: ball.stl: stopped by --time-limit 0.5 s in the ", 0),
            0u)
      << lines[0];
  EXPECT_NE(lines[0].find(" stage; nothing written"), std::string::npos) << lines[0];
  EXPECT_EQ(entries(dir.path()), (std::vector<std::string>{"ball.stl", "out"}));
  EXPECT_EQ(entries(dir / "out"), before);
  EXPECT_EQ(test::readFileBytes(dir / "out" / "report.json"), report);
  // A limit that is no number of seconds is refused.
  const ProcessResult bad =
      runAccrete({"plan", "ball.stl", "--out", "x", "--time-limit", "soon"}, dir.path());
  EXPECT_EQ(bad.exitCode, 2) << bad.err;
}

// The corpus's defects that --repair addresses: refused with the suggestion, planned with it,
// and what was done is in report.json.
TEST(Cli, RepairPlansTheRepairableCorpusAndReportsWhatItDid) {
  for (const char* file : {"open.obj", "nonmanifold.obj", "misoriented.off", "nan.stl"}) {
    TempDir dir("repair");
    const std::filesystem::path input = kData / "bad" / file;
    const ProcessResult refused =
        runAccrete({"plan", input.string(), "--scale", "20", "--out", "o"}, dir.path());
    EXPECT_EQ(refused.exitCode, 2) << refused.err;
    ASSERT_EQ(refused.errLines().size(), 1u) << refused.err;
    EXPECT_NE(refused.errLines()[0].find("; --repair may fix it"), std::string::npos)
        << refused.err;
    const ProcessResult r = runAccrete(
        {"plan", input.string(), "--scale", "20", "--repair", "--out", "o", "--no-verify", "-q"},
        dir.path());
    ASSERT_EQ(r.exitCode, 0) << file << ": " << r.err;
    const nlohmann::json report =
        nlohmann::json::parse(test::readFileBytes(dir / "o" / "report.json"));
    EXPECT_EQ(report["options"]["repair"], true);
    EXPECT_EQ(report["repair"]["needed"], true) << file;
    EXPECT_NE(report["repair"]["summary"], "nothing to repair") << file;
    // A unit box made 20 mm: 8000 mm^3 whichever defect it had (two boxes: twice that).
    const double volume = report["model"]["volume_mm3"].get<double>();
    EXPECT_NEAR(volume, std::string(file) == "nonmanifold.obj" ? 16000.0 : 8000.0, 1e-6) << file;
  }
}

namespace {

// `file` of tests/data/bad planned with --repair: mended as far as it can be, then refused in
// one line naming the crossing left, exit status 2, no crash and nothing written.
void expectRepairRefusesWhatStillCrosses(const char* file) {
  SCOPED_TRACE(file);
  TempDir dir("repair");
  const std::filesystem::path input = kData / "bad" / file;
  const ProcessResult r =
      runAccrete({"plan", input.string(), "--repair", "--out", "o"}, dir.path());
  EXPECT_EQ(r.signal, 0) << "crashed: " << r.err;
  EXPECT_EQ(r.exitCode, 2) << r.err;
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.errLines()[0].find("mesh intersects itself"), std::string::npos) << r.err;
  EXPECT_NE(r.errLines()[0].find("after --repair ("), std::string::npos) << r.err;
  EXPECT_TRUE(entries(dir.path()).empty());
}

} // namespace

// Two shells that cross, one of them open (found by fuzzing): --repair mends what it can and, as
// the shells cannot be united, refuses the rest in one line. Corefinement of an operand that
// does not bound a volume crashed the process before.
TEST(Cli, RepairThatCannotUniteCrossingShellsEndsInOneLine) {
  expectRepairRefusesWhatStillCrosses("crossing_open_shells.off");
}

// A cube with faces over coincident vertices (found by fuzzing): removing its fold and uniting
// its shells gave a union with degenerate faces, on which the next union crashed inside CGAL.
// Each union is now held to corefinement's preconditions, and repair runs in a child process,
// so what is left is named in one line.
TEST(Cli, RepairWhoseUnionOfShellsWouldBeDegenerateEndsInOneLine) {
  expectRepairRefusesWhatStillCrosses("degenerate_union.stl");
}

// A 300-byte PLY whose face list is cut short made assimp allocate 4.6 GB over 21 s (found by
// fuzzing). Its reading process may allocate 2 GB beyond what it holds, plus 16 bytes a byte of
// the file: the file is refused in one line (the wording depends on how the allocator fails:
// an exception in a release build, an abort under a sanitizer).
TEST(Cli, AFileThatMakesAssimpAllocateWithoutBoundIsRefusedInOneLine) {
  TempDir dir("hungry");
  const std::filesystem::path input = kData / "bad" / "memory_hungry.ply";
  const ProcessResult r = runAccrete({"plan", input.string(), "--out", "o"}, dir.path());
  EXPECT_EQ(r.signal, 0) << "crashed: " << r.err;
  EXPECT_EQ(r.exitCode, 2) << r.err;
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_EQ(r.errLines()[0].rfind("accrete: error: " + input.string() + ": ", 0), 0u) << r.err;
  EXPECT_TRUE(entries(dir.path()).empty());
}

// A mesh over --max-triangles is refused with one line: a binary STL by its header, before any
// of it is read (a 1 GB file costs no memory), other formats once read.
TEST(Cli, MeshesOverTheTriangleLimitAreRefused) {
  TempDir dir("large");
  {
    std::ofstream stl(dir / "huge.stl", std::ios::binary);
    const std::string header(80, ' ');
    stl.write(header.data(), 80);
    const uint32_t count = 20'000'000; // 1 GB as a binary STL
    stl.write(reinterpret_cast<const char*>(&count), 4);
    // As long as those triangles, without taking the disk: the rest of the file is a hole.
    stl.seekp(84 + std::streamoff(count) * 50 - 1);
    stl.put('\0');
  }
  ASSERT_EQ(std::filesystem::file_size(dir / "huge.stl"), 84u + 20'000'000u * 50u);
  const ProcessResult huge = runAccrete({"plan", "huge.stl", "--out", "o"}, dir.path());
  EXPECT_EQ(huge.exitCode, 2) << huge.err;
  ASSERT_EQ(huge.errLines().size(), 1u) << huge.err;
  EXPECT_EQ(huge.errLines()[0], "accrete: error: huge.stl: 20000000 triangles exceed the limit of "
                                "10000000 (--max-triangles)");
  test::writeObj(test::makeBox({0, 0, 0}, {10, 10, 10}), dir / "box.obj");
  const ProcessResult box =
      runAccrete({"plan", "box.obj", "--max-triangles", "11", "--out", "o"}, dir.path());
  EXPECT_EQ(box.exitCode, 2) << box.err;
  ASSERT_EQ(box.errLines().size(), 1u) << box.err;
  EXPECT_EQ(box.errLines()[0],
            "accrete: error: box.obj: 12 triangles exceed the limit of 11 (--max-triangles)");
  EXPECT_EQ(entries(dir.path()), (std::vector<std::string>{"box.obj", "huge.stl"}));
}

TEST(Cli, UnitsAndPlacementOptionsReachTheReport) {
  TempDir dir("units");
  test::writeObj(test::makeBox({0, 0, 0}, {10, 40, 20}), dir / "bar.obj");
  const ProcessResult r =
      runAccrete({"plan", "bar.obj", "--up", "y", "--scale-to", "80", "--nozzle", "2", "--platform",
                  "120x90", "--out", "o", "--no-verify"},
                 dir.path());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json report =
      nlohmann::json::parse(test::readFileBytes(dir / "o" / "report.json"));
  const auto bbox = report["model"]["bbox_mm"];
  EXPECT_NEAR(bbox[0].get<double>(), 20.0, 1e-9);
  EXPECT_NEAR(bbox[1].get<double>(), 40.0, 1e-9);
  EXPECT_NEAR(bbox[2].get<double>(), 80.0, 1e-9); // file y, scaled 2x, is up
  EXPECT_EQ(report["options"]["up"], "y");
  EXPECT_DOUBLE_EQ(report["options"]["voxel_mm"].get<double>(), 1.6);
  EXPECT_EQ(report["options"]["platform_mm"], nlohmann::json::array({120.0, 90.0}));
  EXPECT_EQ(report["platform"]["automatic"], false);
  EXPECT_DOUBLE_EQ(report["platform"]["area_mm2"].get<double>(), 120.0 * 90.0);
  EXPECT_EQ(report["voxels"]["count"].get<int64_t>(), int64_t(13) * 25 * 50);
}

TEST(Cli, RenderRejectsBadArgumentsBeforeAnyWork) {
  TempDir dir("renderargs");
  std::ofstream(dir / "cam.json") << "{\"eye\": [1, 2]}";
  ProcessResult r = runAccrete({"render", kDefaultModel.string(), "--view", "voxels", "--camera",
                                "cam.json", "--out", "x.png"},
                               dir.path());
  EXPECT_EQ(r.exitCode, 2);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_EQ(r.errLines()[0].rfind("accrete: error: cam.json: ", 0), 0u) << r.err;

  r = runAccrete({"render", kDefaultModel.string(), "--out", "nowhere/x.png"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(), std::vector<std::string>{
                              "accrete: error: nowhere/x.png: output folder does not exist"});
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"cam.json"});
}

TEST(Cli, ABadGuiScriptIsOneLineBeforeAnyWindow) {
  TempDir dir("script");
  std::ofstream(dir / "s.txt") << "view layers\nwait\nzoom 2\n";
  const ProcessResult r =
      runAccrete({"gui", kDefaultModel.string(), "--script", "s.txt"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(),
            std::vector<std::string>{"accrete: error: s.txt: line 3: unknown command 'zoom'"});
  std::ofstream(dir / "t.txt") << "set delta-f wide\n";
  const ProcessResult t =
      runAccrete({"gui", kDefaultModel.string(), "--script", "t.txt"}, dir.path());
  EXPECT_EQ(t.exitCode, 2);
  EXPECT_EQ(t.errLines(), std::vector<std::string>{"accrete: error: t.txt: line 1: 'delta-f' "
                                                   "expects a number, got 'wide'"});
  std::ofstream(dir / "u.txt") << "set scale off\nset scale big\n";
  const ProcessResult u =
      runAccrete({"gui", kDefaultModel.string(), "--script", "u.txt"}, dir.path());
  EXPECT_EQ(u.exitCode, 2);
  EXPECT_EQ(u.errLines(), std::vector<std::string>{"accrete: error: u.txt: line 2: 'scale' "
                                                   "expects a number, got 'big'"});
  std::ofstream(dir / "v.txt") << "measure 10 fast\n";
  const ProcessResult v =
      runAccrete({"gui", kDefaultModel.string(), "--script", "v.txt"}, dir.path());
  EXPECT_EQ(v.exitCode, 2);
  EXPECT_EQ(v.errLines(), std::vector<std::string>{"accrete: error: v.txt: line 1: 'measure' "
                                                   "expects a number of frames and optionally "
                                                   "full"});
}

TEST(Cli, AGuiScriptsFilesAreCheckedBeforeAnyWindow) {
  // A session's models must exist and its export folders be writable before it starts: found
  // out after minutes of planning, either would waste them.
  TempDir dir("scriptfiles");
  std::ofstream(dir / "notes.txt") << "not a model\n";
  std::ofstream(dir / "taken") << "the user's file\n";
  auto session = [&](const std::string& script) {
    std::ofstream(dir / "s.txt") << script;
    return runAccrete({"gui", kDefaultModel.string(), "--script", "s.txt"}, dir.path());
  };
  const std::vector<std::string> before = entries(dir.path());

  ProcessResult r = session("timings off\nopen missing.stl\nwait\n");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(), std::vector<std::string>{
                              "accrete: error: s.txt: line 2: 'open': missing.stl: no such file"});
  r = session("open " + kDefaultModel.string() + " notes.txt\n");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(),
            std::vector<std::string>{"accrete: error: s.txt: line 1: 'open': notes.txt: not a "
                                     "model file (expected .stl, .obj, .ply, .off or .3mf)"});
  r = session("open\n");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(),
            std::vector<std::string>{
                "accrete: error: s.txt: line 1: 'open' takes at least 1 argument(s)"});

  r = session("wait\n\nexport taken\n");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(),
            std::vector<std::string>{"accrete: error: s.txt: line 3: 'export': taken: exists and "
                                     "is not a folder; choose another folder"});
  EXPECT_EQ(test::readFileBytes(dir / "taken"), "the user's file\n");
  r = session("wait\nexport .\n");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(), std::vector<std::string>{"accrete: error: s.txt: line 2: 'export': .: "
                                                   "exists and is not an accrete output folder; "
                                                   "choose another folder"});
  r = session("wait\nexport nowhere/out\n");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(), std::vector<std::string>{"accrete: error: s.txt: line 2: 'export': "
                                                   "nowhere/out: output folder's parent does not "
                                                   "exist"});
  r = session("export a b\n");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(), std::vector<std::string>{
                              "accrete: error: s.txt: line 1: 'export' takes 1 argument(s)"});
  std::filesystem::remove(dir / "s.txt");
  EXPECT_EQ(entries(dir.path()), before);
}

TEST(Cli, RenderOfAFolderNamesACorruptJointFile) {
  TempDir dir("badjoints");
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "plan", false));
  std::ofstream(dir / "plan" / "joints.csv", std::ios::app) << "7000,0.1,0.2,nan?,0,0,0,1\n";
  const ProcessResult r =
      runAccrete({"render", "plan", "--view", "robot", "--out", "x.png", "--quiet"}, dir.path());
  if (r.exitCode == 3)
    GTEST_SKIP() << "no EGL here: " << r.err;
  EXPECT_EQ(r.exitCode, 2);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.errLines()[0].find("joints.csv: line "), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Cli, RenderOfFailuresNeedsAVerifiedFolder) {
  TempDir dir("nofailures");
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "plan", false));
  const ProcessResult r = runAccrete(
      {"render", "plan", "--view", "toolpaths", "--failures", "--out", "x.png", "--quiet"},
      dir.path());
  if (r.exitCode == 3)
    GTEST_SKIP() << "no EGL here: " << r.err;
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(), std::vector<std::string>{"accrete: error: plan/report.json: has no "
                                                   "verification (plan without --no-verify, or "
                                                   "leave out --failures)"});
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Cli, RenderOfAFolderNamesACorruptToolpathFile) {
  TempDir dir("badcsv");
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "plan", false));
  std::ofstream(dir / "plan" / "toolpaths.csv", std::ios::app) << "3,0,1,0.5,zero\n";
  const ProcessResult r = runAccrete(
      {"render", "plan", "--view", "toolpaths", "--out", "x.png", "--quiet"}, dir.path());
  if (r.exitCode == 3)
    GTEST_SKIP() << "no EGL here: " << r.err;
  EXPECT_EQ(r.exitCode, 2);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.errLines()[0].find("toolpaths.csv: line "), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Cli, DecompositionReachesTheReportAndTheVoxels) {
  TempDir dir("decompose");
  ProcessResult r = runAccrete(
      {"plan", kDefaultModel.string(), "--strategy", "gcfa", "--out", "g", "--no-verify"},
      dir.path());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  r = runAccrete(
      {"plan", kDefaultModel.string(), "--strategy", "gcfa", "--support-missed", "--out", "s"},
      dir.path());
  ASSERT_TRUE(written(r)) << r.err;
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "p"));

  auto report = [&](const char* name) {
    return nlohmann::json::parse(test::readFileBytes(dir / name / "report.json"));
  };
  const nlohmann::json greedy = report("g"), supported = report("s"), governed = report("p");
  for (const nlohmann::json* j : {&greedy, &supported, &governed}) {
    const nlohmann::json& d = j->at("decomposition");
    for (const char* key :
         {"strategy", "layers", "missed_voxels", "support_voxels", "shadow_checks"})
      EXPECT_TRUE(d.contains(key)) << key;
    for (const char* key : {"peeling", "growing", "shadow", "total"})
      EXPECT_TRUE(d.at("seconds").at(key).is_number()) << key;
    EXPECT_TRUE(j->at("stages").at("decompose").at("seconds").is_number());
  }
  EXPECT_EQ(greedy["decomposition"]["strategy"], "gcfa");
  // The default grows the hook ungoverned: that loses no voxel there.
  EXPECT_EQ(governed["options"]["strategy"], "auto");
  EXPECT_EQ(governed["decomposition"]["strategy"], "sp-gcfa");
  EXPECT_EQ(governed["decomposition"]["ungoverned_layers_before_a_loss"], 0);
  EXPECT_EQ(governed["options"]["delta_f"], 1);
  const int64_t missed = greedy["decomposition"]["missed_voxels"].get<int64_t>();
  EXPECT_GT(missed, 0);
  EXPECT_EQ(governed["decomposition"]["missed_voxels"], 0);
  EXPECT_GT(supported["decomposition"]["support_voxels"].get<int64_t>(), 0);
  EXPECT_LT(supported["decomposition"]["missed_voxels"].get<int64_t>(), missed);

  // The supports are printed: layers over them, passes with the role support that cover them,
  // every bead resting on what was printed before, no support voxel beside the plate.
  EXPECT_GT(supported["surfaces"]["support_area_mm2"].get<double>(), 100.0);
  EXPECT_GT(supported["toolpaths"]["support_paths"].get<int64_t>(), 0);
  EXPECT_GE(supported["toolpaths"]["support_coverage"].get<double>(), 0.97);
  EXPECT_GT(supported["decomposition"]["support_volume_mm3"].get<double>(), 0.0);
  // Without supports, the layers keep their parts over the skin voxels that hold a wall up
  // (loadBearingSkin) and nothing else outside the model: a few square millimetres.
  EXPECT_GT(governed["surfaces"]["bearing_skin_voxels"].get<int64_t>(), 0);
  EXPECT_GT(governed["surfaces"]["support_area_mm2"].get<double>(), 0.0);
  EXPECT_LT(governed["surfaces"]["support_area_mm2"].get<double>(),
            0.5 * supported["surfaces"]["support_area_mm2"].get<double>());
  // The wall the hook's skin column holds up then rests on it: before, 0.37 % of the beads lay
  // farther than 1.5 layer heights from earlier material, up to 8 mm.
  r = runAccrete({"plan", kDefaultModel.string(), "--no-bearing-skin", "--out", "n", "--no-verify"},
                 dir.path());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json bare = report("n");
  EXPECT_EQ(bare["options"]["bearing_skin"], false);
  EXPECT_EQ(governed["options"]["bearing_skin"], true);
  EXPECT_EQ(bare["surfaces"]["bearing_skin_voxels"].get<int64_t>(), 0);
  EXPECT_EQ(bare["surfaces"]["support_area_mm2"].get<double>(), 0.0);
  const nlohmann::json& resting = governed.at("verify").at("checks").at("resting");
  EXPECT_LT(resting.at("fraction").get<double>(), 0.002) << resting["summary"];
  EXPECT_LT(resting.at("max_mm").get<double>(), 6.0) << resting["summary"];
  const nlohmann::json& checks = supported.at("verify").at("checks");
  EXPECT_TRUE(checks.at("voxel_order").at("passed").get<bool>()) << checks["voxel_order"].dump();
  EXPECT_EQ(checks.at("voxel_order").at("beside_the_plate").get<int64_t>(), 0);
  EXPECT_TRUE(checks.at("resting").at("passed").get<bool>()) << checks["resting"].dump();
  EXPECT_TRUE(checks.at("flow").at("passed").get<bool>()) << checks["flow"].dump();
  {
    std::ifstream csv(dir / "s" / "toolpaths.csv");
    std::string line;
    int64_t rows = 0, supportRows = 0;
    while (std::getline(csv, line)) {
      ++rows;
      supportRows += line.ends_with(",support");
    }
    EXPECT_GT(supportRows, 100);
    EXPECT_LT(supportRows, rows / 2);
  }
  {
    const core::PlyFile ply = core::readPly(dir / "s" / "layers.ply");
    const auto flag = core::plyColumnAsDouble(*ply.find("face"), "support", "layers.ply");
    EXPECT_GT(std::count(flag.begin(), flag.end(), 1.0), 100);
    const core::PlyFile plain = core::readPly(dir / "p" / "layers.ply");
    const auto skin = core::plyColumnAsDouble(*plain.find("face"), "support", "layers.ply");
    EXPECT_GT(std::count(skin.begin(), skin.end(), 1.0), 0);
    EXPECT_LT(std::count(skin.begin(), skin.end(), 1.0), std::count(flag.begin(), flag.end(), 1.0));
  }

  // voxels.ply carries G, F~ and the flags; the missed count matches the report.
  for (const char* name : {"g", "s"}) {
    const core::PlyFile ply = core::readPly(dir / name / "voxels.ply");
    const core::PlyElement& v = *ply.find("vertex");
    const auto layer = core::plyColumnAsDouble(v, "layer", "voxels.ply");
    const auto flag = core::plyColumnAsDouble(v, "missed", "voxels.ply");
    const auto support = core::plyColumnAsDouble(v, "support", "voxels.ply");
    const auto peel = core::plyColumnAsDouble(v, "peel", "voxels.ply");
    int64_t flagged = 0, supports = 0;
    for (size_t n = 0; n < layer.size(); ++n) {
      EXPECT_EQ(flag[n] != 0, layer[n] == 0);
      EXPECT_GE(peel[n], 1.0);
      flagged += flag[n] != 0;
      supports += support[n] != 0;
    }
    const nlohmann::json j = report(name);
    EXPECT_EQ(flagged, j.at("decomposition").at("missed_voxels").get<int64_t>()) << name;
    EXPECT_EQ(supports, j.at("decomposition").at("support_voxels").get<int64_t>()) << name;
    EXPECT_EQ(int64_t(layer.size()),
              j.at("voxels").at("count").get<int64_t>() + supports); // supports are extra
  }

  // Bad values are one-line errors.
  r = runAccrete({"plan", kDefaultModel.string(), "--strategy", "best"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(), std::vector<std::string>{"accrete: error: --strategy: expected auto, "
                                                   "gcfa, sp-gcfa or pg-sp-gcfa, got 'best'"});
  r = runAccrete({"plan", kDefaultModel.string(), "--delta-f", "0"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines().size(), 1u);
}

TEST(Cli, MachineOutputsOfTheDefaultModelReproduceItsToolPaths) {
  TempDir dir("machine");
  const std::filesystem::path out = dir.path() / "hook.accrete";
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(out));
  const core::PlanFolder folder = core::readPlanFolder(out);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> samples;
  for (const core::Toolpath& p : folder.toolpaths)
    for (size_t i = 0; i < p.points.size(); ++i)
      samples.emplace_back(p.points[i], p.directions[i]);
  const nlohmann::json& robot = folder.report.at("robot");
  for (const char* key : {"samples", "unreachable", "max_joint_step_deg", "joint_travel_rad",
                          "fabrication_minutes", "seconds"})
    EXPECT_TRUE(robot.at(key).is_number()) << key;
  EXPECT_EQ(robot.at("samples").get<int64_t>(), int64_t(samples.size()));

  // joints.csv: every configuration puts its sample at the nozzle tip, along the nozzle.
  const core::JointRows& rows = folder.robot;
  ASSERT_FALSE(rows.joints.empty());
  // A sample where a winding joint lifts off and resumes (a windup) has two rows.
  EXPECT_EQ(int64_t(rows.joints.size()) + robot.at("unreachable").get<int64_t>(),
            int64_t(samples.size()) + robot.at("windups").get<int64_t>());
  const core::RobotCell& cell = folder.cell;
  const Eigen::Vector3d up = -cell.nozzleAxis.normalized();
  double worstTip = 0.0, worstAxis = 0.0;
  for (size_t n = 0; n < rows.joints.size(); ++n) {
    ASSERT_LT(size_t(rows.sample[n]), samples.size());
    const auto& [c, t] = samples[size_t(rows.sample[n])];
    const Eigen::Isometry3d part =
        cell.base * core::ur5Forward(rows.joints[n], cell.arm) * folder.flangeToPart;
    worstTip = std::max(worstTip, (part * c - cell.nozzleTip).norm());
    worstAxis = std::max(
        worstAxis, std::acos(std::clamp((part.linear() * t).normalized().dot(up), -1.0, 1.0)));
    if (n > 0 && rows.sample[n] == rows.sample[n - 1] + 1 && rows.extruding[n]) {
      EXPECT_LE((rows.joints[n] - rows.joints[n - 1]).cwiseAbs().maxCoeff(),
                robot.at("max_joint_step_deg").get<double>() * 3.14159265358979 / 180 + 1e-6);
    }
  }
  EXPECT_LT(worstTip, 0.01);
  EXPECT_LT(worstAxis * 180.0 / 3.14159265358979, 0.01);

  // robot.script: one joint move per configuration, the extruder switched around each run, and
  // the travels' waypoints between the runs, marked.
  std::ifstream script(out / "robot.script");
  std::string line;
  int64_t moves = 0, switches = 0, waypoints = 0;
  std::getline(script, line);
  EXPECT_EQ(line.rfind("# accrete", 0), 0u);
  bool defined = false, called = false;
  while (std::getline(script, line)) {
    defined |= line == "def accrete_print():";
    called |= line == "accrete_print()";
    const bool move = line.rfind("  movej([", 0) == 0;
    const bool travel = line.find("# travel") != std::string::npos;
    const bool piece = line.find("# along") != std::string::npos;
    moves += move && !travel && !piece;
    waypoints += move && travel;
    switches += line.rfind("  set_standard_digital_out(0, True)", 0) == 0;
  }
  EXPECT_TRUE(defined && called);
  EXPECT_EQ(moves, int64_t(rows.joints.size()));
  // Every travel retracts and approaches at least.
  EXPECT_GE(waypoints, 2 * robot.at("travels").get<int64_t>() - 1);
  EXPECT_GT(switches, 0);

  // print.gcode, read back and turned back through the table: the tool-path within 0.01 mm.
  std::ifstream gcode(out / "print.gcode");
  const core::GcodeOptions gcodeOptions;
  const std::vector<core::GcodeMove> moves5 = core::readGcode(gcode, gcodeOptions);
  // Each printed pose as its tip and nozzle axis over the part: a sample turning the head in
  // place shares its point with the ones before it.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> printed;
  for (size_t i = 0; i < moves5.size(); ++i) {
    // A path starts where the travel comes down (the last G0 before its G1s).
    const bool start = moves5[i].rapid && i + 1 < moves5.size() && !moves5[i + 1].rapid;
    if ((!moves5[i].rapid && !moves5[i].along) || start)
      printed.emplace_back(
          core::machineToTable(Eigen::Vector3d(moves5[i].x, moves5[i].y, moves5[i].z),
                               moves5[i].tilt, moves5[i].c, gcodeOptions.kinematics),
          core::directionToTable(Eigen::Vector3d::UnitZ(), moves5[i].tilt, moves5[i].c,
                                 gcodeOptions.kinematics));
  }
  // In order, but for the samples the table cannot tilt to, each reported and each beyond the
  // tilt's travel or left alone between them (table_gcode_test has such samples).
  const nlohmann::json& report = folder.report.at("gcode");
  const double maxTilt = report.at("tilt_limits_deg").at(1).get<double>();
  auto beyond = [&](size_t i) {
    // toolpaths.csv holds the directions to 6 decimals: a sample on the limit may go either way.
    return std::acos(std::clamp(samples[i].second.normalized().z(), -1.0, 1.0)) * 180.0 /
               3.14159265358979 >
           maxTilt - 0.01;
  };
  auto mayBeLeftOut = [&](size_t i) {
    return beyond(i) || (i > 0 && beyond(i - 1)) || (i + 1 < samples.size() && beyond(i + 1));
  };
  size_t next = 0;
  int64_t leftOut = 0;
  // The axis within 1 degree: the tilt and C are written to 3 decimals, and near the vertical C
  // is held (report.json's max_held_error_deg).
  const double axisTolerance = std::cos(1.0 * 3.14159265358979 / 180.0);
  auto at = [&](const std::pair<Eigen::Vector3d, Eigen::Vector3d>& p, size_t i) {
    return (p.first - samples[i].first).norm() < 0.01 &&
           p.second.dot(samples[i].second.normalized()) > axisTolerance;
  };
  for (const auto& p : printed) {
    for (; next < samples.size() && !at(p, next); ++next, ++leftOut)
      EXPECT_TRUE(mayBeLeftOut(next)) << "sample " << next << " is missing from print.gcode";
    ASSERT_LT(next, samples.size()) << "print.gcode goes where no sample is";
    ++next;
  }
  for (; next < samples.size(); ++next, ++leftOut)
    EXPECT_TRUE(mayBeLeftOut(next)) << "sample " << next << " is missing from print.gcode";
  EXPECT_EQ(leftOut, report.at("left_out").get<int64_t>());
  EXPECT_LE(report.at("beyond_limits").get<int64_t>(), leftOut);
  // The default model's hanging leg is printed from below, and its heads turn within the
  // tilt's travel: none is left out.
  EXPECT_EQ(leftOut, 0);
  EXPECT_EQ(report.at("samples").get<int64_t>(), int64_t(samples.size()));
}

TEST(Cli, VerifyRechecksAFolderFromItsFilesAsPlanDid) {
  TempDir dir("verify");
  // The plan verified as it was written, and the same files without that section, verified
  // afterwards.
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "a"));
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "b", false));
  std::map<std::string, std::string> before;
  for (const std::string& name : entries(dir / "b"))
    before[name] = test::readFileBytes(dir / "b" / name);
  EXPECT_FALSE(nlohmann::json::parse(before["report.json"]).contains("verify"));

  const ProcessResult r = runAccrete({"verify", "b", "--json", "b.json", "--quiet"}, dir.path());
  ASSERT_TRUE(written(r)) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  // The folder is only read.
  for (const std::string& name : entries(dir / "b"))
    EXPECT_EQ(test::readFileBytes(dir / "b" / name), before[name]) << name;
  // A table of the nine checks, then the summary line; the exit status says whether they hold.
  const std::vector<std::string> lines = r.outLines();
  ASSERT_EQ(lines.size(), 11u) << r.out;
  EXPECT_EQ(lines[0].rfind("check", 0), 0u);
  int failing = 0;
  for (size_t i = 1; i <= 9; ++i)
    failing += lines[i].find(" FAIL ") != std::string::npos;
  EXPECT_EQ(r.exitCode, failing ? 4 : 0);
  EXPECT_EQ(lines[10].rfind("accrete: verify: b: ", 0), 0u) << lines[10];

  // The JSON is the section `accrete plan` put into its report, figure for figure.
  const nlohmann::json json = nlohmann::json::parse(test::readFileBytes(dir / "b.json"));
  const nlohmann::json report =
      nlohmann::json::parse(test::readFileBytes(dir / "a" / "report.json"));
  EXPECT_EQ(withoutMeasurements(json), withoutMeasurements(report.at("verify")));
  EXPECT_EQ(report.at("verify").at("passed").get<bool>(), r.exitCode == 0);
  EXPECT_EQ(json.at("checks").size(), 9u);
}

TEST(Cli, RobotScriptLaysWhatTheToolPathsStateUnderEitherFlowControl) {
  // Speed control (the default) times each printing move by its extrusion; analog control
  // keeps the print feed and sets the extruder's rate on an analog output. Either way the
  // robot lays what toolpaths.csv states, segment by segment, as the verification reads it.
  TempDir dir("flow");
  for (const std::string control : {"speed", "analog"}) {
    SCOPED_TRACE(control);
    if (control == "speed") {
      ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / control));
    } else {
      const ProcessResult r =
          runAccrete({"plan", kDefaultModel.string(), "--out", control, "--flow-control", control,
                      "-q", "--extruder-analog-output", "1"},
                     dir.path());
      ASSERT_TRUE(written(r)) << r.err;
    }
    const nlohmann::json report =
        nlohmann::json::parse(test::readFileBytes(dir / control / "report.json"));
    const nlohmann::json& extruder = report.at("robot").at("extruder");
    EXPECT_EQ(extruder.at("flow_control").get<std::string>(), control);
    const std::string script = test::readFileBytes(dir / control / "robot.script");
    EXPECT_EQ(script.find("set_standard_analog_out(1, ") != std::string::npos, control == "analog");
    const nlohmann::json& sources = report.at("verify").at("checks").at("flow").at("sources");
    const double csv = sources.at("toolpaths.csv").at("within_share").get<double>();
    const double robot = sources.at("robot.script").at("within_share").get<double>();
    EXPECT_NEAR(robot, csv, 0.01);
    // The cross-section fills the space on 99 % of the extruding length, in every output.
    for (const char* source : {"toolpaths.csv", "print.gcode", "robot.script"})
      EXPECT_GE(sources.at(source).at("within_share").get<double>(), 0.99) << source;
    EXPECT_LE(extruder.at("max_tool_speed_mm_s").get<double>(),
              extruder.at("tool_speed_limit_mm_s").get<double>() * (1.0 + 1e-9));
    EXPECT_GE(extruder.at("moves_beyond_joint_speed").get<int64_t>(), 0);
    EXPECT_NEAR(sources.at("robot.script").at("extruding_mm").get<double>(),
                sources.at("toolpaths.csv").at("extruding_mm").get<double>(),
                0.02 * sources.at("toolpaths.csv").at("extruding_mm").get<double>());
    if (control == "speed")
      EXPECT_GT(extruder.at("max_tool_speed_mm_s").get<double>(),
                report.at("robot").at("print_feed_mm_s").get<double>());
    else
      EXPECT_NEAR(extruder.at("max_tool_speed_mm_s").get<double>(),
                  report.at("robot").at("print_feed_mm_s").get<double>(), 0.05);
  }
}

TEST(Cli, VerifyOfAnUnreadableFolderIsOneLine) {
  TempDir dir("verifybad");
  std::filesystem::create_directory(dir / "empty");
  ProcessResult r = runAccrete({"verify", "empty"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(),
            std::vector<std::string>{
                "accrete: error: empty: not an accrete output folder (no report.json)"});
  ASSERT_NO_FATAL_FAILURE(copyDefaultPlan(dir / "p", false));
  std::ofstream(dir / "p" / "toolpaths.csv", std::ios::app) << "3,0,1,0.5,zero\n";
  r = runAccrete({"verify", "p", "--json", "v.json"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_EQ(r.errLines()[0].rfind("accrete: error: p/toolpaths.csv: line ", 0), 0u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "v.json"));
  r = runAccrete({"verify"}, dir.path());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.errLines(),
            std::vector<std::string>{"accrete: error: verify: missing DIR (see accrete --help)"});
}
