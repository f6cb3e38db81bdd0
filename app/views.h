#pragma once

#include "accrete/core/mesh.h"
#include "accrete/core/platform.h"
#include "accrete/core/voxel_grid.h"
#include "accrete/render/camera.h"
#include "accrete/render/scene.h"

#include <optional>
#include <string>
#include <string_view>

namespace accrete::app {

// What a picture shows. The GUI and `accrete render` build their scenes through the same
// function, so that whatever the GUI shows the command line renders identically.
enum class View { Model, Voxels };

std::optional<View> parseView(std::string_view name);
const char* viewName(View view);

// The data a view is built from: the placed model, its platform and voxels.
struct ViewInput {
  const core::TriangleMesh& mesh;
  const core::Platform& platform;
  const core::VoxelGrid& voxels;
};

render::Scene buildScene(View view, const ViewInput& input);

// The default camera: a 3/4 view from the front left, fitted to the model and its platform.
render::Camera defaultCamera(const ViewInput& input, int width, int height);

} // namespace accrete::app
