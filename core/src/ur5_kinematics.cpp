#include "accrete/core/ur5_kinematics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace accrete::core {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
// asin/acos arguments this far past +-1 are rounding at a singular pose and are clamped;
// anything farther is out of reach. FK verification catches what the clamp lets through.
constexpr double kArgumentSlack = 1e-10;
// Below this |sin q5| axes 4 and 6 are taken as aligned: q6 = atan2(y / s5, x / s5) would be
// noise, and q2 + q3 + q4 can absorb any q6 the elbow's reach allows.
constexpr double kWristSingular = 1e-10;
// Below this |sin q5| a branch whose elbow cannot reach may trade q2 + q3 + q4 against q6 (see
// nearestReachableQ234); the rotation then moves by about |sin q5| times the trade, which the
// FK verification bounds.
constexpr double kWristNearSingular = 1e-4;
// Branch pairs a singularity makes coincide (q1 at the shoulder, +-q3 at a stretched or folded
// elbow) come out apart by about sqrt(rounding), 1e-8; closer than this they are one branch.
// Taking sin q3 = 0 below it moves the flange by a2 a3 s3^2 / reach < 1e-10 mm.
constexpr double kBranchesCoincide = 1e-7;
// Accepted FK residuals of a solution: squared position (mm^2) and squared Frobenius norm of
// the rotation difference, which is 8 sin^2(angle / 2), i.e. 2 angle^2 for small angles.
constexpr double kPositionTolerance2 = 1e-6 * 1e-6;
constexpr double kRotationTolerance2 = 2.0 * 1e-9 * 1e-9;
constexpr double kDuplicate = 1e-9;

// Nearest-to-zero representative of a, in [-pi, pi]. The integer cast rounds inline where
// std::round is a library call (it showed in the IK profile); huge angles take std::round.
double wrapPi(double a) {
  const double turns = a / kTwoPi;
  if (!(std::abs(turns) <= 1e15)) // also NaN, which the cast must not see
    return a - kTwoPi * std::round(turns);
  const double k = static_cast<double>(static_cast<long long>(turns + (turns < 0 ? -0.5 : 0.5)));
  return a - kTwoPi * k;
}

// The value a + 2 pi k inside [lo, hi] nearest target; false when none is inside.
bool intoLimits(double a, double target, double lo, double hi, double& out) {
  double v = target + wrapPi(a - target);
  if (v < lo)
    v += kTwoPi * std::ceil((lo - v) / kTwoPi);
  else if (v > hi)
    v -= kTwoPi * std::ceil((v - hi) / kTwoPi);
  if (v < lo || v > hi)
    return false;
  out = v;
  return true;
}

// asin/acos argument x clamped to [-1, 1] when it is past by rounding only.
bool clampArgument(double& x) {
  if (std::abs(x) > 1.0 + kArgumentSlack)
    return false;
  x = std::clamp(x, -1.0, 1.0);
  return true;
}

// With the wrist (nearly) singular only q6 -+ q234 is fixed by the rotation, and q234 = t moves
// the end of the forearm around the circle (cx - d5 sin t, cy + d5 cos t), which the elbow
// reaches where rMin <= radius <= rMax. The reachable t nearest `preferred`, or false if none.
bool nearestReachableQ234(double cx, double cy, double d5, double rMin, double rMax,
                          double preferred, double& out) {
  const double c = std::sqrt(cx * cx + cy * cy);
  if (c < 1e-12) { // circle about the shoulder: every t or none
    out = preferred;
    return d5 >= rMin && d5 <= rMax;
  }
  // radius^2 = c^2 + d5^2 - 2 d5 c sin(t - phi)
  const double phi = std::atan2(cy, cx);
  const double lo = std::max(-1.0, (c * c + d5 * d5 - rMax * rMax) / (2.0 * d5 * c));
  const double hi = std::min(1.0, (c * c + d5 * d5 - rMin * rMin) / (2.0 * d5 * c));
  if (lo > hi)
    return false;
  const double b0 = wrapPi(preferred - phi);
  if (std::sin(b0) >= lo && std::sin(b0) <= hi) {
    out = preferred;
    return true;
  }
  // Outside the two reachable arcs the nearest point is one of their four ends.
  const double ends[4] = {std::asin(lo), std::asin(hi), kPi - std::asin(lo), kPi - std::asin(hi)};
  double best = ends[0];
  for (double e : ends)
    if (std::abs(wrapPi(e - b0)) < std::abs(wrapPi(best - b0)))
      best = e;
  out = preferred + wrapPi(best - b0);
  return true;
}

// The two elbow branches of an IK solution share q1, q5 and q6 bit for bit, so the
// verification computes their sines and cosines once per pair.

void baseAndWristTrig(double q1, double q5, double q6, JointTrig& t) {
  t.c1 = std::cos(q1);
  t.s1 = std::sin(q1);
  t.c5 = std::cos(q5);
  t.s5 = std::sin(q5);
  t.c6 = std::cos(q6);
  t.s6 = std::sin(q6);
}

void armTrig(const JointVector& q, JointTrig& t) {
  const double q23 = q[1] + q[2], q234 = q23 + q[3];
  t.c2 = std::cos(q[1]);
  t.s2 = std::sin(q[1]);
  t.c23 = std::cos(q23);
  t.s23 = std::sin(q23);
  t.c234 = std::cos(q234);
  t.s234 = std::sin(q234);
}

// Closed form of the DH product. In frame 1 (x1 radial in the arm plane, y1 = base z, z1 along
// the shoulder axis) joints 2-4 form a planar chain and 1R6 = Rz(q2 + q3 + q4) Ry(-q5) Rz(q6),
// since Rx(pi/2) Rz(q5) Rx(-pi/2) turns about -y.
Eigen::Isometry3d forwardFromTrig(const JointTrig& t, const Ur5Parameters& p) {
  const double c1 = t.c1, s1 = t.s1, c5 = t.c5, s5 = t.s5, c6 = t.c6, s6 = t.s6;
  const double c234 = t.c234, s234 = t.s234;
  Eigen::Matrix3d r1;                                                        // 1R6
  r1 << c234 * c5 * c6 - s234 * s6, -c234 * c5 * s6 - s234 * c6, -c234 * s5, //
      s234 * c5 * c6 + c234 * s6, -s234 * c5 * s6 + c234 * c6, -s234 * s5,   //
      s5 * c6, -s5 * s6, c5;
  // Flange origin in frame 1: planar arm, then d4 along z1, d5 along z4, d6 along z6.
  const double x = p.a2 * t.c2 + p.a3 * t.c23 + p.d5 * s234 - p.d6 * c234 * s5;
  const double y = p.a2 * t.s2 + p.a3 * t.s23 - p.d5 * c234 - p.d6 * s234 * s5;
  const double z = p.d4 + p.d6 * c5;

  // 0R1 has columns x1 = (c1, s1, 0), y1 = (0, 0, 1), z1 = (s1, -c1, 0).
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  f.linear().row(0) = c1 * r1.row(0) + s1 * r1.row(2);
  f.linear().row(1) = s1 * r1.row(0) - c1 * r1.row(2);
  f.linear().row(2) = r1.row(1);
  f.translation() << c1 * x + s1 * z, s1 * x - c1 * z, p.d1 + y;
  return f;
}

bool reproduces(const JointTrig& t, const Eigen::Isometry3d& target, const Ur5Parameters& p) {
  const Eigen::Isometry3d fk = forwardFromTrig(t, p);
  return (fk.translation() - target.translation()).squaredNorm() <= kPositionTolerance2 &&
         (fk.linear() - target.linear()).squaredNorm() <= kRotationTolerance2;
}

} // namespace

Ur5Parameters::Ur5Parameters()
    : lower(JointVector::Constant(-kTwoPi)), upper(JointVector::Constant(kTwoPi)) {
  // The elbow folds the forearm onto the upper arm at +-pi: it turns from one side to the other
  // through the stretched arm, never through the fold, however far the controller lets it turn.
  lower[2] = -kPi;
  upper[2] = kPi;
}

Eigen::Isometry3d ur5Forward(const JointVector& q, const Ur5Parameters& p) {
  JointTrig t;
  baseAndWristTrig(q[0], q[4], q[5], t);
  armTrig(q, t);
  return forwardFromTrig(t, p);
}

std::array<Eigen::Isometry3d, 7> ur5Frames(const JointVector& q, const Ur5Parameters& p) {
  const double d[6] = {p.d1, 0.0, 0.0, p.d4, p.d5, p.d6};
  const double a[6] = {0.0, p.a2, p.a3, 0.0, 0.0, 0.0};
  // Exact sin/cos of alpha = [pi/2, 0, 0, pi/2, -pi/2, 0]; cos(pi/2) in floating point is not 0.
  static constexpr double sa[6] = {1.0, 0.0, 0.0, 1.0, -1.0, 0.0};
  static constexpr double ca[6] = {0.0, 1.0, 1.0, 0.0, 0.0, 1.0};
  std::array<Eigen::Isometry3d, 7> frames;
  frames[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    const double ct = std::cos(q[i]), st = std::sin(q[i]);
    Eigen::Isometry3d link = Eigen::Isometry3d::Identity();
    link.linear() << ct, -st * ca[i], st * sa[i], //
        st, ct * ca[i], -ct * sa[i],              //
        0.0, sa[i], ca[i];
    link.translation() << a[i] * ct, a[i] * st, d[i];
    frames[i + 1] = frames[i] * link;
  }
  return frames;
}

JointTrig ur5Trig(const JointVector& q) {
  JointTrig t;
  baseAndWristTrig(q[0], q[4], q[5], t);
  armTrig(q, t);
  return t;
}

std::vector<JointVector> ur5Inverse(const Eigen::Isometry3d& flange, const Ur5Parameters& p,
                                    const JointVector* reference) {
  std::vector<JointVector> out;
  for (const Ur5Solution& s : ur5InverseSolutions(flange, p, reference))
    out.push_back(s.q);
  return out;
}

void Ur5Solutions::insert(size_t index, const Ur5Solution& s) {
  if (count_ == at_.size())
    return;
  for (size_t i = count_; i > index; --i)
    at_[i] = at_[i - 1];
  at_[index] = s;
  ++count_;
}

Ur5Solutions ur5InverseSolutions(const Eigen::Isometry3d& flange, const Ur5Parameters& p,
                                 const JointVector* reference, uint8_t branches) {
  Ur5Solutions out;
  if (!flange.matrix().allFinite())
    return out;
  const Eigen::Matrix3d& rot = flange.linear();
  const Eigen::Vector3d pos = flange.translation();
  // Joint values are chosen nearest this; a reference with NaN in it would reject everything.
  const JointVector target = reference && reference->allFinite() ? *reference : JointVector::Zero();

  // Wrist centre: axes 5 and 6 meet d6 behind the flange. Its offset along z1 is d4 whatever
  // q2..q5, so (p05 . z1) = d4 with z1 = (sin q1, -cos q1, 0): r sin(q1 - psi) = d4.
  const Eigen::Vector3d p05 = pos - p.d6 * rot.col(2);
  const double r = p05.head<2>().norm();
  double q1s[2];
  int q1Count = 0;
  if (r <= 1e-12 * (1.0 + std::abs(p.d4))) {
    if (std::abs(p.d4) > 1e-12)
      return out; // inside the cylinder of radius d4 the wrist centre cannot go
    q1s[q1Count++] = target[0];
  } else {
    double x = p.d4 / r;
    if (!clampArgument(x))
      return out;
    const double psi = std::atan2(p05.y(), p05.x());
    const double alpha = std::asin(x);
    q1s[q1Count++] = psi + alpha;
    if (std::abs(wrapPi(kPi - 2.0 * alpha)) >= kBranchesCoincide)
      q1s[q1Count++] = psi + kPi - alpha;
  }

  const double a2 = p.a2, a3 = p.a3;
  double keys[8];
  for (int i1 = 0; i1 < q1Count; ++i1) {
    // The branches wanted with this shoulder (both shoulders' where they coincide).
    const unsigned shoulder = q1Count == 1 ? (branches & 0xFu) | (unsigned(branches) >> 4)
                                           : (branches >> (4 * i1)) & 0xFu;
    if (shoulder == 0)
      continue;
    const double q1 = q1s[i1];
    const double c1 = std::cos(q1), s1 = std::sin(q1);
    // The flange pose in frame 1 (rows of 1R0 are x1, y1, z1).
    Eigen::Matrix3d r1;
    r1.row(0) = c1 * rot.row(0) + s1 * rot.row(1);
    r1.row(1) = rot.row(2);
    r1.row(2) = s1 * rot.row(0) - c1 * rot.row(1);
    const double px = c1 * pos.x() + s1 * pos.y();
    const double py = pos.z() - p.d1;

    // Third row of 1R6 is (s5 c6, -s5 s6, c5); take s5 >= 0 first.
    const double c5 = r1(2, 2);
    const double s5 = std::sqrt(r1(2, 0) * r1(2, 0) + r1(2, 1) * r1(2, 1));
    const bool wristSingular = s5 < kWristSingular;
    const double q5 = std::atan2(s5, c5);
    double q6, c6, s6;
    if (wristSingular) {
      q6 = target[5];
      c6 = std::cos(q6);
      s6 = std::sin(q6);
    } else {
      c6 = r1(2, 0) / s5;
      s6 = -r1(2, 1) / s5;
      q6 = std::atan2(s6, c6);
    }
    // Rz(q234) = 1R6 Rz(-q6) Ry(q5); its first column gives q234 even when q6 was chosen.
    const Eigen::Vector3d m = c6 * c5 * r1.col(0) - s6 * c5 * r1.col(1) - s5 * r1.col(2);
    const double q234 = std::atan2(m.y(), m.x());
    const double mn = m.head<2>().norm();
    if (!(mn > 0.5))
      continue; // only for a rotation part that is far from orthonormal

    // The other wrist branch, -s5, flips the signs of c6, s6 and m: (-q5, q6 + pi, q234 + pi).
    for (int wrist = 0; wrist < (wristSingular ? 1 : 2); ++wrist) {
      const unsigned elbows =
          wristSingular ? (shoulder & 3u) | (shoulder >> 2) : (shoulder >> (2 * wrist)) & 3u;
      if (elbows == 0)
        continue;
      const double flip = wrist == 0 ? 1.0 : -1.0;
      const double shift = wrist == 0 ? 0.0 : kPi;
      double q234w = q234 + shift, q6w = q6 + shift;
      double c234 = flip * m.x() / mn, s234 = flip * m.y() / mn;
      // Planar 2R problem for the end of the forearm: strip d6 along z6 and d5 along
      // z4 = (s234, -c234, 0) from the flange origin.
      const double cx = px - p.d6 * r1(0, 2), cy = py - p.d6 * r1(1, 2);
      double x3 = cx - p.d5 * s234, y3 = cy + p.d5 * c234;
      double c3 = (x3 * x3 + y3 * y3 - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
      if (std::abs(c3) > 1.0 + kArgumentSlack && s5 < kWristNearSingular) {
        // The chosen (or noisy) q6 left the elbow out of reach; trade q234 against q6,
        // which turns the flange about an axis (nearly) along its own z.
        double reachable;
        if (!nearestReachableQ234(cx, cy, p.d5, std::abs(std::abs(a2) - std::abs(a3)),
                                  std::abs(a2) + std::abs(a3), q234w, reachable))
          continue;
        const double delta = reachable - q234w;
        q234w = reachable;
        q6w += c5 > 0.0 ? -delta : delta;
        c234 = std::cos(q234w);
        s234 = std::sin(q234w);
        x3 = cx - p.d5 * s234;
        y3 = cy + p.d5 * c234;
        // The nearest reachable point is on the edge of reach: stretched or folded.
        c3 = std::copysign(1.0, (x3 * x3 + y3 * y3 - a2 * a2 - a3 * a3) / (2.0 * a2 * a3));
      }
      if (!clampArgument(c3))
        continue;
      double s3 = std::sqrt(std::max(0.0, (1.0 - c3) * (1.0 + c3)));
      if (s3 < kBranchesCoincide) {
        s3 = 0.0;
        c3 = c3 > 0.0 ? 1.0 : -1.0;
      }
      // Base and wrist joints are common to both elbows: into the limits and trig once.
      JointVector q;
      if (!intoLimits(q1, target[0], p.lower[0], p.upper[0], q[0]) ||
          !intoLimits(flip * q5, target[4], p.lower[4], p.upper[4], q[4]) ||
          !intoLimits(q6w, target[5], p.lower[5], p.upper[5], q[5]))
        continue;
      JointTrig trig;
      baseAndWristTrig(q[0], q[4], q[5], trig);
      const double toWrist = std::atan2(y3, x3);
      const double elbowAngle = std::atan2(s3, c3);
      const double inner = std::atan2(a3 * s3, a2 + a3 * c3);
      // Elbow branches q3 = +-elbowAngle; the second coincides with the first when s3 = 0.
      for (int elbow = 0; elbow < (s3 > 0.0 ? 2 : 1); ++elbow) {
        if (s3 > 0.0 && !((elbows >> elbow) & 1u))
          continue;
        const double e = elbow == 0 ? 1.0 : -1.0;
        const double q2 = toWrist - e * inner;
        const double q3 = e * elbowAngle;
        if (!intoLimits(q2, target[1], p.lower[1], p.upper[1], q[1]) ||
            !intoLimits(q3, target[2], p.lower[2], p.upper[2], q[2]) ||
            !intoLimits(q234w - q2 - q3, target[3], p.lower[3], p.upper[3], q[3]))
          continue;
        armTrig(q, trig);
        if (!reproduces(trig, flange, p))
          continue;
        const bool duplicate = std::any_of(out.begin(), out.end(), [&](const Ur5Solution& o) {
          return (o.q - q).cwiseAbs().maxCoeff() <= kDuplicate;
        });
        if (duplicate)
          continue;
        // Keep `out` ordered by distance to the reference as it grows (at most 8).
        const double key = (q - target).squaredNorm();
        size_t at = out.size();
        for (; at > 0 && keys[at - 1] > key; --at)
          keys[at] = keys[at - 1];
        keys[at] = key;
        out.insert(at, Ur5Solution{q, trig, uint8_t(i1 << 2 | wrist << 1 | elbow)});
      }
    }
  }
  return out;
}

bool withinLimits(const JointVector& q, const Ur5Parameters& p) {
  return (q.array() >= p.lower.array()).all() && (q.array() <= p.upper.array()).all();
}

bool windsThrough(const Ur5Parameters& p, int j) {
  return p.upper[j] - p.lower[j] >= 3.0 * kPi;
}

std::array<Capsule, kUr5CapsuleCount> ur5Capsules(const JointVector& q, const Ur5Parameters& p) {
  return ur5Capsules(ur5Frames(q, p), p);
}

std::array<Capsule, kUr5CapsuleCount> ur5Capsules(const std::array<Eigen::Isometry3d, 7>& f,
                                                  const Ur5Parameters& p) {
  const auto o = [&](int i) -> Eigen::Vector3d { return f[i].translation(); };
  // Joints 2-4 turn about parallel axes, so z1 = z2 = z3 carries the link offsets.
  const Eigen::Vector3d z1 = f[1].linear().col(2);
  const Eigen::Vector3d upper = p.shoulderOffset * z1;
  const Eigen::Vector3d fore = p.forearmOffset * z1;
  const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, kUr5CapsuleCount> seg = {{
      {o(0), o(1)},
      {o(1), o(1) + upper},
      {o(1) + upper, o(2) + upper},
      {o(2) + fore, o(3) + fore},
      {o(3) + fore, o(4)},
      {o(4), o(5)},
      {o(5), o(6)},
  }};
  std::array<Capsule, kUr5CapsuleCount> caps;
  for (int i = 0; i < kUr5CapsuleCount; ++i)
    caps[i] = {seg[i].first, seg[i].second, p.capsuleRadii[i]};
  return caps;
}

std::array<Capsule, kUr5CapsuleCount> ur5Capsules(const JointTrig& t, const Ur5Parameters& p) {
  // The frame origins of the DH chain in closed form: in frame 1 (x1 radial, y1 the base's z,
  // z1 the shoulder axis) joints 2-4 are a planar chain; z4 = s234 x1 - c234 y1 and the
  // flange axis z5 = z6 = -c234 s5 x1 - s234 s5 y1 + c5 z1 (as in forwardFromTrig).
  const Eigen::Vector3d x1(t.c1, t.s1, 0.0), y1(0.0, 0.0, 1.0), z1(t.s1, -t.c1, 0.0);
  const Eigen::Vector3d o0 = Eigen::Vector3d::Zero(), o1(0.0, 0.0, p.d1);
  const Eigen::Vector3d o2 = o1 + p.a2 * (t.c2 * x1 + t.s2 * y1);
  const Eigen::Vector3d o3 = o2 + p.a3 * (t.c23 * x1 + t.s23 * y1);
  const Eigen::Vector3d o4 = o3 + p.d4 * z1;
  const Eigen::Vector3d o5 = o4 + p.d5 * (t.s234 * x1 - t.c234 * y1);
  const Eigen::Vector3d o6 = o5 + p.d6 * (-t.c234 * t.s5 * x1 - t.s234 * t.s5 * y1 + t.c5 * z1);
  const Eigen::Vector3d upper = p.shoulderOffset * z1, fore = p.forearmOffset * z1;
  const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, kUr5CapsuleCount> seg = {{
      {o0, o1},
      {o1, o1 + upper},
      {o1 + upper, o2 + upper},
      {o2 + fore, o3 + fore},
      {o3 + fore, o4},
      {o4, o5},
      {o5, o6},
  }};
  std::array<Capsule, kUr5CapsuleCount> caps;
  for (int i = 0; i < kUr5CapsuleCount; ++i)
    caps[i] = {seg[i].first, seg[i].second, p.capsuleRadii[i]};
  return caps;
}

bool ur5SelfCollides(const JointVector& q, const Ur5Parameters& p) {
  return ur5SelfCollides(ur5Capsules(q, p));
}

bool ur5SelfCollides(const std::array<Capsule, kUr5CapsuleCount>& caps) {
  for (const auto& [i, j] : kUr5SelfCollisionPairs) {
    const Capsule& u = caps[i];
    const Capsule& v = caps[j];
    if (segmentSegmentDistance(u.a, u.b, v.a, v.b) < u.radius + v.radius)
      return true;
  }
  return false;
}

// Ericson, Real-Time Collision Detection, 5.1.9: minimise over (s, t) in [0, 1]^2, clamping
// one parameter and re-solving the other when the unconstrained optimum leaves the square.
double segmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-300;
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny)
    return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      // Parallel (relative to the lengths): any s works, so start at s = 0 and let the
      // clamping below find the closest ends.
      if (denom > 1e-14 * a * e)
        s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).norm();
}

} // namespace accrete::core
