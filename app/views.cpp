#include "views.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace accrete::app {

std::optional<View> parseView(std::string_view name) {
  if (name == "model")
    return View::Model;
  if (name == "voxels")
    return View::Voxels;
  if (name == "field")
    return View::Field;
  if (name == "layers")
    return View::Layers;
  if (name == "robot")
    return View::Robot;
  if (name == "toolpaths")
    return View::Toolpaths;
  return std::nullopt;
}

const char* viewName(View view) {
  switch (view) {
  case View::Model:
    return "model";
  case View::Voxels:
    return "voxels";
  case View::Field:
    return "field";
  case View::Layers:
    return "layers";
  case View::Toolpaths:
    return "toolpaths";
  case View::Robot:
    return "robot";
  }
  return "model";
}

std::optional<FieldKind> parseFieldKind(std::string_view name) {
  if (name == "growing")
    return FieldKind::Growing;
  if (name == "peeling")
    return FieldKind::Peeling;
  if (name == "missed")
    return FieldKind::Missed;
  return std::nullopt;
}

namespace {

render::VoxelLayer fieldLayer(const ViewInput& input, FieldKind field) {
  const core::VoxelGrid& g = input.voxels;
  std::vector<float> scalars(size_t(g.size()), 0.0f);
  render::ScalarRange range{0.0f, 1.0f};
  render::Colormap colormap = render::Colormap::Turbo;
  switch (field) {
  case FieldKind::Growing:
    // Layers in order; a missed voxel (G = 0) is grey.
    for (size_t v = 0; v < scalars.size(); ++v)
      scalars[v] = input.layer && (*input.layer)[v] > 0 ? float((*input.layer)[v])
                                                        : std::numeric_limits<float>::quiet_NaN();
    range = render::finiteRange(scalars);
    break;
  case FieldKind::Peeling:
    for (size_t v = 0; v < scalars.size(); ++v)
      scalars[v] = input.peel ? float((*input.peel)[v]) : 0.0f;
    range = render::finiteRange(scalars);
    break;
  case FieldKind::Missed:
    // Printed voxels dark, missed ones bright: shadowed (Definition 4) yellow, never reached
    // green.
    colormap = render::Colormap::Viridis;
    for (size_t v = 0; v < scalars.size(); ++v) {
      const bool missed = !input.layer || (*input.layer)[v] == 0;
      const bool shadowed = input.shadowed && (*input.shadowed)[v];
      scalars[v] = !missed ? 0.0f : shadowed ? 1.0f : 0.6f;
    }
    break;
  }
  render::VoxelLayer layer = render::VoxelLayer::build(g, scalars, range);
  layer.colormap = colormap;
  return layer;
}

// A square tube around segment a-b, its section turned by `frame` (any unit vector across).
void appendTube(core::TriangleMesh& m, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                double radius) {
  const Eigen::Vector3d axis = b - a;
  if (axis.squaredNorm() <= 0.0)
    return;
  const Eigen::Vector3d u = axis.unitOrthogonal() * radius;
  const Eigen::Vector3d v = axis.normalized().cross(u);
  const int32_t base = int32_t(m.vertices.size());
  const Eigen::Vector3d corner[4] = {u, v, -u, -v};
  for (const Eigen::Vector3d& c : corner) {
    m.vertices.push_back(a + c);
    m.vertices.push_back(b + c);
  }
  for (int32_t k = 0; k < 4; ++k) {
    const int32_t a0 = base + 2 * k, b0 = a0 + 1;
    const int32_t a1 = base + 2 * ((k + 1) % 4), b1 = a1 + 1;
    m.triangles.push_back({a0, a1, b1});
    m.triangles.push_back({a0, b1, b0});
  }
}

// A closed cylinder of `sides` faces around segment a-b.
void appendCylinder(core::TriangleMesh& m, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    double radius, int sides = 24) {
  const Eigen::Vector3d axis = b - a;
  if (axis.squaredNorm() <= 0.0)
    return;
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.normalized().cross(u);
  const int32_t base = int32_t(m.vertices.size());
  m.vertices.push_back(a);
  m.vertices.push_back(b);
  for (int k = 0; k < sides; ++k) {
    const double phi = 2.0 * 3.14159265358979323846 * k / sides;
    const Eigen::Vector3d r = radius * (std::cos(phi) * u + std::sin(phi) * v);
    m.vertices.push_back(a + r);
    m.vertices.push_back(b + r);
  }
  for (int32_t k = 0; k < sides; ++k) {
    const int32_t a0 = base + 2 + 2 * k, b0 = a0 + 1;
    const int32_t a1 = base + 2 + 2 * ((k + 1) % sides), b1 = a1 + 1;
    m.triangles.push_back({a0, a1, b1});
    m.triangles.push_back({a0, b1, b0});
    m.triangles.push_back({base, a1, a0});
    m.triangles.push_back({base + 1, b0, b1});
  }
}

// A cone from `tip` along `axis` (unit), `length` long, opening to `radius`.
void appendCone(core::TriangleMesh& m, const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
                double length, double radius, int sides = 24) {
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u), top = tip + length * axis;
  const int32_t base = int32_t(m.vertices.size());
  m.vertices.push_back(tip);
  m.vertices.push_back(top);
  for (int k = 0; k < sides; ++k) {
    const double phi = 2.0 * 3.14159265358979323846 * k / sides;
    m.vertices.push_back(top + radius * (std::cos(phi) * u + std::sin(phi) * v));
  }
  for (int32_t k = 0; k < sides; ++k) {
    const int32_t c0 = base + 2 + k, c1 = base + 2 + (k + 1) % sides;
    m.triangles.push_back({base, c1, c0});
    m.triangles.push_back({base + 1, c0, c1});
  }
}

// The platform as a prism of its outline, z from -thickness to 0 (part frame).
core::TriangleMesh platformPrism(const core::Platform& platform) {
  core::TriangleMesh m;
  const int32_t n = int32_t(platform.outline.size());
  for (const Eigen::Vector2d& p : platform.outline) {
    m.vertices.emplace_back(p.x(), p.y(), 0.0);
    m.vertices.emplace_back(p.x(), p.y(), -platform.thickness);
  }
  for (int32_t i = 0; i < n; ++i) {
    const int32_t j = (i + 1) % n;
    m.triangles.push_back({2 * i, 2 * i + 1, 2 * j + 1});
    m.triangles.push_back({2 * i, 2 * j + 1, 2 * j});
  }
  for (int32_t i = 1; i + 1 < n; ++i) {
    m.triangles.push_back({0, 2 * i, 2 * (i + 1)});
    m.triangles.push_back({1, 2 * (i + 1) + 1, 2 * i + 1});
  }
  return m;
}

core::TriangleMesh transformed(core::TriangleMesh m, const Eigen::Isometry3d& t) {
  for (Eigen::Vector3d& v : m.vertices)
    v = t * v;
  return m;
}

// A regular octahedron of `radius` (centre to corner), axis-aligned: a marker that reads as
// the same shape from any side.
void appendOctahedron(core::TriangleMesh& m, const Eigen::Vector3d& centre, double radius) {
  const int32_t base = int32_t(m.vertices.size());
  for (int axis = 0; axis < 3; ++axis)
    for (const double sign : {1.0, -1.0}) {
      Eigen::Vector3d corner = centre;
      corner[axis] += sign * radius;
      m.vertices.push_back(corner);
    }
  // Corners +x -x +y -y +z -z; each face joins one of each pair, wound outwards.
  for (const int32_t x : {0, 1})
    for (const int32_t y : {2, 3})
      for (const int32_t z : {4, 5}) {
        const bool outward = ((x == 0) == (y == 2)) == (z == 4);
        m.triangles.push_back(outward ? std::array<int32_t, 3>{base + x, base + y, base + z}
                                      : std::array<int32_t, 3>{base + x, base + z, base + y});
      }
}

// The failures the view shows, where `pose` puts the part: solid red octahedra about a path
// width across, the selected one twice that, so that they stand out of the tubes around them.
template <class Shown>
void addFailureMarkers(render::Scene& scene, const ViewInput& input, const Eigen::Isometry3d& pose,
                       Shown shown) {
  if (!input.failures)
    return;
  const double radius = 0.6 * input.voxels.width;
  core::TriangleMesh markers;
  for (size_t i = 0; i < input.failures->size(); ++i) {
    const core::VerifyLocation& f = (*input.failures)[i];
    if (hasPlace(f) && shown(f))
      appendOctahedron(markers, pose * f.at,
                       int64_t(i) == input.selectedFailure ? 2.0 * radius : radius);
  }
  if (markers.triangles.empty())
    return;
  render::MeshLayer& m = scene.meshes.emplace_back(markers, render::Shading::Flat);
  m.color = Eigen::Vector3f(0.95f, 0.06f, 0.06f);
  m.specular = 0.1f;
}

} // namespace

Eigen::Vector4f clipPlane(int axis, double mm) {
  Eigen::Vector4f plane = Eigen::Vector4f::Zero();
  plane[axis] = 1.0f;
  plane[3] = -float(mm);
  return plane;
}

int64_t robotRow(const ViewInput& input) {
  if (!input.joints || !input.jointSamples || input.joints->empty())
    return -1;
  const std::vector<int64_t>& samples = *input.jointSamples;
  if (input.sample < 0)
    return int64_t(samples.size()) - 1;
  const auto it = std::upper_bound(samples.begin(), samples.end(), input.sample);
  return it == samples.begin() ? 0 : int64_t(it - samples.begin()) - 1;
}

Eigen::Isometry3d robotPartPose(const ViewInput& input) {
  const int64_t row = robotRow(input);
  if (row < 0 || !input.cell)
    return Eigen::Isometry3d::Identity();
  return input.cell->base * core::ur5Forward((*input.joints)[size_t(row)], input.cell->arm) *
         input.flangeToPart;
}

bool hasPlace(const core::VerifyLocation& location) {
  return location.sample >= 0 || !location.at.isZero();
}

render::Camera focusCamera(const render::Camera& camera, const Eigen::Vector3d& at, double radius,
                           float aspect) {
  const float halfFov = 0.5f * camera.fovYDegrees * 3.14159265f / 180.0f;
  const float narrower = std::min(halfFov, std::atan(std::tan(halfFov) * std::max(aspect, 1e-3f)));
  const float fitted = float(radius) / std::sin(narrower);
  render::Camera out = camera;
  out.target = at.cast<float>();
  out.eye = out.target - std::min(camera.distance(), fitted) * camera.forward();
  out.nearPlane = out.farPlane = 0.0f; // the stored planes were for the old distance
  return out;
}

core::TriangleMesh tubes(const std::vector<std::vector<Eigen::Vector3d>>& polylines,
                         double radius) {
  core::TriangleMesh m;
  for (const auto& line : polylines)
    for (size_t i = 0; i + 1 < line.size(); ++i)
      appendTube(m, line[i], line[i + 1], radius);
  return m;
}

core::TriangleMesh needles(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<Eigen::Vector3d>& directions, double length,
                           double radius) {
  core::TriangleMesh m;
  for (size_t i = 0; i < points.size() && i < directions.size(); ++i)
    appendTube(m, points[i], points[i] + length * directions[i], radius);
  return m;
}

Eigen::Vector3f roleColor(core::PassKind kind) {
  switch (kind) {
  case core::PassKind::Spiral:
    return {0.13f, 0.57f, 0.55f}; // viridis' middle: the spirals are coloured by order
  case core::PassKind::GapFill:
    return {0.96f, 0.55f, 0.10f};
  case core::PassKind::BareSpot:
    return {0.85f, 0.25f, 0.70f};
  case core::PassKind::Sliver:
    return {0.30f, 0.75f, 0.95f};
  case core::PassKind::Support:
    return {0.62f, 0.62f, 0.66f};
  }
  return {1.0f, 1.0f, 1.0f};
}

render::Scene buildScene(View view, const ViewInput& input, FieldKind field) {
  render::Scene scene;
  if (view != View::Robot)
    scene.platform.emplace(input.platform);
  switch (view) {
  case View::Robot: {
    const int64_t row = robotRow(input);
    if (row < 0 || !input.cell)
      break;
    const core::RobotCell& cell = *input.cell;
    // The table the arm stands on: a plate 1.6 m across with a 100 mm grid.
    core::Platform table;
    const Eigen::Vector3d b = cell.base.translation();
    table.outline = {{b.x() - 800, b.y() - 800},
                     {b.x() + 800, b.y() - 800},
                     {b.x() + 800, b.y() + 800},
                     {b.x() - 800, b.y() + 800}};
    table.thickness = 20.0;
    render::PlatformLayer& plate = scene.platform.emplace(table);
    plate.gridSpacing = 100.0f;
    // The arm: its collision capsules as cylinders, the links slate, the joints' housings blue.
    const core::JointVector& q = (*input.joints)[size_t(row)];
    core::TriangleMesh links, housings;
    const auto capsules = core::ur5Capsules(q, cell.arm);
    for (size_t i = 0; i < capsules.size(); ++i) {
      const core::Capsule& c = capsules[i];
      core::TriangleMesh& into = (i == 2 || i == 3) ? links : housings;
      appendCylinder(into, cell.base * c.a, cell.base * c.b, c.radius);
    }
    render::MeshLayer& arm = scene.meshes.emplace_back(links, render::Shading::Smooth);
    arm.color = Eigen::Vector3f(0.78f, 0.80f, 0.83f);
    arm.specular = 0.35f;
    render::MeshLayer& joints = scene.meshes.emplace_back(housings, render::Shading::Smooth);
    joints.color = Eigen::Vector3f(0.33f, 0.55f, 0.80f);
    joints.specular = 0.35f;
    // The platform and the part printed up to the sample, where the flange holds them.
    const Eigen::Isometry3d part = robotPartPose(input);
    // The adapter from the flange face (63 mm across, as the UR5's) to the platform's bottom.
    core::TriangleMesh mount = transformed(platformPrism(input.platform), part);
    const Eigen::Isometry3d flange = cell.base * core::ur5Forward(q, cell.arm);
    const Eigen::Vector3d z6 = flange.linear().col(2);
    appendCylinder(mount, flange.translation(),
                   flange.translation() +
                       std::max(0.0, cell.adapter.offset - input.platform.thickness) * z6,
                   cell.adapter.radius);
    render::MeshLayer& plateOnFlange = scene.meshes.emplace_back(mount);
    plateOnFlange.color = Eigen::Vector3f(0.40f, 0.44f, 0.50f);
    if (input.toolpaths) {
      const int64_t upTo = (*input.jointSamples)[size_t(row)];
      // The part printed so far, its support beads apart in their own colour.
      std::vector<std::vector<Eigen::Vector3d>> printed, supports;
      int64_t index = 0;
      for (const core::Toolpath& p : *input.toolpaths) {
        if (index > upTo)
          break;
        std::vector<Eigen::Vector3d>& line =
            (p.kind == core::PassKind::Support ? supports : printed).emplace_back();
        for (const Eigen::Vector3d& x : p.points)
          if (index++ <= upTo)
            line.push_back(part * x);
      }
      render::MeshLayer& m = scene.meshes.emplace_back(tubes(printed, 0.35 * input.voxels.width));
      m.color = Eigen::Vector3f(0.88f, 0.66f, 0.40f);
      m.specular = 0.2f;
      if (!supports.empty()) {
        render::MeshLayer& s =
            scene.meshes.emplace_back(tubes(supports, 0.35 * input.voxels.width));
        s.color = roleColor(core::PassKind::Support);
        s.specular = 0.1f;
      }
      // The failures up to the sample shown, with the part: past `upTo` when that sample is
      // unreachable (it has no configuration of its own). One without a sample by its layer.
      const int64_t shown = input.sample >= 0 ? input.sample : std::numeric_limits<int64_t>::max();
      int32_t shownLayer = 0;
      index = 0;
      for (const core::Toolpath& p : *input.toolpaths) {
        if (index > shown)
          break;
        shownLayer = p.layer;
        index += int64_t(p.points.size());
      }
      addFailureMarkers(scene, input, part, [&](const core::VerifyLocation& f) {
        return f.sample >= 0 ? f.sample <= shown : f.layer <= shownLayer;
      });
    }
    // The nozzle, fixed in the world: its cone and heater block.
    const core::NozzleModel nozzle;
    const Eigen::Vector3d up = -cell.nozzleAxis.normalized();
    core::TriangleMesh head;
    appendCone(head, cell.nozzleTip, up, nozzle.coneLength,
               nozzle.coneLength *
                   std::tan(nozzle.coneHalfAngleDeg * 3.14159265358979323846 / 180));
    const Eigen::Vector3d blockBottom = cell.nozzleTip + nozzle.coneLength * up;
    appendCylinder(head, blockBottom, blockBottom + nozzle.blockHeight * up,
                   0.5 * nozzle.blockWidth, 4);
    appendCylinder(head, blockBottom + nozzle.blockHeight * up,
                   blockBottom + (nozzle.blockHeight + 60.0) * up, 8.0);
    render::MeshLayer& h = scene.meshes.emplace_back(head);
    h.color = Eigen::Vector3f(0.85f, 0.35f, 0.25f);
    h.specular = 0.4f;
    break;
  }
  case View::Model:
    scene.meshes.emplace_back(input.mesh, render::Shading::Flat);
    break;
  case View::Voxels:
    scene.voxels = render::VoxelLayer::buildByHeight(input.voxels);
    break;
  case View::Field:
    scene.voxels = fieldLayer(input, field);
    break;
  case View::Layers:
    if (input.layers && !input.layers->empty()) {
      // Layers up to K coloured by index, muted; layer K itself in full colour and bright.
      const int32_t last = input.layers->back().index;
      const int32_t k = input.lastLayer > 0 ? std::min(input.lastLayer, last) : last;
      for (const core::WorkingSurface& s : *input.layers) {
        if (s.index > k)
          break;
        // A layer's parts over support voxels in the support beads' colour.
        core::TriangleMesh part, support;
        if (!s.support.empty()) {
          part.vertices = support.vertices = s.mesh.vertices;
          for (size_t t = 0; t < s.mesh.triangles.size(); ++t)
            (s.support[t] ? support : part).triangles.push_back(s.mesh.triangles[t]);
        }
        const Eigen::Vector3f turbo =
            render::colormapColor(render::Colormap::Turbo, float(s.index) / float(last));
        const Eigen::Vector3f c =
            s.index == k ? Eigen::Vector3f((turbo.cwiseMax(0.25f) * 1.15f).cwiseMin(1.0f))
                         : Eigen::Vector3f(0.45f * turbo + Eigen::Vector3f::Constant(0.3f));
        const Eigen::Vector3f grey =
            roleColor(core::PassKind::Support) * (s.index == k ? 1.2f : 0.8f);
        for (const core::TriangleMesh* mesh :
             {s.support.empty() ? &s.mesh : &std::as_const(part), &std::as_const(support)}) {
          if (mesh->triangles.empty())
            continue;
          render::MeshLayer& m = scene.meshes.emplace_back(*mesh, render::Shading::Flat);
          m.color = mesh == &support ? grey : c;
          m.specular = s.index == k ? 0.3f : 0.05f;
        }
      }
      addFailureMarkers(scene, input, Eigen::Isometry3d::Identity(),
                        [k](const core::VerifyLocation& f) { return f.layer <= k; });
    }
    break;
  case View::Toolpaths:
    if (input.toolpaths && !input.toolpaths->empty()) {
      // Layers before K muted, one colour each by index; layer K's paths in full colour by
      // their printing order, with its orientations as needles when asked.
      const int32_t last = input.toolpaths->back().layer;
      const int32_t k = input.lastLayer > 0 ? std::min(input.lastLayer, last) : last;
      const double radius = 0.18 * input.voxels.width;
      std::vector<std::vector<Eigen::Vector3d>> earlier;
      int32_t earlierLayer = -1;
      auto flushEarlier = [&] {
        if (earlier.empty())
          return;
        render::MeshLayer& m = scene.meshes.emplace_back(tubes(earlier, radius));
        const Eigen::Vector3f c =
            render::colormapColor(render::Colormap::Turbo, float(earlierLayer) / float(last));
        m.color = 0.45f * c + Eigen::Vector3f::Constant(0.3f);
        m.specular = 0.05f;
        earlier.clear();
      };
      int32_t pathsOnK = 0;
      for (const core::Toolpath& p : *input.toolpaths)
        pathsOnK += p.layer == k;
      for (const core::Toolpath& p : *input.toolpaths) {
        if (p.layer > k)
          break;
        if (p.layer < k) {
          if (p.layer != earlierLayer)
            flushEarlier();
          earlierLayer = p.layer;
          earlier.push_back(p.points);
          continue;
        }
        flushEarlier();
        render::MeshLayer& m = scene.meshes.emplace_back(tubes({p.points}, 1.4 * radius));
        // Spirals by their printing order; the other passes by what they are for.
        m.color =
            p.kind == core::PassKind::Spiral
                ? render::colormapColor(render::Colormap::Viridis,
                                        pathsOnK > 1 ? float(p.path) / float(pathsOnK - 1) : 0.8f)
                : roleColor(p.kind);
        m.specular = 0.3f;
        if (input.needles) {
          render::MeshLayer& n = scene.meshes.emplace_back(
              needles(p.points, p.directions, 2.5 * input.voxels.width, 0.5 * radius));
          n.color = Eigen::Vector3f(0.92f, 0.30f, 0.22f);
          n.specular = 0.1f;
        }
      }
      flushEarlier();
      addFailureMarkers(scene, input, Eigen::Isometry3d::Identity(),
                        [k](const core::VerifyLocation& f) { return f.layer <= k; });
    }
    break;
  }
  return scene;
}

render::Camera defaultCamera(const ViewInput& input, int width, int height, View view) {
  if (view == View::Robot && input.cell && robotRow(input) >= 0) {
    // Where the printing happens: the nozzle, the wrist and the part on the flange.
    const core::RobotCell& cell = *input.cell;
    Eigen::AlignedBox3f bounds(cell.nozzleTip.cast<float>());
    bounds.extend((cell.nozzleTip + Eigen::Vector3d(0, 0, 120)).cast<float>());
    const auto capsules = core::ur5Capsules((*input.joints)[size_t(robotRow(input))], cell.arm);
    for (size_t i = 4; i < capsules.size(); ++i)
      for (const Eigen::Vector3d& p : {capsules[i].a, capsules[i].b})
        bounds.extend((cell.base * p).cast<float>());
    return render::Camera::fit(bounds, -60.0f, 20.0f, float(width) / float(height));
  }
  // Fitted to the model and platform, not to the view's layers, so that every view of a plan
  // is seen from the same place.
  Eigen::AlignedBox3f bounds = input.mesh.bounds().cast<float>();
  for (const Eigen::Vector2d& p : input.platform.outline)
    bounds.extend(Eigen::Vector3f(float(p.x()), float(p.y()), 0.0f));
  return render::Camera::fit(bounds, -60.0f, 25.0f, float(width) / float(height));
}

} // namespace accrete::app
