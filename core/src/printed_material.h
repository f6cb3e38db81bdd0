#pragma once

// The material a plan prints, bead by bead in printing order, and the print head against it: what
// the verification checks the programs with and the robot's travel moves are planned against.

#include "accrete/core/print_head.h"
#include "accrete/core/toolpaths.h"

#include "bead_index.h"

#include <array>
#include <optional>
#include <vector>

namespace accrete::core {

// The beads of the tool-paths, by the row each ends at, and what the checks need per row.
struct Material {
  std::vector<int32_t> path;       // per row: its path's index over the plan
  std::vector<int32_t> layerBegin; // per row: the first row of its layer
  std::vector<int32_t> layerEnd;   // per row: one past the last row of its layer
  std::vector<double> arc;         // per row: arc length along its path, mm
  std::vector<int32_t> bead;       // per row: the bead that ends at it, -1 for none
  double maxRadius = 0.0;
  BeadIndex index;
};
// The rows of a plan's tool-paths, in printing order, as the beads are built from them.
struct MaterialRow {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double extrusion = 0.0; // mm of nominal bead on the segment that ends here
  double thickness = 0.0; // mm, the layer's thickness there (0: not given)
  int32_t layer = 0;
  bool pathStart = false;
};
Material buildMaterial(const std::vector<MaterialRow>& rows, double pathWidth, double layerHeight);
// The rows of tool-paths, in printing order.
std::vector<MaterialRow> materialRows(const Toolpaths& toolpaths);

// Whether a row is printed into: a bead of non-zero length ends at it.
inline bool extruding(const Material& m, size_t row) {
  return m.bead[row] >= 0;
}

// The least of (distance - radius) between the head at (tip, axis) and the beads laid before
// row `before`, if below -tolerance (a contact, its depth negated); nullopt otherwise. With
// `any` the search stops at the first contact.
std::optional<double> headIntoBeads(const Material& m, const PrintHead& head,
                                    const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
                                    int32_t before, double tolerance, bool any = false);

// Whether the segment ab comes within `reach` of a bead laid before row `before` (the distance
// between its axis and ab, less its radius): an arm's link, a capsule of radius r, meets one
// with reach r, and keeps a clearance c from them all without one within r + c.
bool segmentNearBeads(const Material& m, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      double reach, int32_t before);

// The beads laid before row `before` that may come into contact (as headIntoBeads) with the head
// at a pose whose every part lies within `grow` (mm, per PrintHead::Part) of where it is at
// (tip, axis): the short list to test a run of nearby poses against. The head being round, a
// pose whose tip is d away and whose axis turns by a lies within d + a * reach of it.
using HeadGrowth = std::array<double, 3>;
std::vector<const Bead*> beadsNearHead(const Material& m, const PrintHead& head,
                                       const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
                                       int32_t before, double tolerance, const HeadGrowth& grow);
// As headIntoBeads, against `beads` alone (those of them laid before row `before`).
std::optional<double> headIntoCandidates(const std::vector<const Bead*>& beads,
                                         const PrintHead& head, const Eigen::Vector3d& tip,
                                         const Eigen::Vector3d& axis, int32_t before,
                                         double tolerance, bool any = false);

// The head at a run of nearby poses: the beads near them gathered once (beadsNearHead, around
// the middle one, grown by how far the others lie from it), each pose tested against those.
struct HeadPose {
  Eigen::Vector3d tip, axis;
  int32_t before = 0; // the rows laid before it
};
std::vector<std::optional<double>> headRunIntoBeads(const Material& m, const PrintHead& head,
                                                    const std::vector<HeadPose>& run,
                                                    double tolerance, bool any);

// How far the nozzle tip travels over the part along a move (tipAt: its position at the move's
// parameter, 0 to 1), measured along `pieces` pieces of it: one will do for a move that turns
// less than a step, whose path is as good as straight. The verification and the travels it
// checks step their poses by it.
template <class TipAt>
double tipTravel(const TipAt& tipAt, int pieces) {
  double length = 0.0;
  Eigen::Vector3d previous = tipAt(0.0);
  for (int j = 1; j <= pieces; ++j) {
    const Eigen::Vector3d p = tipAt(double(j) / pieces);
    length += (p - previous).norm();
    previous = p;
  }
  return length;
}

} // namespace accrete::core
