#include "views.h"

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

} // namespace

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

render::Scene buildScene(View view, const ViewInput& input, FieldKind field) {
  render::Scene scene;
  scene.platform.emplace(input.platform);
  switch (view) {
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
        render::MeshLayer& m = scene.meshes.emplace_back(s.mesh, render::Shading::Flat);
        const Eigen::Vector3f c =
            render::colormapColor(render::Colormap::Turbo, float(s.index) / float(last));
        m.color = s.index == k ? Eigen::Vector3f(c.cwiseMax(0.25f) * 1.15f).cwiseMin(1.0f)
                               : Eigen::Vector3f(0.45f * c + Eigen::Vector3f::Constant(0.3f));
        m.specular = s.index == k ? 0.3f : 0.05f;
      }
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
        m.color = render::colormapColor(render::Colormap::Viridis,
                                        pathsOnK > 1 ? float(p.path) / float(pathsOnK - 1) : 0.8f);
        m.specular = 0.3f;
        if (input.needles) {
          render::MeshLayer& n = scene.meshes.emplace_back(
              needles(p.points, p.directions, 2.5 * input.voxels.width, 0.5 * radius));
          n.color = Eigen::Vector3f(0.92f, 0.30f, 0.22f);
          n.specular = 0.1f;
        }
      }
      flushEarlier();
    }
    break;
  }
  return scene;
}

render::Camera defaultCamera(const ViewInput& input, int width, int height) {
  // Fitted to the model and platform, not to the view's layers, so that every view of a plan
  // is seen from the same place.
  Eigen::AlignedBox3f bounds = input.mesh.bounds().cast<float>();
  for (const Eigen::Vector2d& p : input.platform.outline)
    bounds.extend(Eigen::Vector3f(float(p.x()), float(p.y()), 0.0f));
  return render::Camera::fit(bounds, -60.0f, 25.0f, float(width) / float(height));
}

} // namespace accrete::app
