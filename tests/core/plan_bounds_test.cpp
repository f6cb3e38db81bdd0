// Parts with many holes and cavities: every stage ends, within its time, with its progress moving.
#include "accrete/core/errors.h"
#include "accrete/core/plan.h"
#include "shapes.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <map>
#include <string>

using namespace accrete;

namespace {

// Counts each stage's reports and cancels the run once `limit` seconds have passed, so that a
// stage that never ends fails the test instead of hanging it.
class BoundedProgress : public core::Progress {
public:
  explicit BoundedProgress(double limit)
      : limit_(limit), start_(std::chrono::steady_clock::now()) {}
  std::map<std::string, int> reports;

protected:
  void onChange(std::string_view stage, double fraction, bool finished) override {
    if (!finished && fraction > 0.0 && fraction < 1.0)
      ++reports[std::string(stage)];
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() > limit_)
      cancel();
  }

private:
  double limit_;
  std::chrono::steady_clock::time_point start_;
};

double stageSeconds(const core::Plan& plan, const char* name) {
  const core::StageRecord* s = plan.stage(name);
  return s ? s->seconds : 0.0;
}

#ifdef NDEBUG
constexpr bool kTimed = true;
#else
constexpr bool kTimed = false;
#endif

} // namespace

// 36 channels, 12 along each axis at random, through a 64 mm block: the decomposition (shadow
// prevention and the growing field, §4.3-4.4) takes seconds, as on a solid part of its size.
TEST(ManyHoledBlock, DecomposesWithinThirtySeconds) {
  test::TempDir dir("drilled");
  test::writeOff(test::makeDrilledBlock(10, 3.6, 2.4, 12), dir / "drilled.off");
  BoundedProgress progress(120.0);
  core::Plan plan;
  plan.model.path = dir / "drilled.off";
  try {
    core::recomputePlan(plan, core::Stage::Load, {}, &progress, core::Stage::Grow);
  } catch (const core::Cancelled&) {
    FAIL() << "the decomposition did not end within 120 s (in the " << progress.stage()
           << " stage)";
  }
  EXPECT_GT(plan.decomposition.growing.layers, 10);
  EXPECT_EQ(plan.decomposition.growing.missed, 0);
  // The decomposition's progress moves inside it, not only at its ends.
  EXPECT_GE(progress.reports["peel"], 10);
  EXPECT_GE(progress.reports["grow"], 10);
  if (kTimed) {
    EXPECT_LE(stageSeconds(plan, "peel") + stageSeconds(plan, "grow"), 30.0);
  }
}

// A lattice of bars (48 channels): the arm reaches some samples with its elbow near the fold,
// where two neighbouring configurations lie either side of +-pi. The elbow cannot wind through
// the fold, so the run is not unwrapped across it (a split there never fitted the limits, and
// split again without end); every configuration stays within the limits.
TEST(ManyHoledBlock, LatticePlansToTheEndWithinTheJointLimits) {
  test::TempDir dir("lattice");
  test::writeOff(test::makeDrilledBlock(4, 8.0, 4.0, 16), dir / "lattice.off");
  BoundedProgress progress(400.0);
  core::Plan plan;
  try {
    plan = core::computePlan(dir / "lattice.off", {}, &progress);
  } catch (const core::Cancelled&) {
    FAIL() << "the plan did not end within 400 s (in the " << progress.stage() << " stage)";
  }
  const core::RobotPlan& r = plan.robot;
  ASSERT_GT(r.joints.size(), 1000u);
  int64_t folds = 0;
  for (size_t n = 0; n < r.joints.size(); ++n) {
    for (int j = 0; j < 6; ++j) {
      EXPECT_GE(r.joints[n][j], r.cell.arm.lower[j] - 1e-9) << n;
      EXPECT_LE(r.joints[n][j], r.cell.arm.upper[j] + 1e-9) << n;
    }
    if (n > 0 && r.extruding[n] && std::abs(r.joints[n][2] - r.joints[n - 1][2]) > M_PI)
      ++folds;
  }
  // Printing moves that swing the elbow the long way round are discontinuities, counted as such.
  EXPECT_LE(folds, r.discontinuities);
}

// A slab standing on a stem, the two boxes not welded: a valid solid whose shells touch face to
// face. Corefinement is undefined on it (CGAL crashed), so its layers are trimmed by its inside
// test, all of them, and counted (those it empties too).
TEST(TouchingShells, LayersAreTrimmedByTheInsideTest) {
  test::TempDir dir("stand");
  test::writeOff(test::merge(test::makeBox({-4, -4, 0}, {4, 4, 8}),
                             test::makeBox({-20, -20, 8}, {20, 20, 14})),
                 dir / "stand.off");
  core::Plan plan;
  plan.model.path = dir / "stand.off";
  core::recomputePlan(plan, core::Stage::Load, {}, nullptr, core::Stage::Surfaces);
  const core::WorkingSurfaces& s = plan.surfaces;
  ASSERT_GT(s.layers.size(), 10u);
  // Every isosurface, the emptied ones too (the gap fillers are made of trimmed layers).
  EXPECT_GE(s.trimFallbacks, int64_t(s.layers.size()) - s.gapFillers);
  // Nothing of a layer but its support lies outside the solid: each triangle's centroid is in
  // one of the boxes.
  for (const core::WorkingSurface& layer : s.layers)
    for (size_t k = 0; k < layer.mesh.triangles.size(); ++k) {
      if (k < layer.support.size() && layer.support[k])
        continue;
      const auto& t = layer.mesh.triangles[k];
      const Eigen::Vector3d c =
          (layer.mesh.vertices[size_t(t[0])] + layer.mesh.vertices[size_t(t[1])] +
           layer.mesh.vertices[size_t(t[2])]) /
          3.0;
      const double e = 1e-9;
      const bool stem = std::abs(c.x()) <= 4 + e && std::abs(c.y()) <= 4 + e && c.z() <= 8 + e;
      const bool slab = std::abs(c.x()) <= 20 + e && std::abs(c.y()) <= 20 + e && c.z() >= 8 - e &&
                        c.z() <= 14 + e;
      EXPECT_TRUE(stem || slab) << c.transpose();
    }
}
