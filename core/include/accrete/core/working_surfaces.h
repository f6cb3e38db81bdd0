#pragma once

#include "accrete/core/growing_field.h"
#include "accrete/core/mesh.h"
#include "accrete/core/progress.h"
#include "accrete/core/voxel_grid.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace accrete::core {

enum class ContourMethod {
  DualContouring,     // Ju et al. 2002: one QEF vertex per cell and sheet, quads across edges
  MarchingTetrahedra, // six tetrahedra per cell, linear crossings: no ambiguous cases
};
std::optional<ContourMethod> parseContourMethod(const std::string& name); // "dual", "tetra"
std::string toString(ContourMethod method);

// How a layer height in millimetres becomes a step of G between isovalues.
enum class LayerCalibration {
  Measured, // from the mean gradient of G itself (fieldRate)
  Paper,    // one step of G is 1.25 w, the calibration of §6.2.1
};
std::optional<LayerCalibration>
parseLayerCalibration(const std::string& name); // "measured", "paper"
std::string toString(LayerCalibration calibration);

struct SurfaceOptions {
  // Spacing of the working surfaces along the growth, mm; negative: 1.25 w, which is the
  // nozzle diameter at w = 0.8 d (§6.2.1).
  double layerHeight = -1.0;
  LayerCalibration calibration = LayerCalibration::Measured;
  ContourMethod method = ContourMethod::DualContouring;
  // The largest difference of G between neighbouring samples that a working surface crosses,
  // in ordinary steps of G between face neighbours (FieldRate::perVoxel). The governed growth
  // advances sheet by sheet, so a voxel can sit next to one printed tens of layers earlier;
  // every isosurface in between then passes through the same gap, where none of those layers
  // has material. Such gaps are left out, and there a layer ends inside the model. 3 keeps the
  // ordinary steps (1 face, ~1.4 edge) and their ripples.
  double maxJump = 3.0;
  // Bounded spacing: no point of a working surface farther than this (mm) from the surfaces
  // before it or the plate. The isovalues then follow how fast G climbs where it climbs
  // slowest, as a planar slicer's variable layer height does. Negative: 1.25 x layerHeight; 0:
  // one isovalue step everywhere.
  double maxLayerHeight = -1.0;
  // No step cut so far that the thin parts of a layer (its 5th percentile of thickness) are
  // thinner than this (mm): a nozzle lays no thinner bead. Negative: 0.1 x layerHeight; 0: none.
  double minLayerHeight = -1.0;
  // Keep the layers' parts over the skin voxels that hold the part up (loadBearingSkin), as
  // support outside the model.
  bool bearingSkin = true;
  // Where a layer still lies farther than maxLayerHeight from what is printed before it (G
  // jumps there, or climbs many times slower than where the step was cut for), partial layers
  // bridge the gap: its far part moved towards the material under it in even steps.
  bool gapFillers = true;
  int histogramBins = 24;
};

// One curved layer S_i (§4.5): the isosurface S*_i of G trimmed by the model, its boundary on
// the model's surface (Fig. 7). Triangles face the direction in which G grows.
struct WorkingSurface {
  int32_t index = 0;             // i, from 1
  double isovalue = 0.0;         // g_i
  double previousIsovalue = 0.0; // g_(i-1); the platform's G (1/2) below the first
  TriangleMesh mesh;
  std::vector<int32_t> region; // per triangle: its connected region (patch), from 0
  int32_t regions = 0;
  // Per triangle, 1 where it lies over support voxels outside the model (a region is all
  // support or none); empty when the layer has no support.
  std::vector<uint8_t> support;
  bool isSupport(int32_t triangle) const {
    return !support.empty() && support[size_t(triangle)] != 0;
  }
  double area = 0.0; // mm^2
  // A partial layer bridging the gap under the layer after it (SurfaceOptions::gapFillers): its
  // isovalues are that layer's previous one.
  bool gapFiller = false;
};

// The distances from each layer to the one below (Fig. 15), sampled over the layers' area.
struct LayerThickness {
  int64_t samples = 0;
  double mean = 0.0, stddev = 0.0, p05 = 0.0, p95 = 0.0; // mm
  double ratio = 0.0;                                    // mean / w; the paper finds about 1.25
  double nominal = 0.0, maxAllowed = 0.0; // the layer height asked for and its bound, mm
  double beyondMax = 0.0;                 // fraction of the samples farther than maxAllowed
  double histogramMin = 0.0, binWidth = 0.0;
  std::vector<int64_t> histogram;
};

// How fast G climbs through the model. §6.2.1 finds one step of the greedy growth about 1.25 w
// thick; the governed growth (§4.4) advances by sheets of the peeling field, which are thinner
// than a voxel, and its G climbs faster. Measured where G is regular: at voxels whose six face
// neighbours are grown and differ from it by at most maxJump ordinary steps.
struct FieldRate {
  double perMm = 0.0;    // mean length of the gradient of G (central differences), 1/mm
  double perVoxel = 1.0; // median difference of G across a voxel along its gradient
  int64_t samples = 0;   // voxels measured
};
FieldRate measureFieldRate(const VoxelGrid& grid, const GrowingField& growing,
                           double maxJump = 3.0);

// How smoothly the layers turn where two of their triangles share an edge: a nozzle rides a
// working surface, and where neighbours turn by more than 120 degrees the surface folds back
// over itself.
struct SurfaceFairness {
  int64_t interiorEdges = 0;                       // edges of two triangles of the same layer
  double p50Deg = 0.0, p90Deg = 0.0, p99Deg = 0.0; // the change of normal across them
  int64_t over30 = 0, folded = 0, over150 = 0;     // edges turning more than 30, 120, 150 deg
  int64_t degenerate = 0;                          // triangles of (almost) no area: under 1e-6 w^2
  int64_t regions = 0;                             // regions checked for self-intersection
  int64_t selfIntersecting = 0; // regions crossing themselves (cgal::selfIntersectingRegions)
  // Where (layer, point), in layer order, at most 100 of each: the folded edges' midpoints,
  // a triangle of each self-intersecting region, the degenerate triangles.
  std::vector<std::pair<int32_t, Eigen::Vector3d>> foldedAt, selfIntersectingAt, degenerateAt;
};
// The turn across each interior edge of every layer, and each region's self-intersection test
// (one region per surface when a layer has no region labels). `crossing`: per layer, one flag
// per region as already tested (computeWorkingSurfaces tests them while mending); null: they
// are tested here.
SurfaceFairness measureFairness(const std::vector<WorkingSurface>& layers, double voxelWidth,
                                const std::vector<std::vector<uint8_t>>* crossing = nullptr);

struct WorkingSurfaces {
  std::vector<WorkingSurface> layers; // only the non-empty ones, in order
  LayerCalibration calibration = LayerCalibration::Measured;
  FieldRate rate;            // of the growing field contoured
  double layerHeight = 0.0;  // the nominal spacing, mm
  double isovalueStep = 1.0; // nominal delta g between consecutive isovalues
  // Bounded spacing (SurfaceOptions::maxLayerHeight): the layers whose step was cut below the
  // nominal one, and the surface vertices left beyond the bound (where G itself jumps, next to
  // missed voxels and the gaps the growth leaves, or where the least layer height held the cut
  // back), with a few of them.
  double maxLayerHeight = 0.0; // mm; 0: not bounded
  double minLayerHeight = 0.0; // mm
  int32_t layersThinned = 0;
  int32_t layersAtMinimum = 0; // of those, the ones the least layer height held back
  int64_t unboundedVertices = 0;
  std::vector<Eigen::Vector3d> unboundedAt; // at most 100
  // Partial layers bridging what is still beyond the bound (the far part of a layer moved
  // towards the nearest earlier material), and their area.
  int32_t gapFillers = 0;
  double gapFillerArea = 0.0; // mm^2
  int64_t triangles = 0;
  int64_t regions = 0;
  int64_t untrimmedTriangles = 0; // of the isosurfaces S*_i before trimming
  int64_t slivers = 0;    // triangles of (almost) no area the trimming left, mended or dropped
  int64_t creasesCut = 0; // edges the surfaces turned over by more than 120 deg, cut apart
  int64_t crossingsRemoved = 0;  // triangles dropped where a region passed through itself
  int64_t trimFallbacks = 0;     // layers corefinement failed on, trimmed by the inside test
  double supportArea = 0.0;      // of the layers' parts over support voxels, mm^2
  int64_t bearingSkinVoxels = 0; // skin voxels that hold the part up, kept as support
  LayerThickness thickness;
  SurfaceFairness fairness;
  double secondsSpacing = 0.0; // choosing the isovalues (their contours included)
  // Contouring the isovalues (with bounded spacing: only cleaning the spacing's contours up),
  // each part once: the stage's parts add up to its total.
  double secondsContour = 0.0, secondsTrim = 0.0, secondsThickness = 0.0, secondsTotal = 0.0;
  double secondsMend = 0.0;     // slivers, creases and regions, after trimming
  double secondsFillers = 0.0;  // the gap fillers
  double secondsFairness = 0.0; // measureFairness
};

// The skin voxels that hold the part up. The voxelization is conservative (§4.1), so a voxel
// whose centre lies outside the model holds a sliver of it at most; the growth may still build
// on it, and trimmed by the model its layers keep next to nothing (slivers of 0.1 mm^2 on the
// hook, where a wall grows sideways off a skin column). A voxel with its centre inside the
// model whose every earlier neighbour (AM-stable, smaller G) is such a skin voxel would be laid
// on nothing: those neighbours are kept whole, and so on down through the skin voxels they
// rest on in turn, as far as the first that has a neighbour inside the model earlier than it.
// In increasing voxel order.
std::vector<int32_t> loadBearingSkin(const VoxelGrid& grid, const GrowingField& growing);

// The isovalue of working surface i: the middle of layer i, where G counts the layers from 1
// at the first voxels' centres (eq. 2 counts from the platform, half a layer lower):
// g_i = 1/2 + (i - 1/2) delta g, with delta g = layerHeight x FieldRate::perMm when measured,
// layerHeight / (1.25 w) by the paper's calibration.
double isovalueOf(int32_t i, double step);

// The growing field on the cells of a grid padded by three cells around (one below the
// platform, where G = 0), extended three cells past the voxels so that every isosurface leaves
// the model and can be trimmed; NaN where undefined (missed voxels and far from the model).
// Samples sit at cell centres. G steps by whole layers from voxel to voxel, so its isosurfaces
// would be terraces wherever the front is tilted; the values contoured are G relaxed within
// each sample's layer (relaxWithinLayers), and G as grown is kept for the gaps between layers.
struct SampledField {
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(); // centre of sample (0, 0, 0)
  double width = 0.0;
  std::vector<float> values; // contoured: G relaxed within its layers
  std::vector<float> layers; // G as grown (and extended), whole steps inside the model

  size_t index(const Eigen::Vector3i& s) const {
    return size_t(s.x()) + size_t(dims.x()) * (size_t(s.y()) + size_t(dims.y()) * size_t(s.z()));
  }
  float at(const Eigen::Vector3i& s) const { return values[index(s)]; }
  float layerAt(const Eigen::Vector3i& s) const { return layers[index(s)]; }
  // Trilinear interpolation; NaN next to an undefined sample.
  double interpolate(const Eigen::Vector3d& p) const;
};
// relaxIterations: sweeps of relaxWithinLayers (0: the values are G as grown).
inline constexpr int kRelaxIterations = 60;
SampledField sampleGrowingField(const VoxelGrid& grid, const GrowingField& growing,
                                int relaxIterations = kRelaxIterations);

// The smoothest field within half a layer of G at every sample (§4.5's surfaces without the
// voxel steps): projected successive over-relaxation of the discrete Laplacian, each sample
// kept within `band` of its layer. Where G is linear it stays (flat layers stay flat and a
// tilted planar front gives a tilted plane); a terrace becomes the slope it stands for. The
// plate's row stays 0. Red-black sweeps: the same result on any number of threads.
void relaxWithinLayers(SampledField& field, int iterations, float band = 0.475f);

// Contours and trims every layer, then measures the layers' thickness. The model is the solid
// the grid voxelizes (H), in the same coordinates.
WorkingSurfaces computeWorkingSurfaces(const VoxelGrid& grid, const GrowingField& growing,
                                       const TriangleMesh& model,
                                       const SurfaceOptions& options = {},
                                       Progress* progress = nullptr);

// The boundary of each layer (the edges of one face of its mesh): where the layer meets the
// part's surface, or a hole. A bead beside it has no room past it.
struct BoundaryEdge {
  int32_t layer = 0; // WorkingSurface::index
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
};
std::vector<BoundaryEdge> boundaryEdges(const std::vector<WorkingSurface>& layers);

// Whether two surfaces intersect or touch (CGAL's PMP::do_intersect).
bool surfacesIntersect(const TriangleMesh& a, const TriangleMesh& b);

// Gives each fan of triangles around a vertex its own copy of the vertex (a manifold surface at
// its vertices as well as its edges).
// `cut` (edges as (least, greatest) vertex pairs, sorted): edges the fans do not join across.
void splitPinchedVertices(TriangleMesh& mesh,
                          const std::vector<std::pair<int32_t, int32_t>>* cut = nullptr);

// Cuts a surface along its creases, the interior edges across which it turns by more than
// maxTurnDeg: where the field wraps a sheet one voxel thin (a layer's tongue between later
// ones) its isosurface folds around the tongue's edge, and no nozzle rides over that fold; cut,
// each side is a surface of its own, ending there. A crease inside the surface at both ends (a
// folded flap) loses its smaller triangle. `flags` follows the triangles. Returns the creases.
int64_t cutAtCreases(TriangleMesh& mesh, std::vector<uint8_t>& flags, double maxTurnDeg = 120.0);

// Drops the triangles of each region (labelled as the layers' regions are) that cross the region
// elsewhere than at the corners they share: where the field wraps a sheet around a voxel's
// corner, a fan can stay crumpled after its creases are cut. The hole left is a few triangles
// wide. Dropping can pinch the surface, which is split apart again; three rounds at most.
// `flags` follows the triangles.
struct CrossingRemoval {
  int64_t removed = 0;           // triangles dropped
  std::vector<int32_t> region;   // per triangle of the surface returned, its region
  int32_t regions = 0;           // in it
  std::vector<uint8_t> crossing; // per region: still crossing itself (three rounds too few)
};
CrossingRemoval removeCrossings(TriangleMesh& mesh, std::vector<uint8_t>& flags);

// The isosurface of `field` at `isovalue`, untrimmed (exposed for tests and comparisons).
TriangleMesh contourIsosurface(const SampledField& field, double isovalue, ContourMethod method,
                               double maxJump = 3.0);

} // namespace accrete::core
