#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <vector>

namespace accrete::core {

// An indexed triangle mesh in millimetres. Triangles are counter-clockwise seen from outside.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int32_t, 3>> triangles;

  Eigen::AlignedBox3d bounds() const;
  // Signed volume by the divergence theorem; positive for an outward-oriented closed mesh.
  double signedVolume() const;
  double area() const;
  // Unnormalised normal (b - a) x (c - a) of triangle t: twice its area times the unit normal.
  Eigen::Vector3d areaNormal(int32_t t) const;
};

// Solid angle of the triangle (a, b, c) seen from the origin, signed by its orientation
// (Van Oosterom and Strackee 1983).
double solidAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Winding number of the mesh around p: 1 inside a closed outward mesh, 0 outside.
double windingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p);

} // namespace accrete::core
