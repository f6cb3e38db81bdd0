#include "accrete/render/scene.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace accrete::render {
namespace {

void pushVertex(MeshGeometry& geometry, const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  geometry.vertices.insert(geometry.vertices.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()});
  geometry.bounds.extend(p);
}

Eigen::Vector3f unitOr(const Eigen::Vector3f& v, const Eigen::Vector3f& fallback) {
  const float length = v.norm();
  return length > 0.0f && std::isfinite(length) ? Eigen::Vector3f(v / length) : fallback;
}

MeshGeometry meshGeometry(const core::TriangleMesh& mesh, Shading shading) {
  const int64_t vertexCount = int64_t(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int32_t v : t)
      if (v < 0 || v >= vertexCount)
        throw std::invalid_argument("mesh triangle refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(vertexCount));

  MeshGeometry geometry;
  geometry.generation = newGeneration();
  const Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  if (shading == Shading::Flat) {
    // Three vertices of their own per triangle, all with the triangle's normal.
    geometry.vertices.reserve(mesh.triangles.size() * 18);
    geometry.indices.reserve(mesh.triangles.size() * 3);
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const Eigen::Vector3f n = unitOr(mesh.areaNormal(int32_t(t)).cast<float>(), up);
      for (int32_t v : mesh.triangles[t]) {
        geometry.indices.push_back(uint32_t(geometry.indices.size()));
        pushVertex(geometry, mesh.vertices[size_t(v)].cast<float>(), n);
      }
    }
  } else {
    std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const Eigen::Vector3d n = mesh.areaNormal(int32_t(t)); // area-weighted by construction
      for (int32_t v : mesh.triangles[t])
        normals[size_t(v)] += n;
    }
    geometry.vertices.reserve(mesh.vertices.size() * 6);
    for (size_t v = 0; v < mesh.vertices.size(); ++v)
      pushVertex(geometry, mesh.vertices[v].cast<float>(), unitOr(normals[v].cast<float>(), up));
    geometry.indices.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles)
      for (int32_t v : t)
        geometry.indices.push_back(uint32_t(v));
  }
  return geometry;
}

MeshGeometry platformGeometry(const core::Platform& platform) {
  MeshGeometry geometry;
  geometry.generation = newGeneration();
  const auto& outline = platform.outline;
  const size_t n = outline.size();
  if (n < 3)
    return geometry;
  const float bottom = -float(std::max(platform.thickness, 0.0));
  auto at = [&](size_t i, float z) {
    return Eigen::Vector3f(float(outline[i].x()), float(outline[i].y()), z);
  };
  auto triangle = [&](uint32_t a, uint32_t b, uint32_t c) {
    geometry.indices.insert(geometry.indices.end(), {a, b, c});
  };

  // Top (z = 0, facing up) and bottom (facing down) as fans: the outline is convex.
  const uint32_t top = 0;
  for (size_t i = 0; i < n; ++i)
    pushVertex(geometry, at(i, 0.0f), Eigen::Vector3f::UnitZ());
  for (uint32_t i = 1; i + 1 < n; ++i)
    triangle(top, top + i, top + i + 1);
  const uint32_t base = uint32_t(n);
  for (size_t i = 0; i < n; ++i)
    pushVertex(geometry, at(i, bottom), -Eigen::Vector3f::UnitZ());
  for (uint32_t i = 1; i + 1 < n; ++i)
    triangle(base, base + i + 1, base + i);

  // Sides: one quad per edge with its outward normal (the outline is counter-clockwise).
  if (bottom < 0.0f) {
    for (size_t i = 0; i < n; ++i) {
      const size_t j = (i + 1) % n;
      const Eigen::Vector2d edge = outline[j] - outline[i];
      const Eigen::Vector3f normal = unitOr(
          Eigen::Vector3f(float(edge.y()), float(-edge.x()), 0.0f), Eigen::Vector3f::UnitX());
      const uint32_t first = uint32_t(geometry.vertexCount());
      pushVertex(geometry, at(i, 0.0f), normal);
      pushVertex(geometry, at(i, bottom), normal);
      pushVertex(geometry, at(j, bottom), normal);
      pushVertex(geometry, at(j, 0.0f), normal);
      triangle(first, first + 1, first + 2);
      triangle(first, first + 2, first + 3);
    }
  }
  return geometry;
}

void checkGrid(const core::VoxelGrid& grid) {
  if ((grid.dims.array() < 0).any() || (grid.dims.array() > 65535).any())
    throw std::invalid_argument("voxel grid dimensions must lie in 0..65535 for drawing");
  if (int64_t(grid.cellToVoxel.size()) != grid.cellCount())
    throw std::invalid_argument("voxel grid cellToVoxel does not match its dimensions");
}

} // namespace

uint64_t newGeneration() {
  static std::atomic<uint64_t> next{1};
  return next++;
}

MeshLayer::MeshLayer(const core::TriangleMesh& mesh, Shading shading) {
  setMesh(mesh, shading);
}

void MeshLayer::setMesh(const core::TriangleMesh& mesh, Shading shading) {
  geometry_ = meshGeometry(mesh, shading);
}

PlatformLayer::PlatformLayer(const core::Platform& platform) {
  setPlatform(platform);
}

void PlatformLayer::setPlatform(const core::Platform& platform) {
  geometry_ = platformGeometry(platform);
}

Eigen::Vector3f colormapColor(Colormap colormap, float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  switch (colormap) {
  case Colormap::Turbo: {
    // The polynomial approximation of Turbo (Mikhailov 2019) of shaders/voxel.vert.
    const float t2 = t * t, t3 = t2 * t, t4 = t2 * t2, t5 = t4 * t;
    c.x() = 0.13572138f + 4.61539260f * t - 42.66032258f * t2 + 132.13108234f * t3 -
            152.94239396f * t4 + 59.28637943f * t5;
    c.y() = 0.09140261f + 2.19418839f * t + 4.84296658f * t2 - 14.18503333f * t3 +
            4.27729857f * t4 + 2.82956604f * t5;
    c.z() = 0.10667330f + 12.64194608f * t - 60.58204836f * t2 + 110.36276771f * t3 -
            89.90310912f * t4 + 27.34824973f * t5;
    break;
  }
  case Colormap::Viridis: {
    const Eigen::Vector3f k[7] = {
        {0.2777273f, 0.0054073f, 0.3340998f},   {0.1050930f, 1.4046135f, 1.3845902f},
        {-0.3308618f, 0.2148476f, 0.0950952f},  {-4.6342305f, -5.7991010f, -19.3324410f},
        {6.2282699f, 14.1799334f, 56.6905526f}, {4.7763850f, -13.7451454f, -65.3530326f},
        {-5.4354559f, 4.6458526f, 26.3124352f}};
    c = k[6];
    for (int i = 5; i >= 0; --i)
      c = k[i] + t * c;
    break;
  }
  case Colormap::Grey:
    c = Eigen::Vector3f::Constant(0.15f + 0.8f * t);
    break;
  }
  return c.cwiseMax(0.0f).cwiseMin(1.0f);
}

ScalarRange finiteRange(std::span<const float> values) {
  float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
  for (float v : values) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (lo > hi)
    return {};
  return {lo, hi};
}

std::vector<VoxelFace> exposedFaces(const core::VoxelGrid& grid, std::span<const uint8_t> include,
                                    std::vector<int32_t>* faceVoxels) {
  checkGrid(grid);
  const size_t voxelCount = grid.voxels.size();
  if (!include.empty() && include.size() != voxelCount)
    throw std::invalid_argument("voxel include mask has " + std::to_string(include.size()) +
                                " entries for " + std::to_string(voxelCount) + " voxels");

  const int64_t dx = grid.dims.x(), dxy = int64_t(grid.dims.x()) * grid.dims.y();
  const int32_t* cells = grid.cellToVoxel.data();
  const bool masked = !include.empty();
  auto drawn = [&](int64_t cell) {
    const int32_t v = cells[cell];
    return v >= 0 && (!masked || include[size_t(v)] != 0);
  };

  std::vector<VoxelFace> faces;
  // A solid model exposes about one to two faces per voxel; reserve to avoid most regrowth.
  faces.reserve(voxelCount + voxelCount / 2 + 16);
  if (faceVoxels) {
    faceVoxels->clear();
    faceVoxels->reserve(faces.capacity());
  }
  const Eigen::Vector3i last = grid.dims - Eigen::Vector3i::Ones();
  // Top slab first: the usual view is from above, and drawing near faces first lets the depth
  // test reject most hidden fragments before shading (several times less work on llvmpipe).
  for (size_t v = voxelCount; v-- > 0;) {
    if (masked && !include[v])
      continue;
    const Eigen::Vector3i& c = grid.voxels[v];
    const int64_t cell = grid.linearIndex(c);
    const bool exposed[6] = {
        c.x() == 0 || !drawn(cell - 1),   c.x() == last.x() || !drawn(cell + 1),
        c.y() == 0 || !drawn(cell - dx),  c.y() == last.y() || !drawn(cell + dx),
        c.z() == 0 || !drawn(cell - dxy), c.z() == last.z() || !drawn(cell + dxy),
    };
    for (uint16_t d = 0; d < 6; ++d) {
      if (!exposed[d])
        continue;
      faces.push_back({uint16_t(c.x()), uint16_t(c.y()), uint16_t(c.z()), d});
      if (faceVoxels)
        faceVoxels->push_back(int32_t(v));
    }
  }
  return faces;
}

std::vector<uint8_t> clipMask(const core::VoxelGrid& grid, const Eigen::Vector4f& plane) {
  std::vector<uint8_t> mask(grid.voxels.size());
  const Eigen::Vector3d normal = plane.head<3>().cast<double>();
  for (size_t v = 0; v < grid.voxels.size(); ++v)
    mask[v] = normal.dot(grid.cellCenter(grid.voxels[v])) + plane.w() <= 0.0 ? 1 : 0;
  return mask;
}

std::vector<float> voxelCenterHeights(const core::VoxelGrid& grid) {
  std::vector<float> heights(grid.voxels.size());
  for (size_t v = 0; v < grid.voxels.size(); ++v)
    heights[v] = float(grid.origin.z() + grid.width * (grid.voxels[v].z() + 0.5));
  return heights;
}

VoxelLayer VoxelLayer::build(const core::VoxelGrid& grid, std::span<const float> scalars,
                             ScalarRange range, const VoxelLayerOptions& options) {
  if (scalars.size() != grid.voxels.size())
    throw std::invalid_argument("voxel layer got " + std::to_string(scalars.size()) +
                                " scalars for " + std::to_string(grid.voxels.size()) + " voxels");
  VoxelLayer layer;
  layer.faces_ = exposedFaces(grid, options.include, &layer.faceVoxels_);
  layer.voxelCount_ = grid.size();
  layer.origin_ = grid.origin.cast<float>();
  layer.width_ = float(grid.width);
  layer.range = range;

  // Bounds of the drawn voxels, from their cells.
  Eigen::AlignedBox3i cells;
  for (size_t v = 0; v < grid.voxels.size(); ++v)
    if (options.include.empty() || options.include[v])
      cells.extend(grid.voxels[v]);
  if (!cells.isEmpty()) {
    layer.bounds_.extend(layer.origin_ + layer.width_ * cells.min().cast<float>());
    layer.bounds_.extend(layer.origin_ +
                         layer.width_ * (cells.max() + Eigen::Vector3i::Ones()).cast<float>());
  }
  layer.geometryGeneration_ = newGeneration();
  layer.setScalars(scalars);
  return layer;
}

VoxelLayer VoxelLayer::buildByHeight(const core::VoxelGrid& grid,
                                     const VoxelLayerOptions& options) {
  const std::vector<float> heights = voxelCenterHeights(grid);
  return build(grid, heights, finiteRange(heights), options);
}

void VoxelLayer::setScalars(std::span<const float> voxelScalars) {
  if (int64_t(voxelScalars.size()) != voxelCount_)
    throw std::invalid_argument("voxel layer got " + std::to_string(voxelScalars.size()) +
                                " scalars for " + std::to_string(voxelCount_) + " voxels");
  faceScalars_.resize(faceVoxels_.size());
  for (size_t f = 0; f < faceVoxels_.size(); ++f)
    faceScalars_[f] = voxelScalars[size_t(faceVoxels_[f])];
  scalarGeneration_ = newGeneration();
}

Eigen::AlignedBox3f Scene::bounds() const {
  Eigen::AlignedBox3f box;
  if (platform && platform->visible && !platform->geometry().bounds.isEmpty())
    box.extend(platform->geometry().bounds);
  for (const MeshLayer& mesh : meshes)
    if (mesh.visible && !mesh.geometry().bounds.isEmpty())
      box.extend(mesh.geometry().bounds);
  if (voxels && voxels->visible && !voxels->bounds().isEmpty())
    box.extend(voxels->bounds());
  return box;
}

} // namespace accrete::render
