#include "accrete/core/mesh_repair.h"

#include "accrete/core/mesh_validation.h"

#include "repair.h"
#include "trim.h"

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

MeshRepair repairMesh(TriangleMesh& mesh, const RepairOptions& options) {
  MeshRepair r;
  r.requested = true;
  const MeshCheck check = checkMesh(mesh);
  const bool topologyValid = check.nonFiniteVertices == 0 && check.closed() &&
                             check.edgeManifold() && check.consistentlyOriented();
  // A valid solid is left as it is, byte for byte.
  if (topologyValid && cgal::selfIntersections(mesh).empty())
    return r;
  r.needed = true;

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
  }
  // Crossings are found on a closed, manifold surface only; validateSolid names what is left.
  const MeshCheck after = checkMesh(repaired);
  if (after.closed() && after.edgeManifold() && after.consistentlyOriented() &&
      !cgal::selfIntersections(repaired).empty()) {
    cgal::IntersectionRepair x;
    repaired = cgal::removeSelfIntersections(repaired, x);
    r.shellsUnited = x.shellsUnited;
    r.foldsRemoved = x.foldsRemoved;
    r.selfIntersectionsLeft = !x.clean;
  }
  mesh = std::move(repaired);
  return r;
}

} // namespace accrete::core
