#pragma once

#include "accrete/core/convex_distance.h"
#include "accrete/core/toolpaths.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>

namespace accrete::core {

// The print head as a solid of revolution about the nozzle axis (§5.2): the nozzle cone from
// the tip, then the heater block as a cylinder around the axis (which holds the block in any
// rotation about it), then the carriage above the block, of the block's radius. Being round,
// its pose is the tip and the axis alone.
//
// Against printed material the head begins `tipZone` up the axis: nearer the tip is where the
// bead goes, and the nozzle rides on the bead it lays (the planner's NozzleModel::clearance).
// Against the cell (the plate, its adapter) the whole cone counts.
struct PrintHead {
  double coneSlope = 0.57735026918962573; // tan of the cone's half-angle (30 degrees)
  double coneCos = 0.86602540378443865;   // and its cosine
  double coneLength = 8.0;                // tip to the block, mm
  double blockRadius = 0.0;               // mm
  double blockHeight = 12.0;              // mm
  double carriageLength = 100.0;
  double tipZone = 1.0; // mm

  // The head of a nozzle model: the block's radius is half its diagonal; the tip zone is the
  // nozzle's clearance, or `pathWidth` where that is derived.
  static PrintHead of(const NozzleModel& nozzle, double pathWidth);

  double coneHalfAngleDeg() const;
  double coneRadius() const { return coneLength * coneSlope; } // at the block
  double coneCosine() const { return coneCos; }
  double length() const { return coneLength + blockHeight + carriageLength; }

  // The head from `from` mm up the axis (0: the whole head; tipZone: against printed material).
  struct Pose {
    Eigen::Vector3d tip, axis; // the axis (unit) from the tip into the head
    double from = 0.0;
  };

  // Its convex parts: the cone, and the body above it, which is the heater block and then the
  // carriage.
  enum Part { Cone, Block, Carriage };
  ConvexCone cone(const Pose& pose) const;
  ConvexCylinder body(const Pose& pose) const;
  ConvexCylinder block(const Pose& pose) const;
  ConvexCylinder carriage(const Pose& pose) const;

  // The exact distance from a point to the head (0 inside), from the point's distance along and
  // across the axis: the distance in the meridian plane to the head's profile.
  double distance(const Eigen::Vector3d& point, const Pose& pose) const;

  // Lower bounds of the distance from anything in the box to the cone, the block and the
  // carriage: the box's extent along the axis is exact, across it the centre's distance less
  // the half-diagonal.
  // The box is given by its centre, half sizes and half diagonal.
  std::array<double, 3> partDistances(const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
                                      double halfDiagonal, const Pose& pose) const;
  double distance(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, double halfDiagonal,
                  const Pose& pose) const {
    const std::array<double, 3> d = partDistances(centre, half, halfDiagonal, pose);
    return std::min({d[0], d[1], d[2]});
  }
  double distance(const Eigen::AlignedBox3d& box, const Pose& pose) const {
    const Eigen::Vector3d half = 0.5 * box.sizes();
    return distance(box.center(), half, half.norm(), pose);
  }

  // How far each part's points lie from the tip at most: how far they move when the axis turns.
  std::array<double, 3> reaches() const;

  // The distance from a segment to the head (0 where it passes through), stopping early as
  // convexDistance does once it is known to be below `below` or above `above`.
  double distance(const ConvexSegment& segment, const Pose& pose, double below = 0.0,
                  double above = std::numeric_limits<double>::infinity()) const;
};

// Inline: the searches of printed material call it for every cell and bead they pass.
inline std::array<double, 3> PrintHead::partDistances(const Eigen::Vector3d& centre,
                                                      const Eigen::Vector3d& half,
                                                      double halfDiagonal, const Pose& pose) const {
  const Eigen::Vector3d r = centre - pose.tip;
  const double zc = r.dot(pose.axis), zr = pose.axis.cwiseAbs().dot(half);
  const double zLow = zc - zr, zHigh = zc + zr;
  const double rhoLow =
      std::max(0.0, std::sqrt(std::max(0.0, r.squaredNorm() - zc * zc)) - halfDiagonal);
  // The cone between its start and the block: its bounding rectangle in the meridian plane,
  // and the half-plane under its slant (the box's point nearest the slant is at (rhoLow,
  // zHigh)); the distance to their intersection is at least the larger.
  const double L = coneLength, c = std::clamp(pose.from, 0.0, L);
  const double dz = std::max({0.0, c - zHigh, zLow - L}), dr = std::max(0.0, rhoLow - coneRadius());
  const double slant = std::max(0.0, (rhoLow - coneSlope * zHigh) * coneCosine());
  const double cone = std::max(std::sqrt(dz * dz + dr * dr), slant);
  // The block and the carriage: rectangles [0, blockRadius] x [their ends].
  const double br = std::max(0.0, rhoLow - blockRadius);
  const double blockTop = L + blockHeight;
  auto cylinder = [&](double from, double to) {
    const double z = std::max({0.0, from - zHigh, zLow - to});
    return std::sqrt(z * z + br * br);
  };
  return {cone, cylinder(std::max(L, pose.from), blockTop),
          cylinder(std::max(blockTop, pose.from), length())};
}

} // namespace accrete::core
