#include "views.h"

namespace accrete::app {

std::optional<View> parseView(std::string_view name) {
  if (name == "model")
    return View::Model;
  if (name == "voxels")
    return View::Voxels;
  return std::nullopt;
}

const char* viewName(View view) {
  return view == View::Model ? "model" : "voxels";
}

render::Scene buildScene(View view, const ViewInput& input) {
  render::Scene scene;
  scene.platform.emplace(input.platform);
  switch (view) {
  case View::Model:
    scene.meshes.emplace_back(input.mesh, render::Shading::Flat);
    break;
  case View::Voxels:
    scene.voxels = render::VoxelLayer::buildByHeight(input.voxels);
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
