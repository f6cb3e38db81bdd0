#include "travel_moves.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace accrete::core {

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapAngle(double a) {
  return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi));
}

// The most any joint turns over the round of safe poses between two of them, and the most their
// directions turn: small enough that the joint-space move between them stays near the sphere.
constexpr double kArcStepRad = 15.0 * kPi / 180.0;

class Route {
public:
  Route(const TravelContext& c, int32_t before) : c_(c), before_(before) {}

  // The configuration that puts part point `p` at the nozzle tip with `t` along the nozzle,
  // turned by `angle`, nearest `reference`.
  bool configuration(const Eigen::Vector3d& p, const Eigen::Vector3d& t, double angle,
                     const JointVector& reference, JointVector& q) const {
    const Eigen::Isometry3d part = partPose(p, t, angle, c_.cell);
    const Eigen::Isometry3d flange = c_.cell.base.inverse() * part * c_.flangeToPart.inverse();
    return nearestConfiguration(flange, c_.cell.arm, reference, q);
  }

  // Whether the arm at q meets anything; where the tip is, in the part frame.
  bool blocked(const JointVector& q, Eigen::Vector3d& at) const {
    const Eigen::Isometry3d part = c_.cell.base * ur5Forward(q, c_.cell.arm) * c_.flangeToPart;
    const Eigen::Isometry3d toPart = part.inverse();
    at = toPart * c_.cell.nozzleTip;
    const Eigen::Vector3d axis = toPart.linear() * (-c_.cell.nozzleAxis.normalized());
    if (!c_.armClear(q, part, before_) || c_.cellModel.headInto(c_.head, at, axis))
      return true;
    return headIntoBeads(c_.material, c_.head, at, axis, before_, c_.tolerance, true).has_value();
  }

  // The joint-space move from a to b, checked at most jointStepRad of any joint and stepMm of
  // the tip apart; the start is not checked, the end only with `end`.
  bool clear(const JointVector& a, const JointVector& b, bool end, Eigen::Vector3d& at) const {
    const JointVector delta = b - a;
    const double turn = delta.cwiseAbs().maxCoeff();
    auto tip = [&](double s) {
      const Eigen::Isometry3d part =
          c_.cell.base * ur5Forward(a + s * delta, c_.cell.arm) * c_.flangeToPart;
      return Eigen::Vector3d(part.inverse() * c_.cell.nozzleTip);
    };
    const double travel = tipTravel(tip, turn > c_.jointStepRad ? 8 : 1);
    const int steps =
        std::max({1, int(std::ceil(turn / c_.jointStepRad)), int(std::ceil(travel / c_.stepMm))});
    for (int j = 1; j <= steps; ++j) {
      if (j == steps && !end)
        break;
      if (blocked(a + delta * (double(j) / steps), at))
        return false;
    }
    return true;
  }

  // The whole route from `start` (null: none) through `waypoints` to `end`.
  bool clear(const JointVector* start, const std::vector<JointVector>& waypoints,
             const JointVector& end, Eigen::Vector3d& at) const {
    const JointVector* from = start;
    for (const JointVector& w : waypoints) {
      if (from ? !clear(*from, w, true, at) : blocked(w, at))
        return false;
      from = &w;
    }
    return !from || clear(*from, end, false, at);
  }

private:
  const TravelContext& c_;
  int32_t before_;
};

// A way from a to b in joint space by RRT-Connect (Kuffner and LaValle 2000): two trees grown
// towards random configurations and each other, every edge checked as the moves are; then
// shortened by skipping what it can. Deterministic: the random stream is seeded by `seed`.
// Empty when none is found within the budget.
std::vector<JointVector> connect(const Route& route, const JointVector& a, const JointVector& b,
                                 const Ur5Parameters& arm, uint64_t seed) {
  constexpr int kBudget = 1500;         // extensions
  constexpr double kStep = 0.25;        // rad, the longest edge
  constexpr double kMargin = kPi / 2.0; // how far beyond the two ends the samples reach
  std::mt19937_64 random(seed);
  auto uniform = [&] { return double(random() >> 11) * 0x1.0p-53; };
  JointVector lo, hi;
  for (int j = 0; j < 6; ++j) {
    lo[j] = std::max(arm.lower[j], std::min(a[j], b[j]) - kMargin);
    hi[j] = std::min(arm.upper[j], std::max(a[j], b[j]) + kMargin);
  }
  struct Node {
    JointVector q;
    int32_t parent;
  };
  std::vector<Node> trees[2] = {{{a, -1}}, {{b, -1}}};
  Eigen::Vector3d at;
  auto nearest = [](const std::vector<Node>& tree, const JointVector& q) {
    int32_t best = 0;
    double d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < tree.size(); ++i) {
      const double e = (tree[i].q - q).cwiseAbs().maxCoeff();
      if (e < d) {
        d = e;
        best = int32_t(i);
      }
    }
    return best;
  };
  // One edge from the nearest node towards q; the new node, or -1 when it is blocked. `reached`:
  // q itself was reached (never by a blocked edge: the trees would be taken as joined across it).
  auto extend = [&](std::vector<Node>& tree, const JointVector& q, bool& reached) -> int32_t {
    const int32_t n = nearest(tree, q);
    const JointVector from = tree[size_t(n)].q;
    const JointVector delta = q - from;
    const double length = delta.cwiseAbs().maxCoeff();
    const bool within = length <= kStep;
    const JointVector to = within ? q : JointVector(from + delta * (kStep / length));
    reached = false;
    if (!route.clear(from, to, true, at))
      return -1;
    reached = within;
    tree.push_back({to, n});
    return int32_t(tree.size() - 1);
  };
  for (int iteration = 0; iteration < kBudget; ++iteration) {
    std::vector<Node>& grow = trees[iteration % 2];
    std::vector<Node>& other = trees[1 - iteration % 2];
    JointVector target;
    for (int j = 0; j < 6; ++j)
      target[j] = lo[j] + uniform() * (hi[j] - lo[j]);
    bool reached = false;
    const int32_t added = extend(grow, target, reached);
    if (added < 0)
      continue;
    // The other tree towards the new node, as far as it goes.
    const JointVector goal = grow[size_t(added)].q;
    int32_t last = -1;
    for (reached = false; !reached;) {
      const int32_t next = extend(other, goal, reached);
      if (next < 0)
        break;
      last = next;
    }
    if (!reached || last < 0)
      continue;
    // The two branches joined: a's branch, then b's.
    const std::vector<Node>& ta = iteration % 2 == 0 ? grow : other;
    const std::vector<Node>& tb = iteration % 2 == 0 ? other : grow;
    const int32_t ea = iteration % 2 == 0 ? added : last;
    const int32_t eb = iteration % 2 == 0 ? last : added;
    std::vector<JointVector> path;
    for (int32_t i = ea; i >= 0; i = ta[size_t(i)].parent)
      path.push_back(ta[size_t(i)].q);
    std::reverse(path.begin(), path.end());
    for (int32_t i = tb[size_t(eb)].parent; i >= 0; i = tb[size_t(i)].parent)
      path.push_back(tb[size_t(i)].q);
    // Shorter: from each node, the farthest later one it sees directly.
    std::vector<JointVector> shortened{path.front()};
    for (size_t i = 0; i + 1 < path.size();) {
      size_t j = path.size() - 1;
      while (j > i + 1 && !route.clear(path[i], path[j], true, at))
        --j;
      shortened.push_back(path[j]);
      i = j;
    }
    return shortened;
  }
  return {};
}

} // namespace

JointVector nearestTurns(JointVector q, const JointVector& reference, const Ur5Parameters& arm,
                         int joints) {
  for (int j = 0; j < joints; ++j) {
    q[j] = reference[j] + wrapAngle(q[j] - reference[j]);
    if (q[j] > arm.upper[j])
      q[j] -= 2.0 * kPi;
    if (q[j] < arm.lower[j])
      q[j] += 2.0 * kPi;
  }
  return q;
}

bool nearestConfiguration(const Eigen::Isometry3d& flange, const Ur5Parameters& arm,
                          const JointVector& reference, JointVector& q) {
  const std::vector<JointVector> solutions = ur5Inverse(flange, arm, &reference);
  double best = std::numeric_limits<double>::infinity();
  for (const JointVector& solution : solutions) {
    const JointVector s = nearestTurns(solution, reference, arm);
    const bool inside = withinLimits(s, arm);
    const double d = (s - reference).cwiseAbs().sum();
    if (inside && d < best) {
      best = d;
      q = s;
    }
  }
  return std::isfinite(best);
}

bool jointMoveClear(const JointVector& a, const JointVector& b, bool end, int32_t before,
                    const TravelContext& context, Eigen::Vector3d* at) {
  Eigen::Vector3d where;
  return Route(context, before).clear(a, b, end, at ? *at : where);
}

Travel planTravel(const TravelEnd* from, const TravelEnd& to, int32_t before,
                  const Eigen::AlignedBox3d& printed, const TravelContext& context) {
  const Route route(context, before);
  const double c = context.clearance;
  Travel out;
  // Retract, cross, approach; where the full retract meets something (the arm at the edge of
  // its room, a link over the table), by half and a quarter of it: the crossing is checked
  // against everything all the same.
  auto retracted = [&](double lift, std::vector<JointVector>& way) {
    way.clear();
    JointVector q;
    if (from) {
      if (!route.configuration(from->point + lift * from->direction, from->direction, from->angle,
                               from->q, q))
        return false;
      way.push_back(q);
    }
    if (!route.configuration(to.point + lift * to.direction, to.direction, to.angle, to.q, q))
      return false;
    way.push_back(q);
    return true;
  };
  std::vector<JointVector> direct;
  const bool reached = retracted(c, direct);
  Eigen::Vector3d at = to.point;
  if (reached && route.clear(from ? &from->q : nullptr, direct, to.q, at)) {
    out.waypoints = std::move(direct);
    return out;
  }
  for (const double lift : {0.5 * c, 0.25 * c}) {
    std::vector<JointVector> lower;
    Eigen::Vector3d where;
    if (retracted(lift, lower) && route.clear(from ? &from->q : nullptr, lower, to.q, where)) {
      out.waypoints = std::move(lower);
      out.lowered = true;
      return out;
    }
  }
  const Eigen::Vector3d blockedAt = at;

  // By the safe poses: each end retracted along its direction beyond the printed box, then
  // along the sphere round the box, the head pointing out of it (so wholly outside it).
  const Eigen::Vector3d centre = printed.center();
  const double radius = 0.5 * printed.diagonal().norm() + c;
  auto beyond = [&](const TravelEnd& e) {
    double d = c;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner =
          printed.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
      d = std::max(d, (corner - e.point).dot(e.direction) + c);
    }
    return e.point + d * e.direction;
  };
  const Eigen::Vector3d tFrom = from ? from->direction : to.direction;
  const double aFrom = from ? from->angle : to.angle;
  // Round the sphere along the great circle between the two directions, or else by the top
  // (the part upright, as the arm holds it most easily). The poses up to the middle one take
  // the configurations nearest those before them from `from`'s, the rest those nearest the ones
  // after them from `to`'s: where the two ends are on different arm branches, the arm changes
  // branch at the middle pose, the head farthest from the part.
  struct Pose {
    Eigen::Vector3d p, t;
    double angle;
  };
  for (const bool byTop : {false, true}) {
    std::vector<Pose> poses;
    auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& t, double angle) {
      poses.push_back({p, t, angle});
    };
    // Along the sphere from direction u to v, the rotation about the nozzle from a to b.
    auto arc = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v, double a, double b) {
      const double turn = std::atan2(u.cross(v).norm(), u.dot(v));
      const int pieces = std::max(1, int(std::ceil(turn / kArcStepRad)));
      const Eigen::Quaterniond across = Eigen::Quaterniond::FromTwoVectors(u, v);
      const double spin = wrapAngle(b - a);
      for (int k = 1; k <= pieces; ++k) {
        const double s = double(k) / pieces;
        const Eigen::Vector3d w =
            (Eigen::Quaterniond::Identity().slerp(s, across) * u).normalized();
        add(centre + radius * w, w, a + s * spin);
      }
    };
    if (from) {
      add(from->point + c * from->direction, from->direction, from->angle);
      add(beyond(*from), from->direction, from->angle);
    }
    add(centre + radius * tFrom, tFrom, aFrom);
    size_t middle = poses.size() - 1;
    if (byTop) {
      const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
      const double half = aFrom + 0.5 * wrapAngle(to.angle - aFrom);
      arc(tFrom, up, aFrom, half);
      middle = poses.size() - 1;
      arc(up, to.direction, half, to.angle);
    } else {
      const size_t arcStart = poses.size();
      arc(tFrom, to.direction, aFrom, to.angle);
      middle = arcStart + (poses.size() - arcStart) / 2 - 1;
    }
    add(beyond(to), to.direction, to.angle);
    add(to.point + c * to.direction, to.direction, to.angle);
    std::vector<JointVector> forward(middle + 1), backward(poses.size() - middle);
    bool ok = true;
    for (size_t k = 0; k <= middle && ok; ++k)
      ok = route.configuration(poses[k].p, poses[k].t, poses[k].angle,
                               k == 0 ? (from ? from->q : to.q) : forward[k - 1], forward[k]);
    for (size_t k = poses.size(); k-- > middle && ok;)
      ok = route.configuration(poses[k].p, poses[k].t, poses[k].angle,
                               k + 1 == poses.size() ? to.q : backward[k + 1 - middle],
                               backward[k - middle]);
    if (!ok)
      continue;
    std::vector<JointVector> lifted(forward.begin(), forward.end());
    const JointVector& a = forward.back();
    const JointVector& b = backward.front();
    if ((a - b).cwiseAbs().maxCoeff() > 1e-9)
      lifted.push_back(b);
    lifted.insert(lifted.end(), backward.begin() + 1, backward.end());
    if (route.clear(from ? &from->q : nullptr, lifted, to.q, at)) {
      out.waypoints = std::move(lifted);
      out.lifted = true;
      return out;
    }
  }
  // Round what is in the way in joint space, between the retracted ends (each checked: the
  // search starts from them as they are).
  if (context.search && reached && from && direct.size() == 2 &&
      route.clear(from->q, direct[0], true, at) && !route.blocked(direct[1], at) &&
      route.clear(direct[1], to.q, false, at)) {
    const std::vector<JointVector> way = connect(route, direct[0], direct[1], context.cell.arm,
                                                 uint64_t(before) * 0x9E3779B97F4A7C15ull);
    // Taken only as it will be written, checked whole once more: from the path's end through
    // every waypoint into the next path.
    if (!way.empty() && route.clear(&from->q, way, to.q, at)) {
      out.waypoints = way;
      out.searched = true;
      return out;
    }
  }
  // Nothing is clear: the direct route, counted.
  out.waypoints = reached ? std::move(direct) : std::vector<JointVector>{};
  out.clear = false;
  out.blockedAt = blockedAt;
  return out;
}

} // namespace accrete::core
