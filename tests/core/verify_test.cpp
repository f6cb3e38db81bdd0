// The verification against plans made by hand: a clean one passes every check, and each way of
// breaking a plan is caught by the check that is about it.
#include "accrete/core/errors.h"
#include "accrete/core/geometry.h"
#include "accrete/core/plan.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/robot_poses.h"
#include "accrete/core/verify.h"
#include "shapes.h"
#include "temp_dir.h"
#include "voxel_shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

using namespace accrete;

namespace {

// A 10 x 10 x 3 mm block printed in three flat layers 1 mm apart (the default nozzle: path
// width and layer height 1 mm), each one serpentine path of lines 1 mm apart, sampled every
// 1 mm, straight up; each layer starts above where the one before ended.
core::Toolpaths blockPaths() {
  core::Toolpaths t;
  for (int layer = 1; layer <= 3; ++layer) {
    core::Toolpath p;
    p.layer = layer;
    std::vector<Eigen::Vector3d> line;
    for (int row = 0; row < 10; ++row)
      for (int col = 0; col < 10; ++col) {
        const int c = row % 2 == 0 ? col : 9 - col;
        line.emplace_back(-4.5 + c, -4.5 + row, double(layer));
      }
    if (layer % 2 == 0) // start above the end of the layer below
      std::reverse(line.begin(), line.end());
    p.points = line;
    p.directions.assign(line.size(), Eigen::Vector3d::UnitZ());
    p.flow.assign(line.size(), 1.0);
    t.samples += int64_t(line.size());
    t.paths.push_back(std::move(p));
  }
  t.pathWidth = 1.0;
  t.layerHeight = 1.0;
  for (const core::Toolpath& p : t.paths) {
    t.length += p.length();
    t.extrusion += p.extrusion(t.layerHeight);
  }
  return t;
}

core::Plan blockPlan(const core::Toolpaths& paths = blockPaths()) {
  core::Plan plan;
  plan.model.path = "block.stl";
  plan.model.format = "stl";
  plan.model.mesh = test::makeBox({-5, -5, 0}, {5, 5, 3});
  plan.model.size = {10, 10, 3};
  plan.model.volume = 300.0;
  // Voxels of 0.8 mm (the default for a 1 mm nozzle), each row of cells a layer of G.
  plan.voxels = test::gridOf({13, 13, 4}, 0.8, [](const Eigen::Vector3d&) { return true; });
  plan.platform.outline = {{-6, -6}, {6, -6}, {6, 6}, {-6, 6}};
  plan.decomposition.grid = plan.voxels;
  plan.decomposition.peeling.inverse.assign(size_t(plan.voxels.size()), 1);
  plan.decomposition.growing.layer.resize(size_t(plan.voxels.size()));
  plan.decomposition.growing.shadowed.assign(size_t(plan.voxels.size()), 0);
  for (size_t v = 0; v < plan.voxels.voxels.size(); ++v)
    plan.decomposition.growing.layer[v] = plan.voxels.voxels[v].z() + 1;
  plan.decomposition.growing.layers = 4;
  for (int i = 1; i <= 3; ++i) {
    core::WorkingSurface s;
    s.index = i;
    s.isovalue = i;
    s.mesh.vertices = {
        {-5, -5, double(i)}, {5, -5, double(i)}, {5, 5, double(i)}, {-5, 5, double(i)}};
    s.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    s.region = {0, 0};
    s.regions = 1;
    s.area = 100.0;
    plan.surfaces.layers.push_back(s);
    plan.surfaces.triangles += 2;
    plan.surfaces.regions += 1;
  }
  plan.toolpaths = paths;
  plan.robot = core::computeRobotPlan(plan.toolpaths, plan.platform, plan.model.mesh,
                                      plan.options.toolpaths.nozzle, plan.options.robot);
  return plan;
}

// The robot.script line of the move to configuration q; script.size() without one.
size_t moveLineOf(const std::vector<std::string>& script, const core::JointVector& q) {
  char start[160];
  std::snprintf(start, sizeof start, "  movej([%.6f, %.6f, %.6f, %.6f, %.6f, %.6f]", q[0], q[1],
                q[2], q[3], q[4], q[5]);
  for (size_t i = 0; i < script.size(); ++i)
    if (script[i].rfind(start, 0) == 0)
      return i;
  return script.size();
}

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    out.push_back(l);
  return out;
}

// A toolpaths.csv row's fields, and back.
std::vector<std::string> fieldsOf(const std::string& row) {
  std::vector<std::string> out(1);
  for (char c : row)
    if (c == ',')
      out.emplace_back();
    else
      out.back() += c;
  return out;
}
std::string rowOf(const std::vector<std::string>& fields) {
  std::string out;
  for (size_t i = 0; i < fields.size(); ++i)
    out += (i ? "," : "") + fields[i];
  return out;
}

// A robot.script movej line with joint j turned by `by` radians.
std::string withJointTurned(const std::string& line, int j, double by) {
  const size_t open = line.find('[') + 1, close = line.find(']');
  double q[6] = {};
  if (std::sscanf(line.c_str() + open, "%lf, %lf, %lf, %lf, %lf, %lf", &q[0], &q[1], &q[2], &q[3],
                  &q[4], &q[5]) != 6)
    throw std::runtime_error("not a movej line: " + line);
  q[j] += by;
  char joints[200];
  std::snprintf(joints, sizeof joints, "%.6f, %.6f, %.6f, %.6f, %.6f, %.6f", q[0], q[1], q[2], q[3],
                q[4], q[5]);
  return line.substr(0, open) + joints + line.substr(close);
}

std::string joined(const std::vector<std::string>& ls) {
  std::string out;
  for (const std::string& l : ls)
    out += l + "\n";
  return out;
}

core::Verification verifyFolder(const std::filesystem::path& folder) {
  return core::computeVerification(core::readVerifyInput(folder));
}

// Names of the checks that fail.
std::vector<std::string> failing(const core::Verification& v) {
  std::vector<std::string> out;
  for (const core::VerifyCheck& c : v.checks)
    if (!c.passed)
      out.push_back(c.name);
  return out;
}

bool fails(const core::Verification& v, const std::string& name) {
  const core::VerifyCheck* c = v.check(name);
  return c && c->ran && !c->passed;
}

class VerifyPlan : public ::testing::Test {
protected:
  void SetUp() override {
    plan_ = blockPlan();
    ASSERT_EQ(plan_.robot.unreachable, 0);
    core::writePlanOutputs(plan_, dir_.path());
  }
  std::filesystem::path file(const char* name) const { return dir_ / name; }

  test::TempDir dir_{"verify"};
  core::Plan plan_;
};

} // namespace

TEST_F(VerifyPlan, ACleanPlanPassesEveryCheck) {
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_EQ(v.checks.size(), 9u);
  for (const core::VerifyCheck& c : v.checks) {
    EXPECT_TRUE(c.ran) << c.name;
    EXPECT_TRUE(c.passed) << c.name << ": " << c.summary;
    EXPECT_TRUE(c.locations.empty()) << c.name;
  }
  EXPECT_TRUE(v.passed());
  EXPECT_EQ(core::verificationSummary(v), "all 9 checks hold");
  // Every bead rests one layer height up; the cross-section fills the space to the bead.
  const core::VerifyCheck& resting = *v.check("resting");
  EXPECT_EQ(resting.total, 3 * 99);
  EXPECT_NEAR(resting.figures["max_mm"].get<double>(), 1.0, 1e-3);
  EXPECT_NEAR(resting.figures["p50_mm"].get<double>(), 1.0, 1e-3);
  const auto& csv = v.check("flow")->figures["sources"]["toolpaths.csv"];
  EXPECT_NEAR(csv["ratio_p50"].get<double>(), 1.0, 1e-3);
  EXPECT_EQ(csv["within_share"].get<double>(), 1.0);
  // Every move of both programs was swept: robot.script's to the samples and the travels'
  // waypoints.
  const auto& moves = v.check("moves")->figures;
  size_t waypoints = 0;
  for (const auto& t : plan_.robot.travel)
    waypoints += t.size();
  EXPECT_GT(waypoints, 0u);
  EXPECT_EQ(moves["robot.script"]["moves"].get<int64_t>(), int64_t(300 + waypoints));
  EXPECT_GT(moves["print.gcode"]["moves"].get<int64_t>(), 300);
}

TEST_F(VerifyPlan, TheFilesAndThePlanInMemoryGiveTheSameVerdict) {
  const core::Verification fromFiles = verifyFolder(dir_.path());
  const core::Verification fromMemory = core::computeVerification(core::verifyInputOf(plan_));
  nlohmann::ordered_json a = core::verificationToJson(fromFiles);
  nlohmann::ordered_json b = core::verificationToJson(fromMemory);
  for (nlohmann::ordered_json* j : {&a, &b}) {
    j->erase("seconds");
    for (auto& [name, check] : (*j)["checks"].items()) {
      check.erase("seconds");
      if (check.contains("robot.script"))
        check["robot.script"].erase("seconds");
      if (check.contains("print.gcode"))
        check["print.gcode"].erase("seconds");
    }
  }
  EXPECT_EQ(a.dump(), b.dump());
}

TEST_F(VerifyPlan, ALayerLiftedThreeMillimetresDoesNotRest) {
  core::Toolpaths lifted = blockPaths();
  for (Eigen::Vector3d& p : lifted.paths[1].points)
    p.z() += 3.0;
  for (Eigen::Vector3d& p : lifted.paths[2].points)
    p.z() += 3.0;
  test::TempDir other("lifted");
  core::writePlanOutputs(blockPlan(lifted), other.path());
  const core::Verification v = verifyFolder(other.path());
  ASSERT_TRUE(fails(v, "resting"));
  const core::VerifyCheck& resting = *v.check("resting");
  EXPECT_EQ(resting.count, 99); // the lifted second layer; the third rests on it
  EXPECT_NEAR(resting.worst, 4.0, 1e-3);
  for (const core::VerifyLocation& l : resting.locations) {
    EXPECT_EQ(l.layer, 2);
    EXPECT_GT(l.value, 1.5);
  }
  EXPECT_TRUE(fails(v, "flow")); // 4 mm to fill under a 1 mm bead
}

TEST_F(VerifyPlan, ADirectionFlippedIntoThePartPutsTheHeadInIt) {
  // The third layer's 50th sample pointed down through the layers below.
  std::vector<std::string> rows = lines(readText(file("toolpaths.csv")));
  const size_t row = 1 + 200 + 49;
  std::vector<std::string> f = fieldsOf(rows[row]);
  ASSERT_EQ(f.size(), 12u)
      << rows[row]; // layer,region,path,x,y,z,tx,ty,tz,extrusion,thickness,role
  f[6] = "0.000000";
  f[7] = "0.000000";
  f[8] = "-1.000000";
  rows[row] = rowOf(f);
  writeText(file("toolpaths.csv"), joined(rows));
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(v, "head_printed"));
  const core::VerifyCheck& head = *v.check("head_printed");
  EXPECT_EQ(head.count, 1);
  ASSERT_EQ(head.locations.size(), 1u);
  EXPECT_EQ(head.locations[0].sample, 249);
  EXPECT_EQ(head.locations[0].layer, 3);
  // The machine outputs no longer match the direction: that is a mismatch of its own.
  EXPECT_TRUE(fails(v, "consistency"));
}

TEST_F(VerifyPlan, AHeadTiltedOverThePlateMeetsIt) {
  // The first layer's first row tilted 80 degrees towards +y, over the plate: the heater block
  // hangs below the tip, 1 mm over the plate, and into it.
  core::Toolpaths tilted = blockPaths();
  const Eigen::Vector3d lean(0.0, std::sin(80.0 * M_PI / 180.0), std::cos(80.0 * M_PI / 180.0));
  for (int i = 0; i < 10; ++i)
    tilted.paths[0].directions[size_t(i)] = lean;
  test::TempDir other("tilted");
  core::Plan plan = blockPlan(tilted);
  core::writePlanOutputs(plan, other.path());
  const core::Verification v = verifyFolder(other.path());
  ASSERT_TRUE(fails(v, "head_cell"));
  const core::VerifyCheck& cell = *v.check("head_cell");
  EXPECT_EQ(cell.count, 10);
  EXPECT_EQ(cell.figures["plate_contacts"].get<int64_t>(), 10);
  EXPECT_NEAR(cell.worst, 80.0, 1e-3);
  for (const core::VerifyLocation& l : cell.locations)
    EXPECT_LT(l.sample, 10);
}

TEST_F(VerifyPlan, APrintingMoveThatTurnsAJointPastTheStepIsCaught) {
  ASSERT_FALSE(verifyFolder(dir_.path())
                   .check("moves")
                   ->figures["robot.script"]["by_kind"]
                   .contains("a joint turning past the step as it prints"));
  // The 40th printing move's last joint a radian on (as a wrapped piece would turn it): the
  // part turns about the nozzle, the tip stays on the sample.
  std::vector<std::string> rows = lines(readText(file("robot.script")));
  int printing = 0;
  bool changed = false;
  for (std::string& r : rows) {
    if (r.find("movej([") == std::string::npos || r.find("t=") == std::string::npos ||
        ++printing != 40)
      continue;
    r = withJointTurned(r, 5, 1.0);
    changed = true;
    break;
  }
  ASSERT_TRUE(changed);
  writeText(file("robot.script"), joined(rows));
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(v, "moves"));
  const nlohmann::json& kinds = v.check("moves")->figures["robot.script"]["by_kind"];
  EXPECT_TRUE(kinds.contains("a joint turning past the step as it prints")) << kinds.dump();
}

TEST_F(VerifyPlan, APrintingMoveWhoseTipLeavesItsSegmentIsCaught) {
  const char* kind = "the tip off the segment it prints";
  ASSERT_FALSE(
      verifyFolder(dir_.path()).check("moves")->figures["robot.script"]["by_kind"].contains(kind));
  // A piece before the 40th printing move, at the 39th's configuration with the base turned by
  // 3 mrad: the tip swings about 1.3 mm off the segment between the two samples and back, the
  // extruder on.
  std::vector<std::string> rows = lines(readText(file("robot.script")));
  int printing = 0;
  size_t at = 0;
  std::string piece;
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string& r = rows[i];
    if (r.find("movej([") == std::string::npos || r.find("t=") == std::string::npos)
      continue;
    if (++printing == 39) {
      piece = withJointTurned(r, 0, 0.003);
      piece = piece.substr(0, piece.find(')', piece.find(']')) + 1) + "  # along";
    }
    if (printing == 40) {
      at = i;
      break;
    }
  }
  ASSERT_GT(at, 0u);
  rows.insert(rows.begin() + std::ptrdiff_t(at), piece);
  writeText(file("robot.script"), joined(rows));
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(v, "moves"));
  const core::VerifyCheck& moves = *v.check("moves");
  EXPECT_EQ(moves.figures["robot.script"]["by_kind"].value(kind, int64_t(0)), 1)
      << moves.figures.dump();
  // Located where the tip is off the segment into the sample it reaches.
  ASSERT_EQ(moves.locations.size(), 1u);
  const core::VerifyLocation& l = moves.locations[0];
  EXPECT_NE(l.what.find(kind), std::string::npos) << l.what;
  std::vector<Eigen::Vector3d> rowsAt;
  for (const core::Toolpath& p : plan_.toolpaths.paths)
    rowsAt.insert(rowsAt.end(), p.points.begin(), p.points.end());
  ASSERT_GE(l.sample, 0);
  ASSERT_LT(size_t(l.sample) + 1, rowsAt.size());
  const double off = std::sqrt(
      core::squaredDistanceToSegment(l.at, rowsAt[size_t(l.sample)], rowsAt[size_t(l.sample) + 1]));
  EXPECT_GT(off, 0.1);
  EXPECT_LT(off, 2.0);
}

TEST_F(VerifyPlan, APerturbedJointRowIsCaught) {
  std::vector<std::string> rows = lines(readText(file("joints.csv")));
  // Row 120's second joint, 0.1 rad off.
  std::string& r = rows[1 + 120];
  long long sample = 0;
  double q[6];
  int extruding = 0;
  ASSERT_EQ(std::sscanf(r.c_str(), "%lld,%lf,%lf,%lf,%lf,%lf,%lf,%d", &sample, &q[0], &q[1], &q[2],
                        &q[3], &q[4], &q[5], &extruding),
            8);
  char line[256];
  std::snprintf(line, sizeof line, "%lld,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%d", sample, q[0],
                q[1] + 0.1, q[2], q[3], q[4], q[5], extruding);
  r = line;
  writeText(file("joints.csv"), joined(rows));
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(v, "consistency"));
  const core::VerifyCheck& c = *v.check("consistency");
  ASSERT_FALSE(c.locations.empty());
  EXPECT_EQ(c.locations[0].sample, 120);
  EXPECT_NE(c.summary.find("joints.csv rows do not put their sample under the nozzle"),
            std::string::npos)
      << c.summary;
  EXPECT_NE(c.summary.find("robot.script moves differ from their joints.csv rows"),
            std::string::npos)
      << c.summary;
}

TEST(VerifyTravels, ATravelThatWouldCutThroughAPrintedWallGoesAroundIt) {
  // A wall 7 mm high along y = 0, then a line on either side of it at the first layer's height:
  // retracting 5 mm and crossing straight over would take the head through the wall.
  core::Toolpaths t;
  auto line = [&](int layer, double y, double z, bool reversed) {
    core::Toolpath p;
    p.layer = layer;
    for (int i = 0; i <= 8; ++i)
      p.points.emplace_back(reversed ? 4.0 - i : -4.0 + i, y, z);
    p.directions.assign(p.points.size(), Eigen::Vector3d::UnitZ());
    p.flow.assign(p.points.size(), 1.0);
    t.samples += int64_t(p.points.size());
    t.paths.push_back(std::move(p));
  };
  for (int layer = 1; layer <= 7; ++layer)
    line(layer, 0.0, double(layer), layer % 2 == 0);
  line(8, -5.0, 1.0, false);
  line(8, 5.0, 1.0, true);
  t.pathWidth = t.layerHeight = 1.0;
  for (const core::Toolpath& p : t.paths) {
    t.length += p.length();
    t.extrusion += p.extrusion(t.layerHeight);
  }
  core::Plan plan = blockPlan(t);
  ASSERT_EQ(plan.robot.unreachable, 0);
  EXPECT_EQ(plan.robot.travelsBlocked, 0);
  EXPECT_GE(plan.robot.travelsLifted + plan.robot.travelsSearched, 1);
  // The travel into the last line passes above the wall's top, clear of it.
  const size_t into = plan.robot.joints.size() - 9;
  ASSERT_FALSE(plan.robot.extruding[into]);
  const core::RobotCell& cell = plan.robot.cell;
  double highest = 0.0;
  for (const core::JointVector& q : plan.robot.travel[into]) {
    const Eigen::Isometry3d part =
        cell.base * core::ur5Forward(q, cell.arm) * plan.robot.flangeToPart;
    highest = std::max(highest, (part.inverse() * cell.nozzleTip).z());
  }
  EXPECT_GT(highest, 7.5);
  test::TempDir dir("wall");
  core::writePlanOutputs(plan, dir.path());
  const core::Verification v = verifyFolder(dir.path());
  const core::VerifyCheck& moves = *v.check("moves");
  EXPECT_EQ(moves.figures["robot.script"]["failing"].get<int64_t>(), 0) << moves.summary;
  EXPECT_EQ(moves.figures["print.gcode"]["failing"].get<int64_t>(), 0) << moves.summary;
  // Straight across, as the travel would go without its waypoints, it meets the wall.
  core::Plan direct = plan;
  direct.robot.travel[into].clear();
  test::TempDir other("wall-direct");
  core::writePlanOutputs(direct, other.path());
  const core::Verification w = verifyFolder(other.path());
  EXPECT_GT(w.check("moves")->figures["robot.script"]["failing"].get<int64_t>(), 0);
}

TEST_F(VerifyPlan, ARobotMoveThatSweepsThroughThePartIsCaught) {
  // Between two samples of the third layer, a move to the same point 2 mm down, inside the
  // second layer's beads.
  const size_t at = 250; // configuration index (every sample is reachable)
  const core::Toolpath& layer3 = plan_.toolpaths.paths[2];
  const Eigen::Vector3d below = layer3.points[50] - Eigen::Vector3d(0, 0, 2.0);
  const core::RobotCell& cell = plan_.robot.cell;
  const double angle = 2.0 * M_PI * plan_.robot.rotation[at] / plan_.robot.rotations;
  const Eigen::Isometry3d part = core::partPose(below, Eigen::Vector3d::UnitZ(), angle, cell);
  const core::JointVector& reference = plan_.robot.joints[at];
  const std::vector<core::JointVector> q = core::ur5Inverse(
      cell.base.inverse() * part * plan_.robot.flangeToPart.inverse(), cell.arm, &reference);
  ASSERT_FALSE(q.empty());
  std::vector<std::string> script = lines(readText(file("robot.script")));
  const size_t insertAt = moveLineOf(script, plan_.robot.joints[at]) + 1;
  ASSERT_GT(insertAt, 0u);
  char line[256];
  std::snprintf(line, sizeof line,
                "  movej([%.6f, %.6f, %.6f, %.6f, %.6f, %.6f], a=1.4, v=1.0, r=0)", q[0][0],
                q[0][1], q[0][2], q[0][3], q[0][4], q[0][5]);
  script.insert(script.begin() + long(insertAt), line);
  writeText(file("robot.script"), joined(script));
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(v, "moves"));
  const core::VerifyCheck& m = *v.check("moves");
  EXPECT_EQ(m.figures["robot.script"]["failing"].get<int64_t>(), 2); // down, and back up
  EXPECT_EQ(m.figures["print.gcode"]["failing"].get<int64_t>(), 0);
  ASSERT_FALSE(m.locations.empty());
  EXPECT_NE(m.locations[0].what.find("the head into the printed part"), std::string::npos)
      << m.locations[0].what;
  EXPECT_EQ(m.locations[0].layer, 3);
}

TEST_F(VerifyPlan, AGcodeMoveThroughThePartCountsOnceWithItsPieces) {
  // Before a printing move of the third layer, twice a pose 2 mm down inside the layers below:
  // marked as pieces of that move ("; along"), the move fails once; unmarked, each is a move
  // of its own and fails.
  const std::vector<std::string> original = lines(readText(file("print.gcode")));
  // The 50th printing move of the third path (the third layer's).
  size_t target = 0;
  for (size_t n = 0, path = 0, printing = 0; n < original.size() && target == 0; ++n) {
    path += original[n].rfind("; path ", 0) == 0;
    if (path == 3 && original[n].rfind("G1 ", 0) == 0 && ++printing == 50)
      target = n;
  }
  ASSERT_GT(target, 0u);
  ASSERT_EQ(plan_.toolpaths.paths[2].layer, 3);
  auto withPose = [&](const char* comment) {
    std::vector<std::string> g = original;
    std::string line = g[target];
    // The same X Y, tilt and C, 2 mm lower, extruding nothing more than the line before.
    std::istringstream words(line);
    std::string word, out, e;
    const std::string& before = g[target - 1];
    e = before.substr(before.find(" E") + 1);
    e = e.substr(0, e.find(' '));
    while (words >> word) {
      if (word[0] == 'Z')
        word = "Z" + std::to_string(std::stod(word.substr(1)) - 2.0);
      else if (word[0] == 'E')
        word = e;
      else if (word[0] == 'F' || word[0] == ';')
        break;
      out += (out.empty() ? "" : " ") + word;
    }
    g.insert(g.begin() + long(target), 2, out + comment);
    writeText(file("print.gcode"), joined(g));
    return verifyFolder(dir_.path());
  };
  for (const bool piece : {true, false}) {
    const core::Verification v = withPose(piece ? " ; along" : "");
    ASSERT_TRUE(fails(v, "moves")) << piece;
    const nlohmann::ordered_json& g = v.check("moves")->figures["print.gcode"];
    if (piece)
      EXPECT_EQ(g["failing"].get<int64_t>(), 1);
    else
      EXPECT_GE(g["failing"].get<int64_t>(), 2);
    EXPECT_EQ(g["pieces"].get<int64_t>(), piece ? 2 : 0) << piece;
    EXPECT_EQ(v.check("moves")->figures["robot.script"]["failing"].get<int64_t>(), 0);
  }
}

TEST_F(VerifyPlan, ADeletedSampleIsLeftOutAndCounted) {
  // Sample 150 gone from joints.csv and its move from robot.script.
  std::vector<std::string> rows = lines(readText(file("joints.csv")));
  rows.erase(rows.begin() + 1 + 150);
  writeText(file("joints.csv"), joined(rows));
  std::vector<std::string> script = lines(readText(file("robot.script")));
  const size_t line = moveLineOf(script, plan_.robot.joints[150]);
  ASSERT_LT(line, script.size());
  script.erase(script.begin() + long(line));
  writeText(file("robot.script"), joined(script));
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(v, "completeness"));
  const core::VerifyCheck& c = *v.check("completeness");
  EXPECT_EQ(c.count, 1);
  ASSERT_EQ(c.locations.size(), 1u);
  EXPECT_EQ(c.locations[0].sample, 150);
  EXPECT_EQ(c.figures["missing_from_joints"].get<int64_t>(), 1);
  EXPECT_EQ(c.figures["missing_from_robot_script"].get<int64_t>(), 1);
  EXPECT_EQ(c.figures["missing_from_gcode"].get<int64_t>(), 0);
  // The beads into it and out of it are not printed: 2 mm.
  EXPECT_EQ(c.figures["robot_beads_not_printed"].get<int64_t>(), 2);
  EXPECT_NEAR(c.figures["robot_extrusion_left_out_mm"].get<double>(), 2.0, 1e-3);
  EXPECT_NEAR(c.worst, 2.0, 1e-3);
}

TEST_F(VerifyPlan, ASegmentTravelledOverIsNotPrintedAndCounted) {
  // The move into sample 150 made a travel: joints.csv says it does not extrude, and robot.script
  // switches the extruder off for it, as the planner does where the head would meet a bead.
  std::vector<std::string> rows = lines(readText(file("joints.csv")));
  ASSERT_EQ(rows[1 + 150].back(), '1');
  rows[1 + 150].back() = '0';
  writeText(file("joints.csv"), joined(rows));
  std::vector<std::string> script = lines(readText(file("robot.script")));
  const size_t line = moveLineOf(script, plan_.robot.joints[150]);
  ASSERT_LT(line, script.size());
  script.insert(script.begin() + long(line) + 1, "  set_standard_digital_out(0, True)");
  script.insert(script.begin() + long(line), "  set_standard_digital_out(0, False)");
  writeText(file("robot.script"), joined(script));
  // report.json counts the segment; until it does, the files and it disagree.
  EXPECT_NE(verifyFolder(dir_.path())
                .check("consistency")
                ->summary.find("unprinted segments: report.json says 0, the files hold 1"),
            std::string::npos);
  nlohmann::json report = nlohmann::json::parse(readText(file("report.json")));
  report["robot"]["unprinted_segments"] = 1;
  writeText(file("report.json"), report.dump(2));
  const core::Verification v = verifyFolder(dir_.path());
  EXPECT_FALSE(fails(v, "consistency"));
  ASSERT_TRUE(fails(v, "completeness"));
  const core::VerifyCheck& c = *v.check("completeness");
  EXPECT_EQ(c.count, 1);
  ASSERT_EQ(c.locations.size(), 1u);
  EXPECT_EQ(c.locations[0].sample, 150);
  EXPECT_EQ(c.locations[0].what, "bead not printed by robot.script");
  EXPECT_EQ(c.figures["missing_from_joints"].get<int64_t>(), 0);
  EXPECT_EQ(c.figures["robot_beads_not_printed"].get<int64_t>(), 1);
  EXPECT_EQ(c.counted, "samples left out or not printed");
}

TEST_F(VerifyPlan, SamplesTheToolPathsLeftOutAreCounted) {
  // The tool-path stage left two samples out (no direction kept the head out of the cell): they
  // are not in toolpaths.csv, and report.json counts and locates them.
  ASSERT_FALSE(fails(verifyFolder(dir_.path()), "completeness"));
  nlohmann::json report = nlohmann::json::parse(readText(file("report.json")));
  const Eigen::Vector3d at =
      plan_.toolpaths.paths.back().points.back() + Eigen::Vector3d(0, 0, 0.3);
  report["toolpaths"]["cell_contacts"] = 2;
  report["toolpaths"]["cell_contacts_at_mm"] = {{at.x(), at.y(), at.z()}, {0.0, 0.0, 0.0}};
  writeText(file("report.json"), report.dump(2));
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(v, "completeness"));
  const core::VerifyCheck& c = *v.check("completeness");
  EXPECT_EQ(c.count, 2);
  EXPECT_EQ(c.figures["left_out_of_toolpaths"].get<int64_t>(), 2);
  ASSERT_EQ(c.locations.size(), 2u);
  EXPECT_EQ(c.locations[0].sample, -1);
  EXPECT_EQ(c.locations[0].layer, plan_.toolpaths.paths.back().layer);
  EXPECT_LT((c.locations[0].at - at).norm(), 1e-9);
  EXPECT_EQ(c.locations[0].what,
            "left out of toolpaths.csv (the head would meet the plate or its adapter)");
  EXPECT_NE(c.summary.find("(toolpaths.csv 2, "), std::string::npos) << c.summary;
  EXPECT_FALSE(fails(v, "consistency"));
  // And one more where every direction put the head into a bead laid before it.
  report["toolpaths"]["bead_contacts"] = 1;
  report["toolpaths"]["bead_contacts_at_mm"] = {{at.x(), at.y(), at.z() + 0.1}};
  writeText(file("report.json"), report.dump(2));
  const core::Verification w = verifyFolder(dir_.path());
  const core::VerifyCheck& d = *w.check("completeness");
  EXPECT_EQ(d.count, 3);
  EXPECT_EQ(d.figures["left_out_of_toolpaths"].get<int64_t>(), 3);
  ASSERT_EQ(d.locations.size(), 3u);
  EXPECT_EQ(d.locations[2].what,
            "left out of toolpaths.csv (the head would meet a bead laid before)");
}

TEST_F(VerifyPlan, DoubleExtrusionIsOverExtrusion) {
  std::vector<std::string> rows = lines(readText(file("toolpaths.csv")));
  for (size_t i = 1 + 100; i < 1 + 200; ++i) { // the second layer
    std::vector<std::string> f = fieldsOf(rows[i]);
    char value[32];
    std::snprintf(value, sizeof value, "%.4f", 2.0 * std::stod(f.at(9)));
    f[9] = value;
    rows[i] = rowOf(f);
  }
  writeText(file("toolpaths.csv"), joined(rows));
  const core::Verification v = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(v, "flow"));
  const auto& csv = v.check("flow")->figures["sources"]["toolpaths.csv"];
  EXPECT_NEAR(csv["over_share"].get<double>(), 1.0 / 3.0, 1e-3);
  // print.gcode and robot.script were written from the plan: they still lay a bead each.
  EXPECT_EQ(v.check("flow")->figures["sources"]["print.gcode"]["within_share"].get<double>(), 1.0);
  EXPECT_TRUE(fails(v, "consistency")); // the extrusion no longer adds up to the report's
}

TEST_F(VerifyPlan, AVoxelWithNothingEarlierUnderItIsCaught) {
  core::Decomposition d = plan_.decomposition;
  // A voxel of the top row put in the first layer: nothing earlier holds it.
  const int32_t v = d.grid.voxelAt({6, 6, 3});
  ASSERT_GE(v, 0);
  d.growing.layer[size_t(v)] = 1;
  core::writeVoxelsPly(d.grid, file("voxels.ply"), &d);
  const core::Verification result = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(result, "voxel_order"));
  const core::VerifyCheck& c = *result.check("voxel_order");
  EXPECT_EQ(c.figures["resting_on_nothing"].get<int64_t>(), 1);
  ASSERT_EQ(c.locations.size(), 1u);
  EXPECT_NEAR(c.locations[0].at.z(), 0.8 * 3.5, 1e-9);
}

TEST_F(VerifyPlan, AnEnclosedVoxelIsCaught) {
  core::Decomposition d = plan_.decomposition;
  // The centre voxel of the second row printed last, after everything around it.
  const int32_t v = d.grid.voxelAt({6, 6, 1});
  d.growing.layer[size_t(v)] = 9;
  core::writeVoxelsPly(d.grid, file("voxels.ply"), &d);
  const core::Verification result = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(result, "voxel_order"));
  EXPECT_EQ(result.check("voxel_order")->figures["enclosed"].get<int64_t>(), 1);
}

TEST_F(VerifyPlan, ALayerThatFoldsOrCrossesItselfIsCaught) {
  core::WorkingSurfaces surfaces = plan_.surfaces;
  core::TriangleMesh& m = surfaces.layers[1].mesh; // flat at z = 2
  // A flap of the same region, folded back over the square along its edge y = 5 and turned
  // down through it.
  m.vertices.push_back({0.0, 2.0, 2.5});
  m.vertices.push_back({1.0, 3.0, 1.5});
  m.triangles.push_back({3, 2, 4}); // folded back over the square: turns by about 170 deg
  m.triangles.push_back({4, 5, 3}); // ... and on through the square
  surfaces.layers[1].region = {0, 0, 0, 0};
  core::writeLayersPly(surfaces, file("layers.ply"));
  const core::Verification result = verifyFolder(dir_.path());
  ASSERT_TRUE(fails(result, "surfaces"));
  const core::VerifyCheck& c = *result.check("surfaces");
  EXPECT_GE(c.figures["folded_edges"].get<int64_t>(), 1);
  EXPECT_EQ(c.figures["self_intersecting_regions"].get<int64_t>(), 1);
  EXPECT_EQ(c.figures["regions"].get<int64_t>(), 3);
  ASSERT_FALSE(c.locations.empty());
  EXPECT_EQ(c.locations[0].layer, 2);
  EXPECT_EQ(c.locations[0].what, "region crossing itself");
}

TEST_F(VerifyPlan, AReportThatDisagreesWithItsFilesIsCaught) {
  nlohmann::json report = nlohmann::json::parse(readText(file("report.json")));
  report["toolpaths"]["samples"] = 299;
  writeText(file("report.json"), report.dump(2));
  const core::Verification v = verifyFolder(dir_.path());
  EXPECT_EQ(failing(v), std::vector<std::string>{"consistency"});
  EXPECT_NE(v.check("consistency")->summary.find("tool-path samples: report.json says 299"),
            std::string::npos);
}

TEST_F(VerifyPlan, AnUnreadableFolderNamesTheFileAndLine) {
  std::string script = readText(file("robot.script"));
  script.replace(script.rfind("end\n"), 4, "  popup(\"hello\")\nend\n");
  writeText(file("robot.script"), script);
  try {
    core::readVerifyInput(dir_.path());
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.file(), file("robot.script").string());
    EXPECT_EQ(std::string(e.what()).rfind("line ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("unsupported statement 'popup'"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(file("report.json"));
  EXPECT_THROW(core::readVerifyInput(dir_.path()), core::Error);
}

namespace {

// A cylinder 8 mm in radius and 40 mm tall leaning 35 degrees.
core::TriangleMesh leaningCylinder() {
  core::TriangleMesh m;
  constexpr int kAround = 96, kUp = 40;
  const double lean = std::tan(35.0 * M_PI / 180.0);
  for (int k = 0; k <= kUp; ++k)
    for (int i = 0; i < kAround; ++i) {
      const double a = 2.0 * M_PI * i / kAround, z = 40.0 * k / kUp;
      m.vertices.emplace_back(8.0 * std::cos(a) + z * lean, 8.0 * std::sin(a), z);
    }
  for (int k = 0; k < kUp; ++k)
    for (int i = 0; i < kAround; ++i) {
      const int a = k * kAround + i, b = k * kAround + (i + 1) % kAround;
      const int c = (k + 1) * kAround + (i + 1) % kAround, d = (k + 1) * kAround + i;
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  const int bottom = int(m.vertices.size());
  m.vertices.emplace_back(0.0, 0.0, 0.0);
  m.vertices.emplace_back(40.0 * lean, 0.0, 40.0);
  for (int i = 0; i < kAround; ++i) {
    m.triangles.push_back({bottom, (i + 1) % kAround, i});
    m.triangles.push_back({bottom + 1, kUp * kAround + i, kUp * kAround + (i + 1) % kAround});
  }
  return m;
}

} // namespace

TEST(VerifyWindups, ARunThatTurnsAJointPastItsRangeLiftsOffAndResumes) {
  // A cylinder 8 mm in radius and 40 mm tall leaning 35 degrees: its spirals wind a wrist joint
  // past its range within a path. Such a run is split where the joint would leave its limits,
  // the joint winds back over a travel, and the run resumes from the same sample.
  // Grown governed: its layers are nested shells, whose spirals wind round the cylinder (the
  // ungoverned growth's flat layers wind nothing past its range).
  const core::TriangleMesh m = leaningCylinder();
  test::TempDir dir("leaning");
  test::writeOff(m, dir / "leaning.off");
  core::PlanOptions governed;
  governed.decompose.grow.strategy = core::GrowStrategy::PgSpGcfa;
  const core::Plan plan = core::computePlan(dir / "leaning.off", governed);
  const core::RobotPlan& r = plan.robot;
  ASSERT_GT(r.windups, 0);
  // A run ends with room left to retract at the turn it has: the joint winds back a turn away
  // from the part, every windup clear.
  EXPECT_EQ(r.travelsBlocked, 0);
  int64_t again = 0;
  for (size_t n = 0; n < r.joints.size(); ++n) {
    for (int j = 0; j < 6; ++j) {
      EXPECT_GE(r.joints[n][j], r.cell.arm.lower[j] - 1e-9) << n;
      EXPECT_LE(r.joints[n][j], r.cell.arm.upper[j] + 1e-9) << n;
    }
    if (n > 0 && r.sample[n] == r.sample[n - 1]) {
      ++again;
      EXPECT_FALSE(r.extruding[n]); // reached again by the travel
    }
  }
  EXPECT_EQ(again, r.windups);
  // Every printing move, through its pieces, turns no joint further than a step: near its
  // limits the last joint is not wrapped round within a move.
  const double step = core::RobotOptions{}.maxJointStepDeg * M_PI / 180.0 + 1e-9;
  for (size_t n = 1; n < r.joints.size(); ++n) {
    if (!r.extruding[n])
      continue;
    const core::JointVector* from = &r.joints[n - 1];
    for (const core::JointVector& q : r.along[n]) {
      EXPECT_LE((q - *from).cwiseAbs().maxCoeff(), step) << n;
      from = &q;
    }
    EXPECT_LE((r.joints[n] - *from).cwiseAbs().maxCoeff(), step) << n;
  }
  std::filesystem::create_directories(dir / "plan");
  core::writePlanOutputs(plan, dir / "plan");
  const core::Verification v = verifyFolder(dir / "plan");
  EXPECT_TRUE(v.check("consistency")->passed) << v.check("consistency")->summary;
  const nlohmann::json& kinds = v.check("moves")->figures["robot.script"]["by_kind"];
  EXPECT_FALSE(kinds.contains("a joint beyond its limits")) << kinds.dump();
  // The planner sweeps the head along every move as verify does, with a smaller tolerance:
  // what verify finds on the way is among the printing moves and travels it counted.
  EXPECT_LE(v.check("moves")->figures["robot.script"]["failing"].get<int64_t>(),
            r.printingMovesInContact + r.travelsBlocked)
      << kinds.dump();
}

TEST(VerifyHeads, ASampleNoDirectionFreesOfTheBeadsIsLeftOutAndCounted) {
  // The leaning cylinder with a cone 70 degrees wide about the nozzle: where the layers curve
  // the cone meets the beads laid round a sample whichever way it points. Such samples are left
  // out of their paths (which end and resume around them), counted and located, and no sample
  // of toolpaths.csv puts the head into a bead.
  test::TempDir dir("wide-cone");
  test::writeOff(leaningCylinder(), dir / "leaning.off");
  core::PlanOptions options;
  options.decompose.grow.strategy = core::GrowStrategy::PgSpGcfa; // curved layers, as above
  options.toolpaths.nozzle.coneHalfAngleDeg = 70.0;
  const core::Plan plan = core::computePlan(dir / "leaning.off", options);
  const core::Toolpaths& t = plan.toolpaths;
  ASSERT_GT(t.beadContacts, 0);
  EXPECT_EQ(int64_t(t.beadContactsAt.size()), std::min<int64_t>(t.beadContacts, 100));
  std::filesystem::create_directories(dir / "plan");
  core::writePlanOutputs(plan, dir / "plan");
  const core::Verification v = verifyFolder(dir / "plan");
  EXPECT_TRUE(v.check("head_printed")->passed) << v.check("head_printed")->summary;
  const core::VerifyCheck& c = *v.check("completeness");
  EXPECT_EQ(c.figures["left_out_of_toolpaths"].get<int64_t>(), t.beadContacts + t.cellContacts);
  int64_t located = 0;
  for (const core::VerifyLocation& at : c.locations)
    located += at.what == "left out of toolpaths.csv (the head would meet a bead laid before)";
  EXPECT_EQ(located, std::min<int64_t>(t.beadContacts, 100));
}

TEST(VerifyResting, AnUndersideNearThePlateStandsOnAPrintedPad) {
  // A 20 x 20 mm slab 2 mm above the plate on a 4 x 4 mm stem. The layers grow from the plate:
  // without a pad the slab's first beads lie 2 mm over it with nothing printed between.
  const core::TriangleMesh table =
      test::merge(test::makeBox({-2, -2, 0}, {2, 2, 2}), test::makeBox({-10, -10, 2}, {10, 10, 5}));
  test::TempDir dir("pad");
  test::writeOff(table, dir / "table.off");
  auto planned = [&](double padHeight, const char* name) {
    core::PlanOptions options;
    // Governed, the slab's first layers reach under it from the plate (ungoverned, it grows
    // out from the stem's top, resting on what it grew from, and needs no pad).
    options.decompose.grow.strategy = core::GrowStrategy::PgSpGcfa;
    options.voxelize.padHeight = padHeight;
    const core::Plan plan = core::computePlan(dir / "table.off", options);
    std::filesystem::create_directories(dir / name);
    core::writePlanOutputs(plan, dir / name);
    return std::make_pair(plan.voxels, verifyFolder(dir / name));
  };
  const auto [padded, withPads] = planned(-1.0, "padded"); // two layer heights: 2 mm
  int64_t pads = 0;
  for (size_t v = 0; v < padded.voxels.size(); ++v) {
    if (!(padded.flags[v] & core::VoxelGrid::Support))
      continue;
    ++pads;
    const Eigen::Vector3d c = padded.cellCenter(padded.voxels[v]);
    EXPECT_LT(c.z(), 2.0);                                        // under the slab
    EXPECT_FALSE(std::abs(c.x()) < 2.0 && std::abs(c.y()) < 2.0); // not under the stem
  }
  EXPECT_GT(pads, 2 * 20 * 20); // two layers of cells under most of the slab
  const core::VerifyCheck& resting = *withPads.check("resting");
  EXPECT_TRUE(resting.passed) << resting.summary;
  EXPECT_TRUE(withPads.check("voxel_order")->passed) << withPads.check("voxel_order")->summary;

  const auto [bare, without] = planned(0.0, "bare");
  for (uint8_t f : bare.flags)
    EXPECT_FALSE(f & core::VoxelGrid::Support);
  EXPECT_FALSE(without.check("resting")->passed);
}

TEST(VerifyResting, GapFillersBridgeWhatNoIsovalueCanSplit) {
  // The default model's arch: under it G climbs many times slower than elsewhere, and along the
  // hanging leg's inner face it jumps, so no isovalue keeps every layer within the bound of the
  // material before it. Partial layers bridge those gaps, each printed before the layer it leads
  // up to, its isovalues that layer's previous one.
  test::TempDir dir("fillers");
  test::writeOff(test::makeHook(), dir / "hook.off");
  auto planned = [&](bool fillers, const char* name) {
    core::PlanOptions options;
    options.decompose.grow.strategy = core::GrowStrategy::PgSpGcfa; // where G climbs unevenly
    options.surfaces.gapFillers = fillers;
    core::Plan plan = core::computePlan(dir / "hook.off", options);
    std::filesystem::create_directories(dir / name);
    core::writePlanOutputs(plan, dir / name);
    return std::make_pair(std::move(plan), verifyFolder(dir / name));
  };
  const auto [bridged, withFillers] = planned(true, "bridged");
  const std::vector<core::WorkingSurface>& layers = bridged.surfaces.layers;
  int32_t fillers = 0;
  for (size_t n = 0; n < layers.size(); ++n) {
    EXPECT_EQ(layers[n].index, int32_t(n) + 1);
    if (!layers[n].gapFiller)
      continue;
    ++fillers;
    ASSERT_LT(n + 1, layers.size());
    EXPECT_GT(layers[n].area, 0.0);
    EXPECT_EQ(layers[n].isovalue, layers[n].previousIsovalue);
    // Ahead of a layer of the bounded spacing (or of another filler of the same gap).
    size_t next = n + 1;
    while (layers[next].gapFiller)
      ++next;
    EXPECT_EQ(layers[n].isovalue, layers[next].previousIsovalue);
  }
  EXPECT_EQ(fillers, bridged.surfaces.gapFillers);
  EXPECT_GT(fillers, 0);
  EXPECT_TRUE(withFillers.check("surfaces")->passed) << withFillers.check("surfaces")->summary;
  EXPECT_TRUE(withFillers.check("consistency")->passed)
      << withFillers.check("consistency")->summary;

  const auto [unbridged, without] = planned(false, "unbridged");
  EXPECT_EQ(unbridged.surfaces.gapFillers, 0);
  for (const core::WorkingSurface& layer : unbridged.surfaces.layers)
    EXPECT_FALSE(layer.gapFiller);
  // Fewer than half the beads beyond the bound remain (21 -> 8 when this was written).
  const int64_t far = withFillers.check("resting")->count,
                farWithout = without.check("resting")->count;
  EXPECT_GT(farWithout, 0);
  EXPECT_LT(2 * far, farWithout) << withFillers.check("resting")->summary;
}
