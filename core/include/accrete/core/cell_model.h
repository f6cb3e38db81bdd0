#pragma once

#include "accrete/core/convex_distance.h"
#include "accrete/core/platform.h"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace accrete::core {

struct PrintHead;

// A part of what carries the plate as the robot keeps it from the head: the capsule of
// `radius` about the segment ab, in the part frame.
struct CarrierLink {
  Eigen::Vector3d a, b;
  double radius = 0.0;
};

// The cell around the part, in the part frame (§5.3, Fig. 9): the plate the layers grow from,
// which is the platform T of §4.2 and the plate the machine carries, and what carries it: the
// adapter from the robot's flange face to the plate's bottom, on the flange's axis under the
// plate's centre. The decomposition grows from it, the orientations keep the head off it, the
// robot poses carry it, and the verification checks against it.
struct CellModel {
  Platform platform;
  ConvexPrism plate; // the platform's outline, its thickness below z = 0
  std::optional<ConvexCylinder> adapter;

  // What of the cell the head at (tip, axis) enters (the whole head, the tip included), or
  // comes within `margin` mm of: "plate", "adapter" or nothing.
  const char* headInto(const PrintHead& head, const Eigen::Vector3d& tip,
                       const Eigen::Vector3d& axis, double margin = 0.0) const;

  // What the robot keeps `clearance` from the head besides (robot cells only): the adapter and
  // the arm's last link behind the flange, which turn with the plate, as the robot's poses
  // check them. A direction that brings the head nearer cannot be held at any rotation about
  // the nozzle (the head is round), however the arm stands.
  std::vector<CarrierLink> carrier;
  double clearance = 0.0;
  bool headNearCarrier(const PrintHead& head, const Eigen::Vector3d& tip,
                       const Eigen::Vector3d& axis) const;
};

// What carries the plate: its top `offset` mm out from the flange's face, on an adapter of
// `radius`. The adapter is kept under the plate (no wider than the circle about the plate's
// centre that the outline holds): a pedestal, so that the head that clears the plate's edge
// clears what holds it too.
struct AdapterOptions {
  double offset = 60.0;
  double radius = 31.5; // the UR5's flange is 63 mm across
};
double adapterRadiusUnder(const Platform& platform, double radius);

// The cell of a plate alone (a table), and of a plate on an adapter (the robot).
CellModel cellModel(const Platform& platform);
CellModel cellModel(const Platform& platform, const AdapterOptions& adapter);
// The robot's: the plate on its adapter, and the carrier kept `clearance` from the head: the
// adapter (its capsule's cap `clearance` short of the plate) and the arm's last link, `linkLength`
// behind the flange face and of `linkRadius`.
CellModel cellModel(const Platform& platform, const AdapterOptions& adapter, double linkLength,
                    double linkRadius, double clearance);

} // namespace accrete::core
