#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace accrete::core {

// Joint angles q1..q6 in radians, base to wrist 3.
using JointVector = Eigen::Matrix<double, 6, 1>;

// UR5 geometry in millimetres (Universal Robots' standard DH table: frame i follows frame i-1
// by Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)). alpha = [pi/2, 0, 0, pi/2, -pi/2, 0] and
// a1 = a4 = a5 = a6 = d2 = d3 = 0 are what make the closed-form inverse possible, so only the
// lengths are parameters.
struct Ur5Parameters {
  double d1 = 89.159;
  double a2 = -425.0;
  double a3 = -392.25;
  double d4 = 109.15;
  double d5 = 94.65;
  double d6 = 82.3;
  // Joint limits in radians; the constructor sets +-2 pi on every joint but the elbow's, +-pi.
  JointVector lower;
  JointVector upper;

  // Collision geometry, used only by ur5Capsules / ur5SelfCollides. The DH chain puts the
  // upper arm, forearm and wrist 1 on one plane; the real links sit at these offsets along the
  // shoulder axis (z1) from the base axis (ur_description: shoulder_offset 135.85 mm,
  // elbow_offset -119.7 mm, so the forearm is at 135.85 - 119.7).
  double shoulderOffset = 135.85;
  double forearmOffset = 16.15;
  // Capsule radii in mm, indexed as ur5Capsules' result. Conservative: each covers its joint
  // housing, not just the tube.
  std::array<double, 7> capsuleRadii = {75.0, 60.0, 60.0, 45.0, 45.0, 45.0, 45.0};

  Ur5Parameters();
};

// Base frame (z up along joint 1, origin at the foot of the base; the controller's "base", which
// is ROS base_link turned by pi about z) to the flange frame (DH frame 6, ROS tool0: origin on
// the tool-mounting face, z out of the flange). At q = 0 the flange is at
// (a2 + a3, -(d4 + d6), d1 - d5) = (-817.25, -191.45, -5.491) with axes x = +x, y = +z, z = -y.
Eigen::Isometry3d ur5Forward(const JointVector& q, const Ur5Parameters& p = {});

// Frames 0..6: the base, then the frame after each joint (frame 6 is the flange). Built by
// plain DH products, independently of ur5Forward's closed form.
std::array<Eigen::Isometry3d, 7> ur5Frames(const JointVector& q, const Ur5Parameters& p = {});

// All joint solutions (at most 8) that put the flange at `flange`, in closed form (Hawkins,
// "Analytic Inverse Kinematics for the Universal Robots UR-5/UR-10 Arms"). Each solution:
//  - is brought into the joint limits: of the values q_i + 2 pi k inside [lower_i, upper_i] the
//    one nearest reference_i (or 0 without a reference) is used; a branch with a joint that
//    has no value inside its limits is dropped;
//  - is verified by forward kinematics: position within 1e-6 mm and rotation within 1e-9 rad
//    of `flange` (so the rotation part must be orthonormal to about 1e-10);
//  - differs from every other returned solution by more than 1e-9 in some joint.
// Solutions are ordered by Euclidean joint distance to the reference (or to 0), nearest first.
// Singular poses give finite solutions, with the branches they make coincide (closer than
// about 1e-7 rad) returned once:
//  - wrist (|sin q5| < 1e-10, axes 4 and 6 aligned): only q4 -+ q6 is fixed; q6 is
//    reference's q6 (or 0) unless that leaves the elbow out of reach, then the nearest q6
//    that reaches (the elbow is then stretched or folded);
//  - shoulder (the wrist centre, the axes 5/6 intersection projected along the shoulder axis,
//    on the base axis): the two q1 branches coincide. q1 is free only if d4 = 0 and the wrist
//    centre itself is on the base axis; then reference's q1 (or 0) is used;
//  - elbow stretched or folded (sin q3 = 0): the two elbow branches coincide.
// Poses out of reach return nothing; that includes a wrist centre closer than d4 to the base
// axis, where no UR5 pose can put it.
std::vector<JointVector> ur5Inverse(const Eigen::Isometry3d& flange, const Ur5Parameters& p = {},
                                    const JointVector* reference = nullptr);

// The sines and cosines of a configuration that its geometry needs: q1, q5, q6, and the sums
// q2, q2 + q3, q2 + q3 + q4 of the arm's parallel joints.
struct JointTrig {
  double c1, s1, c5, s5, c6, s6;
  double c2, s2, c23, s23, c234, s234;
};
JointTrig ur5Trig(const JointVector& q);

// ur5Inverse's solutions, in its order, each with the sines and cosines it was verified with:
// callers that go on to the arm's geometry (ur5Capsules) need no trigonometry of their own.
struct Ur5Solution {
  JointVector q;
  JointTrig trig;
  // The arm's branch: shoulder (bit 2), wrist (bit 1) and elbow (bit 0) of the closed form. A
  // configuration moving continuously keeps its branch except through a singularity.
  uint8_t branch = 0;
};
// At most eight, held in place: the pose search asks for them millions of times.
class Ur5Solutions {
public:
  size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  const Ur5Solution& operator[](size_t i) const { return at_[i]; }
  const Ur5Solution* begin() const { return at_.data(); }
  const Ur5Solution* end() const { return at_.data() + count_; }
  // Inserts at `index`, moving the later ones up (there is room for eight).
  void insert(size_t index, const Ur5Solution& s);

private:
  std::array<Ur5Solution, 8> at_;
  size_t count_ = 0;
};
// `branches`: only those whose bit (1 << Ur5Solution::branch) is set; where two branches
// coincide (a singularity) the one computed stands for both.
Ur5Solutions ur5InverseSolutions(const Eigen::Isometry3d& flange, const Ur5Parameters& p = {},
                                 const JointVector* reference = nullptr, uint8_t branches = 0xFF);

bool withinLimits(const JointVector& q, const Ur5Parameters& p = {});

// True when joint j may be carried past a full turn along a move: its limits span a turn and a
// half, so that any step of at most half a turn, taken the short way round, fits them somewhere.
// A joint with less (the elbow's [-pi, pi]) moves the direct way between two of its values.
bool windsThrough(const Ur5Parameters& p, int j);

struct Capsule {
  Eigen::Vector3d a, b;
  double radius;
};

// The arm as 7 capsules in the base frame, index: 0 base (foot to the shoulder axis; its
// lower cap reaches radius below z = 0, so leave it out of checks against the mounting plane),
// 1 shoulder housing (along the shoulder axis to the upper arm), 2 upper arm, 3 forearm,
// 4 wrist 1 housing (along the wrist 1 axis to the wrist 2 axis), 5 wrist 2 (to the wrist 3
// axis), 6 wrist 3 (to the flange face). A tool on the flange is not included.
inline constexpr int kUr5CapsuleCount = 7;
std::array<Capsule, kUr5CapsuleCount> ur5Capsules(const JointVector& q,
                                                  const Ur5Parameters& p = {});
// The same from the frames ur5Frames gives.
std::array<Capsule, kUr5CapsuleCount> ur5Capsules(const std::array<Eigen::Isometry3d, 7>& frames,
                                                  const Ur5Parameters& p = {});
// The same from a configuration's sines and cosines, in closed form (no DH products).
std::array<Capsule, kUr5CapsuleCount> ur5Capsules(const JointTrig& trig,
                                                  const Ur5Parameters& p = {});

// Capsule pairs ur5SelfCollides tests: every pair except consecutive ones (i, i + 1), which
// share a joint and always touch. Three tested pairs are kept apart by the mechanism itself
// (base/upper arm by the shoulder offset, 135.85 mm; forearm/wrist 2 by d4 minus the forearm
// offset, 93 mm; wrist 1/wrist 3 by d5, 94.65 mm); the default radii stay below those, so they
// only fire if the radii are enlarged.
// clang-format off
inline constexpr std::array<std::pair<int, int>, 15> kUr5SelfCollisionPairs = {{
    {0, 2}, {0, 3}, {0, 4}, {0, 5}, {0, 6}, // base
    {1, 3}, {1, 4}, {1, 5}, {1, 6},         // shoulder
    {2, 4}, {2, 5}, {2, 6},                 // upper arm
    {3, 5}, {3, 6},                         // forearm
    {4, 6},                                 // wrist 1
}};
// clang-format on

// True when some pair of kUr5SelfCollisionPairs is closer than the sum of its radii.
bool ur5SelfCollides(const JointVector& q, const Ur5Parameters& p = {});
// The same for capsules already computed (ur5Capsules).
bool ur5SelfCollides(const std::array<Capsule, kUr5CapsuleCount>& capsules);

// Shortest distance between segments [p0, p1] and [q0, q1]; zero-length segments are points.
double segmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

} // namespace accrete::core
