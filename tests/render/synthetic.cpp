#include "synthetic.h"

#include <cmath>
#include <numbers>

namespace accrete::synthetic {

core::TriangleMesh box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  core::TriangleMesh mesh;
  for (int c = 0; c < 8; ++c)
    mesh.vertices.emplace_back((c & 1) ? max.x() : min.x(), (c & 2) ? max.y() : min.y(),
                               (c & 4) ? max.z() : min.z());
  // Corner index bits: x = 1, y = 2, z = 4. Counter-clockwise seen from outside.
  mesh.triangles = {{0, 2, 3}, {0, 3, 1},  // -z
                    {4, 5, 7}, {4, 7, 6},  // +z
                    {0, 1, 5}, {0, 5, 4},  // -y
                    {2, 6, 7}, {2, 7, 3},  // +y
                    {0, 4, 6}, {0, 6, 2},  // -x
                    {1, 3, 7}, {1, 7, 5}}; // +x
  return mesh;
}

core::TriangleMesh merge(std::initializer_list<core::TriangleMesh> parts) {
  core::TriangleMesh mesh;
  for (const core::TriangleMesh& part : parts) {
    const int32_t offset = int32_t(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (const auto& t : part.triangles)
      mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
  return mesh;
}

core::TriangleMesh steppedShape() {
  return merge({box({-20, -12, 0}, {20, 12, 10}), box({-14, -8, 10}, {10, 8, 22}),
                box({-8, -5, 22}, {24, 5, 30})});
}

core::TriangleMesh sphere(double radius, int slices, int stacks) {
  core::TriangleMesh mesh;
  const double pi = std::numbers::pi;
  mesh.vertices.emplace_back(0, 0, 0); // south pole
  for (int s = 1; s < stacks; ++s) {
    const double theta = pi * s / stacks; // from the south pole
    for (int l = 0; l < slices; ++l) {
      const double phi = 2 * pi * l / slices;
      mesh.vertices.emplace_back(radius * std::sin(theta) * std::cos(phi),
                                 radius * std::sin(theta) * std::sin(phi),
                                 radius * (1 - std::cos(theta)));
    }
  }
  mesh.vertices.emplace_back(0, 0, 2 * radius); // north pole
  const int32_t north = int32_t(mesh.vertices.size()) - 1;
  auto ring = [&](int s, int l) { return 1 + (s - 1) * slices + (l % slices); };
  for (int l = 0; l < slices; ++l)
    mesh.triangles.push_back({0, ring(1, l + 1), ring(1, l)});
  for (int s = 1; s + 1 < stacks; ++s)
    for (int l = 0; l < slices; ++l) {
      mesh.triangles.push_back({ring(s, l), ring(s, l + 1), ring(s + 1, l + 1)});
      mesh.triangles.push_back({ring(s, l), ring(s + 1, l + 1), ring(s + 1, l)});
    }
  for (int l = 0; l < slices; ++l)
    mesh.triangles.push_back({north, ring(stacks - 1, l), ring(stacks - 1, l + 1)});
  return mesh;
}

core::Platform rectanglePlatform(double halfX, double halfY, double thickness) {
  core::Platform platform;
  platform.outline = {{-halfX, -halfY}, {halfX, -halfY}, {halfX, halfY}, {-halfX, halfY}};
  platform.thickness = thickness;
  platform.automatic = false;
  return platform;
}

core::VoxelGrid voxelGrid(const Eigen::Vector3i& dims, double width,
                          const std::function<bool(int, int, int)>& solid) {
  core::VoxelGrid grid;
  grid.dims = dims;
  grid.width = width;
  grid.origin = Eigen::Vector3d(-0.5 * width * dims.x(), -0.5 * width * dims.y(), 0.0);
  grid.cellToVoxel.assign(size_t(grid.cellCount()), -1);
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i)
        if (solid(i, j, k)) {
          const Eigen::Vector3i cell(i, j, k);
          grid.cellToVoxel[size_t(grid.linearIndex(cell))] = int32_t(grid.voxels.size());
          grid.voxels.push_back(cell);
          grid.flags.push_back(core::VoxelGrid::Interior);
        }
  return grid;
}

core::VoxelGrid pyramidGrid() {
  const Eigen::Vector3i dims(24, 18, 14);
  return voxelGrid(dims, 2.0, [](int i, int j, int k) {
    // Steps shrinking by one cell per layer pair, a tunnel along y through the lower layers,
    // and a bridge on top reaching out over empty space (overhang faces point down).
    const int inset = k / 2;
    const bool step = i >= inset && i < 18 - inset && j >= inset && j < 18 - inset && k < 12;
    const bool tunnel = k < 3 && i >= 7 && i < 11;
    const bool bridge = k >= 8 && k < 10 && j >= 7 && j < 11 && i >= 6 && i < 24;
    const bool hole = k >= 6 && (i - 9) * (i - 9) + (j - 9) * (j - 9) < 5;
    return ((step && !tunnel) || bridge) && !hole;
  });
}

} // namespace accrete::synthetic
