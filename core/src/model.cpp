#include "accrete/core/model.h"

#include "accrete/core/errors.h"
#include "accrete/core/mesh_io.h"
#include "accrete/core/mesh_validation.h"

#include <cmath>

namespace accrete::core {

std::optional<UpAxis> parseUpAxis(std::string_view text) {
  if (text == "x" || text == "+x")
    return UpAxis::PosX;
  if (text == "-x")
    return UpAxis::NegX;
  if (text == "y" || text == "+y")
    return UpAxis::PosY;
  if (text == "-y")
    return UpAxis::NegY;
  if (text == "z" || text == "+z")
    return UpAxis::PosZ;
  if (text == "-z")
    return UpAxis::NegZ;
  return std::nullopt;
}

std::string toString(UpAxis axis) {
  switch (axis) {
  case UpAxis::PosX:
    return "x";
  case UpAxis::NegX:
    return "-x";
  case UpAxis::PosY:
    return "y";
  case UpAxis::NegY:
    return "-y";
  case UpAxis::PosZ:
    return "z";
  case UpAxis::NegZ:
    return "-z";
  }
  return "z";
}

Eigen::Matrix3d upRotation(UpAxis up) {
  // Rows are the platform axes expressed in file coordinates; each matrix has det +1.
  Eigen::Matrix3d r;
  switch (up) {
  case UpAxis::PosX: // file x -> z, file y -> y, file z -> -x
    r << 0, 0, -1, 0, 1, 0, 1, 0, 0;
    break;
  case UpAxis::NegX:
    r << 0, 0, 1, 0, 1, 0, -1, 0, 0;
    break;
  case UpAxis::PosY: // file y -> z, file z -> -y
    r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    break;
  case UpAxis::NegY:
    r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    break;
  case UpAxis::PosZ:
    r.setIdentity();
    break;
  case UpAxis::NegZ: // half turn about x
    r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    break;
  }
  return r;
}

Model loadModel(const std::filesystem::path& path, const LoadOptions& options, Progress* progress) {
  const std::string name = path.string();
  if (!(options.scale > 0.0) || !std::isfinite(options.scale))
    throw Error("--scale must be a positive number");
  if (options.scaleTo && (!(*options.scaleTo > 0.0) || !std::isfinite(*options.scaleTo)))
    throw Error("--scale-to must be a positive number of millimetres");

  Model model;
  model.path = path;
  MeshFileStats stats;
  model.mesh = readMeshFile(path, &stats, options.maxTriangles, progress);
  reportProgress(progress, 0.5);
  model.format = stats.format;
  model.fileVertices = stats.fileVertices;
  model.fileTriangles = stats.fileTriangles;
  model.droppedTriangles = stats.droppedTriangles;

  if (options.repair) {
    if (options.repairOptions.maxHoleEdges < 0)
      throw Error("--repair-holes must be a number of edges, 0 or more");
    model.repair = repairMesh(model.mesh, options.repairOptions, progress);
  }
  reportProgress(progress, 0.6);
  OrientResult oriented;
  try {
    oriented = validateSolid(model.mesh, name);
  } catch (const RepairableError& e) {
    if (!options.repair)
      throw RepairableError(std::string(e.what()) + "; --repair may fix it", name);
    throw Error(std::string(e.what()) + " after --repair (" + model.repair.summary() + ")", name);
  }
  model.components = oriented.components;
  model.flippedComponents = oriented.flippedComponents;
  reportProgress(progress, 0.8);

  // Rotate the chosen axis up, scale, then stand the model on z = 0 centred on x = y = 0.
  const Eigen::Matrix3d rotation = upRotation(options.up);
  Eigen::AlignedBox3d rotated;
  for (const Eigen::Vector3d& v : model.mesh.vertices)
    rotated.extend(rotation * v);
  double scale = options.scale;
  if (options.scaleTo)
    scale = *options.scaleTo / rotated.sizes().maxCoeff();
  const Eigen::Vector3d pivot(rotated.center().x(), rotated.center().y(), rotated.min().z());
  const Eigen::Vector3d translation = (-scale * pivot).array() + 0.0; // no -0 in the report

  Eigen::Matrix4d placement = Eigen::Matrix4d::Identity();
  placement.topLeftCorner<3, 3>() = scale * rotation;
  placement.topRightCorner<3, 1>() = translation;
  for (Eigen::Vector3d& v : model.mesh.vertices) {
    v = scale * (rotation * v) + translation;
    // The lowest vertex must sit exactly on the platform, not a rounding error away from it.
    if (std::abs(v.z()) < 1e-12 * scale * rotated.sizes().maxCoeff())
      v.z() = 0.0;
  }
  model.fileToPlatform = placement;
  model.volume = oriented.volume * scale * scale * scale;
  const Eigen::AlignedBox3d placed = model.mesh.bounds();
  model.size = placed.sizes();
  if (!model.size.allFinite() || !(model.volume > 0.0))
    throw Error("mesh is too large or too small after scaling", name);
  return model;
}

} // namespace accrete::core
