#include "printed_material.h"

#include "accrete/core/geometry.h"
#include "accrete/core/ur5_kinematics.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace accrete::core {

std::vector<MaterialRow> materialRows(const Toolpaths& toolpaths) {
  std::vector<MaterialRow> rows;
  rows.reserve(size_t(toolpaths.samples));
  for (const Toolpath& path : toolpaths.paths)
    for (size_t i = 0; i < path.points.size(); ++i)
      rows.push_back({path.points[i], path.directions[i],
                      path.extrusionInto(i, toolpaths.layerHeight),
                      i < path.thickness.size() ? path.thickness[i] : 0.0, path.layer, i == 0});
  return rows;
}

Material buildMaterial(const std::vector<MaterialRow>& rows, double pathWidth, double layerHeight) {
  const size_t n = rows.size();
  Material m;
  m.path.resize(n);
  m.layerBegin.resize(n);
  m.layerEnd.resize(n);
  m.arc.assign(n, 0.0);
  m.bead.assign(n, -1);
  const double w = pathWidth, h = layerHeight;
  std::vector<Bead> beads;
  int32_t path = -1;
  for (size_t s = 0; s < n; ++s) {
    const MaterialRow& r = rows[s];
    path += r.pathStart ? 1 : 0;
    m.path[s] = std::max(path, 0);
    const bool sameLayer = s > 0 && rows[s - 1].layer == r.layer;
    m.layerBegin[s] = sameLayer ? m.layerBegin[s - 1] : int32_t(s);
    if (r.pathStart || s == 0)
      continue;
    const MaterialRow& p = rows[s - 1];
    const Eigen::Vector3d d = r.point - p.point;
    const double length = d.norm();
    m.arc[s] = m.arc[s - 1] + length;
    if (!(length > 1e-9) || !(r.extrusion > 0.0))
      continue;
    // The bead's width as the row states it: the length extruded over the segment's, over the
    // layer's thickness there when the row states it, is the share of a full-width bead.
    const double stated =
        p.thickness > 0.0 && r.thickness > 0.0 ? 0.5 * (p.thickness + r.thickness) : h;
    const double share = std::min(1.0, r.extrusion * h / (length * stated));
    Bead b;
    b.top0 = p.point;
    b.top1 = r.point;
    const Eigen::Vector3d u = d / length;
    Eigen::Vector3d across = (p.direction + r.direction).normalized().cross(u);
    b.across = across.norm() > 1e-6 ? across.normalized() : u.unitOrthogonal();
    b.halfWidth = 0.5 * w * share;
    b.radius = 0.5 * std::min(w * share, stated);
    b.axis0 = p.point - b.radius * p.direction;
    b.axis1 = r.point - b.radius * r.direction;
    b.halfLength = 0.5 * (b.axis1 - b.axis0).norm();
    b.time = int32_t(s);
    b.layer = r.layer;
    b.path = m.path[s];
    b.arc0 = float(m.arc[s - 1]);
    b.arc1 = float(m.arc[s]);
    m.maxRadius = std::max(m.maxRadius, b.radius);
    m.bead[s] = int32_t(beads.size());
    beads.push_back(b);
  }
  for (size_t s = n; s-- > 0;)
    m.layerEnd[s] =
        s + 1 < n && rows[s + 1].layer == rows[s].layer ? m.layerEnd[s + 1] : int32_t(s + 1);
  m.index = BeadIndex(std::move(beads), std::max(1.0, 2.0 * w));
  return m;
}

namespace {

// Lower bounds of (distance - radius) between the head at a pose, each part grown by `grow` (none:
// the head itself), and a cell's beads or a bead. First the quick test along the axis: nothing
// below the lowest (grown) part reaches it, which two dot products settle for most cells and beads
// near the tip; then the head's bounds in its meridian plane.
class HeadBounds {
public:
  HeadBounds(const PrintHead& head, const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
             const HeadGrowth& grow = {})
      : head_(head), pose_{tip, axis, head.tipZone}, axisAbs_(axis.cwiseAbs()), grow_(grow) {
    const double from = head.tipZone, L = head.coneLength, top = L + head.blockHeight;
    lowest_ = axis.dot(tip) + std::min({std::max(from, 0.0) - grow[0], std::max(from, L) - grow[1],
                                        std::max(from, top) - grow[2]});
  }

  const PrintHead::Pose& pose() const { return pose_; }

  // For anything in the cell (beads of at most `radius`); the quick test alone when it reaches
  // `bound`.
  double cell(const NodeBox& box, double radius, double bound) const {
    const double quick = lowest_ - pose_.axis.dot(box.centre) - axisAbs_.dot(box.half) - radius;
    if (quick >= bound)
      return quick;
    return grown(head_.partDistances(box.centre, box.half, box.radius, pose_)) - radius;
  }

  double bead(const Bead& b, double bound) const {
    const double quick =
        lowest_ - std::max(pose_.axis.dot(b.axis0), pose_.axis.dot(b.axis1)) - b.radius;
    if (quick >= bound)
      return quick;
    const Eigen::Vector3d half = 0.5 * (b.axis1 - b.axis0).cwiseAbs();
    return grown(head_.partDistances(0.5 * (b.axis0 + b.axis1), half, b.halfLength, pose_)) -
           b.radius;
  }

private:
  double grown(const std::array<double, 3>& d) const {
    return std::min({d[0] - grow_[0], d[1] - grow_[1], d[2] - grow_[2]});
  }

  const PrintHead& head_;
  PrintHead::Pose pose_;
  Eigen::Vector3d axisAbs_;
  HeadGrowth grow_;
  double lowest_ = 0.0; // along the axis, of the head's (grown) parts
};

// The exact test of one bead against the ungrown head: it lowers `best` (distance - radius)
// when nearer; whether it did.
bool nearer(const HeadBounds& bounds, const PrintHead& head, const Bead& b, double& best) {
  if (bounds.bead(b, best) >= best)
    return false;
  const double d =
      head.distance(ConvexSegment{b.axis0, b.axis1}, bounds.pose(), 0.0, best + b.radius);
  if (d - b.radius >= best)
    return false;
  best = d - b.radius;
  return true;
}

} // namespace

std::optional<double> headIntoBeads(const Material& m, const PrintHead& head,
                                    const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
                                    int32_t before, double tolerance, bool any) {
  double best = -tolerance; // (distance - radius) below this is a contact
  bool found = false;
  const HeadBounds bounds(head, tip, axis);
  m.index.search<false>(
      0, before, [&](const NodeBox& box) { return bounds.cell(box, m.maxRadius, best); },
      [&] { return any && found ? -std::numeric_limits<double>::infinity() : best; },
      [&](const Bead& b) { found |= nearer(bounds, head, b, best); });
  return found ? std::optional<double>(best) : std::nullopt;
}

bool segmentNearBeads(const Material& m, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      double reach, int32_t before) {
  bool hit = false;
  m.index.search<false>(
      0, before,
      [&](const NodeBox& box) {
        return std::sqrt(squaredDistanceToSegment(box.centre, a, b)) - box.radius - m.maxRadius -
               reach;
      },
      [&] { return hit ? -std::numeric_limits<double>::infinity() : 0.0; },
      [&](const Bead& bead) {
        hit |= segmentSegmentDistance(a, b, bead.axis0, bead.axis1) - bead.radius < reach;
      });
  return hit;
}

std::vector<const Bead*> beadsNearHead(const Material& m, const PrintHead& head,
                                       const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
                                       int32_t before, double tolerance, const HeadGrowth& grow) {
  std::vector<const Bead*> near;
  const double bound = -tolerance;
  const HeadBounds bounds(head, tip, axis, grow);
  m.index.search<false>(
      0, before, [&](const NodeBox& box) { return bounds.cell(box, m.maxRadius, bound); },
      [&] { return bound; },
      [&](const Bead& b) {
        if (bounds.bead(b, bound) < bound)
          near.push_back(&b);
      });
  return near;
}

std::optional<double> headIntoCandidates(const std::vector<const Bead*>& beads,
                                         const PrintHead& head, const Eigen::Vector3d& tip,
                                         const Eigen::Vector3d& axis, int32_t before,
                                         double tolerance, bool any) {
  const HeadBounds bounds(head, tip, axis);
  double best = -tolerance;
  bool found = false;
  for (const Bead* b : beads)
    if (b->time < before && nearer(bounds, head, *b, best)) {
      found = true;
      if (any)
        break;
    }
  return found ? std::optional<double>(best) : std::nullopt;
}

namespace {

// headRunIntoBeads on run[begin, end), halved while the growth it needs would gather too much.
void headRunInto(const Material& m, const PrintHead& head, const std::vector<HeadPose>& run,
                 size_t begin, size_t end, double tolerance, bool any,
                 std::vector<std::optional<double>>& out) {
  if (end - begin == 1) {
    const HeadPose& p = run[begin];
    out[begin] = headIntoBeads(m, head, p.tip, p.axis, p.before, tolerance, any);
    return;
  }
  const HeadPose& middle = run[(begin + end) / 2];
  double stray = 0.0, turn = 0.0;
  int32_t before = 0;
  for (size_t j = begin; j < end; ++j) {
    const HeadPose& p = run[j];
    stray = std::max(stray, (p.tip - middle.tip).norm());
    turn = std::max(turn, std::atan2(p.axis.cross(middle.axis).norm(), p.axis.dot(middle.axis)));
    before = std::max(before, p.before);
  }
  const std::array<double, 3> reach = head.reaches();
  const HeadGrowth grow = {stray + turn * reach[0], stray + turn * reach[1],
                           stray + turn * reach[2]};
  // More than a few millimetres and the gathering finds more than it saves.
  constexpr double kMostGrowth = 6.0;
  if (grow[2] > kMostGrowth) {
    const size_t half = (begin + end) / 2;
    headRunInto(m, head, run, begin, half, tolerance, any, out);
    headRunInto(m, head, run, half, end, tolerance, any, out);
    return;
  }
  const std::vector<const Bead*> near =
      beadsNearHead(m, head, middle.tip, middle.axis, before, tolerance, grow);
  for (size_t j = begin; j < end; ++j)
    out[j] = headIntoCandidates(near, head, run[j].tip, run[j].axis, run[j].before, tolerance, any);
}

} // namespace

std::vector<std::optional<double>> headRunIntoBeads(const Material& m, const PrintHead& head,
                                                    const std::vector<HeadPose>& run,
                                                    double tolerance, bool any) {
  std::vector<std::optional<double>> out(run.size());
  if (!run.empty())
    headRunInto(m, head, run, 0, run.size(), tolerance, any, out);
  return out;
}

} // namespace accrete::core
