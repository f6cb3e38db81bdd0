#pragma once

#include "accrete/core/mesh.h"
#include "accrete/core/platform.h"
#include "accrete/core/voxel_grid.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace accrete::render {

// A process-wide unique id. Each layer carries the id of its current GPU-side data; the
// renderer re-uploads a layer's buffers only when the id differs from the one it uploaded,
// so a GUI can hand the same Scene over every frame at no cost.
uint64_t newGeneration();

enum class Shading {
  Flat,   // one normal per triangle: facets and sharp edges read clearly
  Smooth, // area-weighted vertex normals
};

// Triangles ready for upload: interleaved position and normal, in world millimetres.
struct MeshGeometry {
  std::vector<float> vertices; // x y z nx ny nz per vertex
  std::vector<uint32_t> indices;
  Eigen::AlignedBox3f bounds; // empty when there are no vertices
  uint64_t generation = 0;

  int64_t vertexCount() const { return int64_t(vertices.size() / 6); }
};

// A lit triangle mesh (the model, a working surface).
class MeshLayer {
public:
  MeshLayer() = default;
  explicit MeshLayer(const core::TriangleMesh& mesh, Shading shading = Shading::Flat);

  void setMesh(const core::TriangleMesh& mesh, Shading shading = Shading::Flat);
  const MeshGeometry& geometry() const { return geometry_; }

  // Drawing state, read every frame (changing it never re-uploads).
  Eigen::Vector3f color{0.88f, 0.66f, 0.40f};
  float specular = 0.18f;
  bool visible = true;

private:
  MeshGeometry geometry_;
};

// The printing plate: its convex outline on z = 0 extruded down by its thickness, in a muted
// slate colour with a millimetre grid on top so the model reads clearly on it.
class PlatformLayer {
public:
  PlatformLayer() = default;
  explicit PlatformLayer(const core::Platform& platform);

  void setPlatform(const core::Platform& platform);
  const MeshGeometry& geometry() const { return geometry_; }

  Eigen::Vector3f color{0.40f, 0.44f, 0.50f};
  Eigen::Vector3f gridColor{0.56f, 0.60f, 0.66f};
  float gridSpacing = 10.0f; // mm; 0 = no grid
  bool visible = true;

private:
  MeshGeometry geometry_;
};

enum class Colormap { Turbo, Viridis, Grey };

// Scalars mapped to the two ends of the colormap; values outside are clamped, NaN is grey.
struct ScalarRange {
  float min = 0.0f;
  float max = 1.0f;
};

// The colormap's colour at t in [0, 1] (clamped), as the voxel shader computes it.
Eigen::Vector3f colormapColor(Colormap colormap, float t);

// The smallest range holding every finite value; {0, 1} when there is none.
ScalarRange finiteRange(std::span<const float> values);

// Directions of voxel faces, as stored in VoxelFace::direction.
enum FaceDirection : uint16_t { NegX = 0, PosX, NegY, PosY, NegZ, PosZ };

// One exposed face: the voxel's cell and the direction the face looks in. 8 bytes, uploaded
// as is as one instance.
struct VoxelFace {
  uint16_t i, j, k;
  uint16_t direction;
};

struct VoxelLayerOptions {
  // Optional mask, one byte per voxel: only voxels with a nonzero entry are drawn, and a face
  // towards a masked-out neighbour counts as exposed (cut views, "printed so far" views).
  std::span<const uint8_t> include;
};

// A voxel grid drawn as its exposed faces only (a face whose neighbour cell holds no drawn
// voxel), each coloured through a colormap by its voxel's scalar. Geometry and scalars are
// uploaded separately: setScalars re-colours without touching the face buffer.
class VoxelLayer {
public:
  VoxelLayer() = default;

  // scalars has one value per voxel of grid (grid.size()). Throws std::invalid_argument when
  // its size is wrong or the grid is larger than 65535 cells along an axis.
  static VoxelLayer build(const core::VoxelGrid& grid, std::span<const float> scalars,
                          ScalarRange range, const VoxelLayerOptions& options = {});
  // The default view: coloured by the voxel centre's height z over the grid's height range.
  static VoxelLayer buildByHeight(const core::VoxelGrid& grid,
                                  const VoxelLayerOptions& options = {});

  // New per-voxel scalars (grid.size() values) for the same faces; range is left as is.
  void setScalars(std::span<const float> voxelScalars);

  const std::vector<VoxelFace>& faces() const { return faces_; }
  // The voxel index of each face, to spread per-voxel scalars over faces.
  const std::vector<int32_t>& faceVoxels() const { return faceVoxels_; }
  const std::vector<float>& faceScalars() const { return faceScalars_; }
  int64_t voxelCount() const { return voxelCount_; }
  const Eigen::Vector3f& origin() const { return origin_; }
  float width() const { return width_; }
  const Eigen::AlignedBox3f& bounds() const { return bounds_; }
  uint64_t geometryGeneration() const { return geometryGeneration_; }
  uint64_t scalarGeneration() const { return scalarGeneration_; }

  ScalarRange range;
  Colormap colormap = Colormap::Turbo;
  float edgeStrength = 0.28f; // darkening of face borders when faces are large on screen
  bool visible = true;

private:
  std::vector<VoxelFace> faces_;
  std::vector<int32_t> faceVoxels_;
  std::vector<float> faceScalars_;
  int64_t voxelCount_ = 0;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  float width_ = 0.0f;
  Eigen::AlignedBox3f bounds_;
  uint64_t geometryGeneration_ = 0;
  uint64_t scalarGeneration_ = 0;
};

// The exposed faces of grid (those whose neighbour cell is empty, outside the grid, or masked
// out by include), voxel by voxel from the last voxel to the first (top slab first, so that
// views from above draw near faces first), each voxel's faces in FaceDirection order.
std::vector<VoxelFace> exposedFaces(const core::VoxelGrid& grid,
                                    std::span<const uint8_t> include = {},
                                    std::vector<int32_t>* faceVoxels = nullptr);

// An include mask for a solid section: 1 for voxels whose centre has dot(plane, (c, 1)) <= 0.
// A layer built with it shows the faces on the cut, where Scene::clipPlane alone (cheap, for
// dragging the plane) only hides voxels and leaves the hollow shell open.
std::vector<uint8_t> clipMask(const core::VoxelGrid& grid, const Eigen::Vector4f& plane);

// The z of each voxel's centre: the "colour by height" scalar.
std::vector<float> voxelCenterHeights(const core::VoxelGrid& grid);

// Everything the renderer draws. Layers are moved in; the renderer keeps GPU copies keyed by
// generation, so a Scene may be rebuilt or kept between frames.
struct Scene {
  std::optional<PlatformLayer> platform;
  std::vector<MeshLayer> meshes;
  std::optional<VoxelLayer> voxels;
  // Optional cut of meshes and voxels (not the platform): world points with dot(plane, (p, 1))
  // > 0 are hidden, voxels by their centre. See clipMask for a solid voxel section.
  std::optional<Eigen::Vector4f> clipPlane;

  // The bounds of the visible layers; empty when there is nothing to draw.
  Eigen::AlignedBox3f bounds() const;
};

} // namespace accrete::render
