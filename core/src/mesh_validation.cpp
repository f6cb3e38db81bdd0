#include "accrete/core/mesh_validation.h"

#include "accrete/core/errors.h"

#include "trim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

namespace accrete::core {

namespace {

struct HalfEdge {
  int32_t lo, hi; // vertex ids, lo < hi
  int32_t triangle;
  bool forward; // the triangle runs lo -> hi
};

// Half-edges sorted so that the two (or more) uses of each edge are adjacent.
std::vector<HalfEdge> sortedHalfEdges(const TriangleMesh& mesh) {
  std::vector<HalfEdge> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (int32_t t = 0; t < static_cast<int32_t>(mesh.triangles.size()); ++t) {
    const auto& f = mesh.triangles[t];
    for (int c = 0; c < 3; ++c) {
      const int32_t a = f[c], b = f[(c + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), t, a < b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.lo, x.hi, x.triangle) < std::tie(y.lo, y.hi, y.triangle);
  });
  return edges;
}

struct UnionFind {
  std::vector<int32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t find(int32_t x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int32_t a, int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b)
      parent[std::max(a, b)] = std::min(a, b);
  }
};

struct Diagnosis {
  MeshCheck check;
  std::vector<int32_t> component; // per triangle, 0..components-1 in order of first triangle
};

Diagnosis diagnose(const TriangleMesh& mesh) {
  Diagnosis d;
  for (const Eigen::Vector3d& v : mesh.vertices)
    if (!v.allFinite())
      ++d.check.nonFiniteVertices;
  if (d.check.nonFiniteVertices > 0)
    return d;

  const std::vector<HalfEdge> edges = sortedHalfEdges(mesh);
  UnionFind sets(mesh.triangles.size());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi)
      ++j;
    const size_t uses = j - i;
    if (uses == 1)
      ++d.check.boundaryEdges;
    else if (uses > 2)
      ++d.check.nonManifoldEdges;
    else if (edges[i].forward == edges[i + 1].forward)
      ++d.check.misorientedEdges;
    for (size_t k = i + 1; k < j; ++k)
      sets.unite(edges[i].triangle, edges[k].triangle);
    i = j;
  }

  d.component.assign(mesh.triangles.size(), -1);
  std::vector<int32_t> label(mesh.triangles.size(), -1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int32_t root = sets.find(static_cast<int32_t>(t));
    if (label[root] < 0)
      label[root] = static_cast<int32_t>(d.check.components++);
    d.component[t] = label[root];
  }
  d.check.volume = mesh.signedVolume();
  return d;
}

std::string count(int64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

} // namespace

MeshCheck checkMesh(const TriangleMesh& mesh) {
  return diagnose(mesh).check;
}

OrientResult validateSolid(TriangleMesh& mesh, const std::string& file) {
  const Diagnosis d = diagnose(mesh);
  const MeshCheck& c = d.check;
  if (c.nonFiniteVertices > 0)
    throw RepairableError("mesh has non-finite coordinates (" +
                              count(c.nonFiniteVertices, "vertex", "vertices") + ")",
                          file);
  if (!c.closed())
    throw RepairableError("mesh is not closed (" +
                              count(c.boundaryEdges, "boundary edge", "boundary edges") + ")",
                          file);
  if (!c.edgeManifold())
    throw RepairableError("mesh is not edge-manifold (" +
                              count(c.nonManifoldEdges, "edge", "edges") +
                              " shared by more than two triangles)",
                          file);
  if (!c.consistentlyOriented())
    throw RepairableError("mesh is not consistently oriented (" +
                              count(c.misorientedEdges, "edge", "edges") +
                              " used twice in the same direction)",
                          file);

  const Eigen::AlignedBox3d box = mesh.bounds();
  const double diagonal = box.diagonal().norm();
  if (!std::isfinite(c.volume) || !std::isfinite(diagonal))
    throw Error("mesh coordinates are too large", file);
  // Signed volume of each shell, taken about the common centre.
  const Eigen::Vector3d o = box.center();
  std::vector<double> shellVolume(c.components, 0.0);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& f = mesh.triangles[t];
    shellVolume[d.component[t]] +=
        (mesh.vertices[f[0]] - o).dot((mesh.vertices[f[1]] - o).cross(mesh.vertices[f[2]] - o)) /
        6.0;
  }

  // A negative shell is a cavity when the other shells wind around it, inside out otherwise.
  std::vector<bool> flip(c.components, false);
  for (int64_t s = 0; s < c.components; ++s) {
    if (shellVolume[s] >= 0.0)
      continue;
    size_t probe = 0;
    while (d.component[probe] != s)
      ++probe;
    const auto& pf = mesh.triangles[probe];
    const Eigen::Vector3d p =
        (mesh.vertices[pf[0]] + mesh.vertices[pf[1]] + mesh.vertices[pf[2]]) / 3.0;
    double winding = 0.0;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      if (d.component[t] == s)
        continue;
      const auto& f = mesh.triangles[t];
      winding +=
          solidAngle(mesh.vertices[f[0]] - p, mesh.vertices[f[1]] - p, mesh.vertices[f[2]] - p);
    }
    flip[s] = std::abs(winding / (4.0 * std::numbers::pi)) < 0.5;
  }

  OrientResult result;
  result.components = c.components;
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    if (flip[d.component[t]])
      std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
  for (int64_t s = 0; s < c.components; ++s)
    if (flip[s])
      ++result.flippedComponents;
  result.volume = mesh.signedVolume();

  // Zero volume: a flat, doubly covered sheet passes every topological test above.
  if (!(std::abs(result.volume) > 1e-9 * diagonal * diagonal * diagonal))
    throw Error("mesh has zero volume", file);
  if (result.volume < 0.0)
    throw Error("mesh encloses negative volume (cavities larger than the solid around them)", file);
  // Two shells overlapping, or one folded through itself: what is inside is not defined, and the
  // working surfaces cannot be trimmed by it.
  if (const auto crossing = cgal::selfIntersections(mesh); !crossing.empty()) {
    std::vector<int32_t> triangles;
    for (const auto& [a, b] : crossing) {
      triangles.push_back(a);
      triangles.push_back(b);
    }
    std::sort(triangles.begin(), triangles.end());
    const int64_t n = std::unique(triangles.begin(), triangles.end()) - triangles.begin();
    const auto& [a, b] = crossing.front();
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    for (int32_t t : {a, b})
      for (int32_t v : mesh.triangles[size_t(t)])
        at += mesh.vertices[size_t(v)] / 6.0;
    char where[96];
    std::snprintf(where, sizeof where, "(%.4g, %.4g, %.4g)", at.x(), at.y(), at.z());
    throw RepairableError("mesh intersects itself (" +
                              count(n, "triangle crosses", "triangles cross") +
                              " another; the first pair, triangles " + std::to_string(a) + " and " +
                              std::to_string(b) + ", near " + where + " in the file's units)",
                          file);
  }
  return result;
}

} // namespace accrete::core
