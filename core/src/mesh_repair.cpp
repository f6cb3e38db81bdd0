#include "accrete/core/mesh_repair.h"

#include "accrete/core/child_process.h"
#include "accrete/core/mesh_validation.h"

#include "repair.h"
#include "trim.h"

#include <type_traits>
#include <utility>
#include <vector>

namespace accrete::core {

namespace {

void add(std::string& out, int64_t n, const char* one, const char* many) {
  if (n <= 0)
    return;
  if (!out.empty())
    out += ", ";
  out += std::to_string(n) + " " + (n == 1 ? one : many);
}

} // namespace

std::string MeshRepair::summary() const {
  std::string s;
  add(s, nonFiniteFaces, "face over a non-finite vertex dropped",
      "faces over non-finite vertices dropped");
  add(s, mergedVertices, "duplicate vertex merged", "duplicate vertices merged");
  add(s, duplicateFaces, "duplicate face removed", "duplicate faces removed");
  add(s, degenerateFaces, "degenerate face removed", "degenerate faces removed");
  add(s, splitVertices, "non-manifold vertex split", "non-manifold vertices split");
  add(s, turnedFaces, "face turned to agree with its neighbours",
      "faces turned to agree with their neighbours");
  add(s, looseFaces, "face of a loose open piece removed", "faces of loose open pieces removed");
  if (holesFilled > 0)
    add(s, holesFilled, ("hole filled (" + std::to_string(holeFaces) + " faces)").c_str(),
        ("holes filled (" + std::to_string(holeFaces) + " faces)").c_str());
  add(s, shellsUnited, "overlapping shell united", "overlapping shells united");
  add(s, foldsRemoved, "shell crossing itself mended", "shells crossing themselves mended");
  if (holesLeft > 0)
    add(s, holesLeft,
        ("hole left open (up to " + std::to_string(largestHoleLeft) + " edges)").c_str(),
        ("holes left open (up to " + std::to_string(largestHoleLeft) + " edges)").c_str());
  if (selfIntersectionsLeft) {
    if (!s.empty())
      s += ", ";
    s += "self-intersections left";
  }
  return s.empty() ? "nothing to repair" : s;
}

namespace {

struct Repaired {
  TriangleMesh mesh;
  MeshRepair report;
};

using Crossings = std::vector<std::pair<int32_t, int32_t>>;

// The CGAL steps of repairMesh, on a mesh that needs them. `crossings`: the mesh's own where
// its topology is valid (found already); otherwise found here, after repairSurface.
Repaired repairHere(const TriangleMesh& mesh, bool topologyValid, Crossings crossings,
                    const RepairOptions& options) {
  Repaired out;
  MeshRepair& r = out.report;
  TriangleMesh repaired = mesh;
  if (!topologyValid) {
    cgal::SurfaceRepair s;
    repaired = cgal::repairSurface(mesh, options.maxHoleEdges, s);
    r.nonFiniteFaces = s.nonFiniteFaces;
    r.mergedVertices = s.mergedVertices;
    r.duplicateFaces = s.duplicateFaces;
    r.degenerateFaces = s.degenerateFaces;
    r.splitVertices = s.splitVertices;
    r.turnedFaces = s.turnedFaces;
    r.looseFaces = s.looseFaces;
    r.holesFilled = s.holesFilled;
    r.holeFaces = s.holeFaces;
    r.holesLeft = s.holesLeft;
    r.largestHoleLeft = s.largestHoleLeft;
    // Crossings are found on a closed, manifold surface only; validateSolid names what is left.
    const MeshCheck after = checkMesh(repaired);
    if (after.closed() && after.edgeManifold() && after.consistentlyOriented())
      crossings = cgal::selfIntersections(repaired);
  }
  if (!crossings.empty()) {
    cgal::IntersectionRepair x;
    repaired = cgal::removeSelfIntersections(repaired, crossings, x);
    r.shellsUnited = x.shellsUnited;
    r.foldsRemoved = x.foldsRemoved;
    r.selfIntersectionsLeft = !x.clean;
  }
  out.mesh = std::move(repaired);
  return out;
}

} // namespace

MeshRepair repairMesh(TriangleMesh& mesh, const RepairOptions& options, Progress* progress) {
  const MeshCheck check = checkMesh(mesh);
  const bool topologyValid = check.nonFiniteVertices == 0 && check.closed() &&
                             check.edgeManifold() && check.consistentlyOriented();
  // A valid solid is left as it is, byte for byte.
  const Crossings crossings = topologyValid ? cgal::selfIntersections(mesh) : Crossings{};
  if (topologyValid && crossings.empty()) {
    MeshRepair r;
    r.requested = true;
    return r;
  }
  // CGAL's repair of a damaged mesh can crash where its preconditions are not met (corefinement
  // of shells that a fold's removal left degenerate, found by fuzzing): it runs in a child.
  static_assert(std::is_trivially_copyable_v<MeshRepair>);
  Repaired repaired = computeInChild<Repaired>(
      [&] { return repairHere(mesh, topologyValid, crossings, options); },
      [](const Repaired& out, ChildPipe& pipe) {
        return pipe.write(&out.report, sizeof out.report) && pipe.writeVector(out.mesh.vertices) &&
               pipe.writeVector(out.mesh.triangles);
      },
      [](ChildPipe& pipe, Repaired& out) {
        return pipe.read(&out.report, sizeof out.report) && pipe.readVector(out.mesh.vertices) &&
               pipe.readVector(out.mesh.triangles);
      },
      "CGAL", "repairing it", {}, progress);
  repaired.report.requested = true;
  repaired.report.needed = true;
  mesh = std::move(repaired.mesh);
  return repaired.report;
}

} // namespace accrete::core
