#include "accrete/core/errors.h"
#include "accrete/core/model.h"
#include "accrete/core/platform.h"
#include "shapes.h"

#include <gtest/gtest.h>

#include <numbers>

using namespace accrete;

namespace {

// Signed distance of p to the convex counter-clockwise polygon: negative inside.
double signedDistance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double inside = -1e300;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = (b - a).normalized();
    const Eigen::Vector2d outward(e.y(), -e.x());
    inside = std::max(inside, outward.dot(p - a));
  }
  return inside;
}

} // namespace

TEST(Platform, AutomaticPlateIsTheFootprintGrownByTheMargin) {
  const core::TriangleMesh box = test::makeBox({-10, -5, 0}, {10, 5, 7});
  core::PlatformOptions options;
  options.margin = 1.0;
  const core::Platform p = core::computePlatform(box, 0.8, options);
  ASSERT_GE(p.outline.size(), 8u);
  EXPECT_TRUE(p.automatic);
  // Every corner of the footprint is at least the margin inside; the plate is barely larger.
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(-10, -5), Eigen::Vector2d(10, -5),
                                   Eigen::Vector2d(10, 5), Eigen::Vector2d(-10, 5)})
    EXPECT_LE(signedDistance(p.outline, c), -1.0 + 1e-9);
  const double rounded = 20.0 * 10.0 + 2.0 * (20.0 + 10.0) * 1.0 + std::numbers::pi;
  EXPECT_GT(p.area(), rounded);
  EXPECT_LT(p.area(), rounded * 1.01);
}

TEST(Platform, DoesNotReachUnderTheHook) {
  core::TriangleMesh hook = test::makeHook();
  const core::Platform p = core::computePlatform(hook, 0.8);
  // The foot is 8 mm in radius at x = 0; the free end hangs at x = 24.
  EXPECT_LT(signedDistance(p.outline, {0, 0}), -8.0);
  EXPECT_GT(signedDistance(p.outline, {24, 0}), 10.0);
  EXPECT_DOUBLE_EQ(p.margin, 0.8);
}

TEST(Platform, ExplicitSizeIsACentredRectangle) {
  core::PlatformOptions options;
  options.size = Eigen::Vector2d(200, 100);
  const core::Platform p = core::computePlatform(test::makeBox({0, 0, 0}, {1, 1, 1}), 0.8, options);
  EXPECT_FALSE(p.automatic);
  EXPECT_DOUBLE_EQ(p.area(), 20000.0);
  EXPECT_LT(signedDistance(p.outline, {99, 49}), 0.0);
  EXPECT_GT(signedDistance(p.outline, {101, 0}), 0.0);
}
