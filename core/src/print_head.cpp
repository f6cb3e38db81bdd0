#include "accrete/core/print_head.h"

#include <algorithm>
#include <cmath>

namespace accrete::core {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Squared distance in the plane from p to the segment a-b.
double squaredDistance2d(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l = ab.squaredNorm();
  const double t = l > 0.0 ? std::clamp((p - a).dot(ab) / l, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

} // namespace

PrintHead PrintHead::of(const NozzleModel& nozzle, double pathWidth) {
  PrintHead head;
  head.coneSlope = std::tan(nozzle.coneHalfAngleDeg * kPi / 180.0);
  head.coneCos = std::cos(nozzle.coneHalfAngleDeg * kPi / 180.0);
  head.coneLength = nozzle.coneLength;
  head.blockRadius = 0.5 * std::sqrt(2.0) * nozzle.blockWidth;
  head.blockHeight = nozzle.blockHeight;
  head.carriageLength = nozzle.carriageLength;
  head.tipZone = nozzle.clearance >= 0.0 ? nozzle.clearance : pathWidth;
  return head;
}

double PrintHead::coneHalfAngleDeg() const {
  return std::atan(coneSlope) * 180.0 / kPi;
}

ConvexCone PrintHead::cone(const Pose& p) const {
  const double from = std::clamp(p.from, 0.0, coneLength);
  return {p.tip + from * p.axis, p.axis, coneLength - from, from * coneSlope, coneRadius()};
}

ConvexCylinder PrintHead::body(const Pose& p) const {
  const double from = std::max(p.from, coneLength);
  return {p.tip + from * p.axis, p.axis, length() - from, blockRadius};
}

double PrintHead::distance(const Eigen::Vector3d& point, const Pose& pose) const {
  const Eigen::Vector3d r = point - pose.tip;
  const double z = r.dot(pose.axis);
  const double rho = std::sqrt(std::max(0.0, r.squaredNorm() - z * z));
  const Eigen::Vector2d p(rho, z);
  // The cone's profile is the quadrilateral (0, c), (c s, c), (R, L), (0, L) for the slope s and
  // the start c; outside it, the nearest point is on its bottom, slant or top (the fourth side
  // is the axis).
  const double L = coneLength, R = coneRadius();
  const double c = std::clamp(pose.from, 0.0, L), slope = coneSlope;
  if (z >= c && z <= L && rho <= z * slope)
    return 0.0;
  const double cone = std::min({squaredDistance2d(p, {0.0, c}, {c * slope, c}),
                                squaredDistance2d(p, {c * slope, c}, {R, L}),
                                squaredDistance2d(p, {R, L}, {0.0, L})});
  // The body's profile is the rectangle [0, blockRadius] x [max(L, from), length].
  const double dz = std::max({std::max(L, pose.from) - z, z - length(), 0.0});
  const double dr = std::max(rho - blockRadius, 0.0);
  return std::sqrt(std::min(cone, dz * dz + dr * dr));
}

ConvexCylinder PrintHead::block(const Pose& p) const {
  const double from = std::max(p.from, coneLength);
  return {p.tip + from * p.axis, p.axis, std::max(0.0, coneLength + blockHeight - from),
          blockRadius};
}

ConvexCylinder PrintHead::carriage(const Pose& p) const {
  const double from = std::max(p.from, coneLength + blockHeight);
  return {p.tip + from * p.axis, p.axis, length() - from, blockRadius};
}

std::array<double, 3> PrintHead::reaches() const {
  return {std::hypot(coneLength, coneRadius()), std::hypot(coneLength + blockHeight, blockRadius),
          std::hypot(length(), blockRadius)};
}

double PrintHead::distance(const ConvexSegment& segment, const Pose& pose, double below,
                           double above) const {
  const double c = convexDistance(segment, cone(pose), below, above);
  if (c < below)
    return c;
  return std::min(c, convexDistance(segment, body(pose), below, above));
}

} // namespace accrete::core
