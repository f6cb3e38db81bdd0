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

} // namespace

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
