#pragma once

#include "accrete/core/mesh.h"
#include "accrete/core/platform.h"
#include "accrete/core/robot_poses.h"
#include "accrete/core/toolpaths.h"
#include "accrete/core/verify.h"
#include "accrete/core/voxel_grid.h"
#include "accrete/core/working_surfaces.h"
#include "accrete/render/camera.h"
#include "accrete/render/scene.h"

#include <optional>
#include <string>
#include <string_view>

namespace accrete::app {

// What a picture shows. The GUI and `accrete render` build their scenes through the same
// function, so that whatever the GUI shows the command line renders identically.
enum class View { Model, Voxels, Field, Layers, Toolpaths, Robot };
// What the field view colours the voxels by (§4): G, F~, or which voxels are missed.
enum class FieldKind { Growing, Peeling, Missed };

std::optional<View> parseView(std::string_view name);
const char* viewName(View view);
std::optional<FieldKind> parseFieldKind(std::string_view name);

// The data a view is built from: the placed model, its platform and voxels, and the fields of
// the decomposition (per voxel of `voxels`, which then includes any support voxels).
struct ViewInput {
  const core::TriangleMesh& mesh;
  const core::Platform& platform;
  const core::VoxelGrid& voxels;
  const std::vector<int32_t>* layer = nullptr;               // G, 0 for a missed voxel
  const std::vector<int32_t>* peel = nullptr;                // F~
  const std::vector<uint8_t>* shadowed = nullptr;            // Definition 4
  const std::vector<core::WorkingSurface>* layers = nullptr; // S_i (§4.5)
  const std::vector<core::Toolpath>* toolpaths = nullptr;    // §5.1-5.2, in printing order
  int32_t lastLayer = 0; // layers and toolpaths views: S_1 .. S_lastLayer, that one highlighted
  bool needles = false;  // toolpaths view: the orientations of layer lastLayer
  // Robot view (§5.3): the chosen configurations, the tool-path sample each is at (indices
  // over all samples in printing order), the cell, and the sample shown (negative: the last).
  const std::vector<core::JointVector>* joints = nullptr;
  const std::vector<int64_t>* jointSamples = nullptr;
  const core::RobotCell* cell = nullptr;
  Eigen::Isometry3d flangeToPart = Eigen::Isometry3d::Identity();
  int64_t sample = -1;
  // Where the plan's verification fails (part frame), drawn in red over the layers, toolpaths
  // and robot views: those of layers up to lastLayer, in the robot view those up to the sample
  // shown. The selected one (an index into them, or -1) is drawn larger.
  const std::vector<core::VerifyLocation>* failures = nullptr;
  int64_t selectedFailure = -1;
};

// Tubes of `radius` along each polyline (square sections, flat shaded), and needles: thin
// tubes from each point along its direction, `length` long.
core::TriangleMesh tubes(const std::vector<std::vector<Eigen::Vector3d>>& polylines, double radius);
// The colour of a pass by its role (toolpaths.csv's role) in the views and the panel's legend.
Eigen::Vector3f roleColor(core::PassKind kind);
core::TriangleMesh needles(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<Eigen::Vector3d>& directions, double length,
                           double radius);

render::Scene buildScene(View view, const ViewInput& input, FieldKind field = FieldKind::Growing);

// The default camera: a 3/4 view from the front left, fitted to the model and its platform (the
// robot view: to the cell).
render::Camera defaultCamera(const ViewInput& input, int width, int height,
                             View view = View::Model);

// The plane that hides what lies beyond `mm` along axis 0, 1 or 2 (x, y, z): Scene::clipPlane.
Eigen::Vector4f clipPlane(int axis, double mm);

// The configuration the robot view shows: the last one at or before input.sample; -1 if none.
int64_t robotRow(const ViewInput& input);
// Where the robot view holds the part at that configuration: part frame to world (identity
// when there is none, as in the other views, which draw the part frame as the world).
Eigen::Isometry3d robotPartPose(const ViewInput& input);

// A verification failure has a place to show: a sample, or a position of its own.
bool hasPlace(const core::VerifyLocation& location);

// `camera` turned to look at `at` from the same direction, no farther than the distance at
// which a sphere of `radius` there fills the narrower field of view.
render::Camera focusCamera(const render::Camera& camera, const Eigen::Vector3d& at, double radius,
                           float aspect);

} // namespace accrete::app
