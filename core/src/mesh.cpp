#include "accrete/core/mesh.h"

#include <cmath>
#include <numbers>

namespace accrete::core {

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : vertices)
    box.extend(v);
  return box;
}

Eigen::Vector3d TriangleMesh::areaNormal(int32_t t) const {
  const auto& f = triangles[t];
  const Eigen::Vector3d& a = vertices[f[0]];
  return (vertices[f[1]] - a).cross(vertices[f[2]] - a);
}

double TriangleMesh::signedVolume() const {
  // Sum of signed tetrahedra against the bounding-box centre, which keeps the terms small and
  // the sum accurate for models far from the origin.
  const Eigen::Vector3d o =
      vertices.empty() ? Eigen::Vector3d::Zero().eval() : Eigen::Vector3d(bounds().center());
  double volume = 0.0;
  for (const auto& f : triangles) {
    const Eigen::Vector3d a = vertices[f[0]] - o;
    const Eigen::Vector3d b = vertices[f[1]] - o;
    const Eigen::Vector3d c = vertices[f[2]] - o;
    volume += a.dot(b.cross(c));
  }
  return volume / 6.0;
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (int32_t t = 0; t < static_cast<int32_t>(triangles.size()); ++t)
    sum += areaNormal(t).norm();
  return sum / 2.0;
}

double solidAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = a.dot(b.cross(c));
  const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(numerator, denominator);
}

double windingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double sum = 0.0;
  for (const auto& f : mesh.triangles)
    sum += solidAngle(mesh.vertices[f[0]] - p, mesh.vertices[f[1]] - p, mesh.vertices[f[2]] - p);
  return sum / (4.0 * std::numbers::pi);
}

} // namespace accrete::core
