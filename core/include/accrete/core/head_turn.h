#pragma once

// How the print head turns between two samples of a path (§5.2): the arc it sweeps, kept clear
// of what the head must not meet.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace accrete::core {

// The angle between two unit vectors, in radians (atan2: exact near 0 and pi alike).
inline double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Spherical linear interpolation of unit vectors.
inline Eigen::Vector3d slerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  const double theta = angleBetween(a, b);
  if (theta < 1e-9)
    return a;
  const double sinTheta = std::sin(theta);
  if (sinTheta < 1e-9) // opposite: no one arc between them
    return s < 0.5 ? a : b;
  return (std::sin((1.0 - s) * theta) / sinTheta * a + std::sin(s * theta) / sinTheta * b)
      .normalized();
}

// A direction the head passes through on a move, `at` along it (0 to 1).
struct TurnStep {
  double at;
  Eigen::Vector3d direction;
};

// How the head turns from `a` at p0 to `b` at p1 (§5.2's crests), in steps of at most maxStep,
// the last (b at 1) included: along the great circle where `accept` takes every step of it, else
// by way of the direction, at the move's middle, whose two great circles `accept` takes and that
// lengthens the turn least. Two samples can each be clear of the material and the plate while
// the arc between them is not: a bead under an overhang whose ends lean out to opposite sides
// turns through the plate on the short way and round it on a longer one.
template <class Accept>
void turnBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p0,
                 const Eigen::Vector3d& p1, double maxStep, const Accept& accept,
                 std::vector<TurnStep>& out) {
  // The steps from x at s0 to y at s1; whether accept takes them all (the end excluded).
  const auto arc = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y, double s0, double s1,
                       std::vector<TurnStep>* steps) {
    const double angle = angleBetween(x, y);
    const int pieces = angle > maxStep ? int(std::ceil(angle / maxStep)) : 1;
    bool clear = true;
    for (int k = 1; k <= pieces; ++k) {
      const double f = double(k) / pieces, s = s0 + f * (s1 - s0);
      const Eigen::Vector3d t = k == pieces ? y : slerp(x, y, f);
      if (steps)
        steps->push_back({s, t});
      else if (k < pieces && !accept(p0 + s * (p1 - p0), t))
        clear = false;
      if (!clear)
        break;
    }
    return clear;
  };
  if (!arc(a, b, 0.0, 1.0, nullptr)) {
    // The candidates about the arc's middle, 10 degrees apart to 150 (24 azimuths), tried in
    // the order of the turn they make.
    const Eigen::Vector3d c = slerp(a, b, 0.5), u = c.unitOrthogonal(), v = c.cross(u);
    std::vector<std::pair<double, Eigen::Vector3d>> candidates;
    for (int tilt = 10; tilt <= 150; tilt += 10)
      for (int k = 0; k < 24; ++k) {
        const double phi = 2.0 * std::numbers::pi * k / 24, theta = tilt * std::numbers::pi / 180.0;
        const Eigen::Vector3d m =
            (std::cos(theta) * c + std::sin(theta) * (std::cos(phi) * u + std::sin(phi) * v))
                .normalized();
        candidates.emplace_back(angleBetween(a, m) + angleBetween(m, b), m);
      }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    const Eigen::Vector3d middle = 0.5 * (p0 + p1);
    for (const auto& [cost, m] : candidates)
      if (accept(middle, m) && arc(a, m, 0.0, 0.5, nullptr) && arc(m, b, 0.5, 1.0, nullptr)) {
        arc(a, m, 0.0, 0.5, &out);
        arc(m, b, 0.5, 1.0, &out);
        return;
      }
  }
  // Clear, or no way round: the great circle (verify shows what it meets).
  arc(a, b, 0.0, 1.0, &out);
}

} // namespace accrete::core
