#pragma once

#include "accrete/core/ur5_kinematics.h"

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace accrete::core {

// One motion command of a URScript program, with the state of the standard outputs while it
// runs.
struct UrScriptMove {
  enum class Kind : uint8_t {
    Joint,  // movej: interpolated in joint space
    Linear, // movel: the tool moves along a line, its orientation turning evenly
  };
  Kind kind = Kind::Joint;
  bool jointTarget = true; // the target is six joint angles (movej, or movel given them)
  JointVector q = JointVector::Zero();                    // radians, with jointTarget
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); // the tool's pose, mm, without it
  // As given, in the controller's units (rad/s^2 and rad/s for movej, m/s^2 and m/s for movel,
  // s, m); negative where not given.
  double a = -1.0, v = -1.0, t = -1.0, r = -1.0;
  int line = 0; // in the file, from 1
  // The line's comment starts with "travel": a waypoint between paths (the planner's retract,
  // crossing or approach), which reaches no sample even where it passes over one.
  bool travel = false;
  // The comment starts with "along": a piece of the printing move into the next sample (its
  // extrusion is that move's), which keeps the tip on the tool-path where the joints turn far.
  bool along = false;
  uint32_t digitalOut = 0;           // standard digital outputs on (bit n: output n)
  std::array<double, 2> analogOut{}; // standard analog outputs
};

struct UrScriptProgram {
  std::vector<UrScriptMove> moves;
  // The tool centre point in the flange frame (mm) that pose targets refer to (set_tcp; the
  // flange itself when not set).
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
};

// Reads the URScript that accrete writes, and programs like it: top-level statements or one
// `def name():` ... `end` block and a call to it; '#' comments; movej and movel (a joint list
// [q1, ..., q6] or a pose p[x, y, z, rx, ry, rz] in metres and an axis-angle, then a, v, t, r
// by position or by name); set_standard_digital_out(n, True|False), set_standard_analog_out(n,
// x), set_tcp(p[...]) before the first move; set_payload, sleep, sync and textmsg are accepted
// and have no effect here. Anything else throws Error naming the file and the line.
UrScriptProgram readUrScript(std::istream& in, const std::string& name);

} // namespace accrete::core
