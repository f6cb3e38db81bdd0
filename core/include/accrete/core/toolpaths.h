#pragma once

#include "accrete/core/cell_model.h"
#include "accrete/core/growing_field.h"
#include "accrete/core/mesh.h"
#include "accrete/core/progress.h"
#include "accrete/core/voxel_grid.h"
#include "accrete/core/working_surfaces.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace accrete::core {

enum class GeodesicMethod {
  Exact, // CGAL's Surface_mesh_shortest_path
  Heat,  // CGAL's heat method: faster, approximate (its error is measured by the tests)
};
std::optional<GeodesicMethod> parseGeodesicMethod(const std::string& name); // "exact", "heat"
std::string toString(GeodesicMethod method);

// The print head checked against the material already printed (§5.2): a cone around the
// nozzle axis from the tip, and the heater block above it (a cylinder around the axis, which
// holds the block in any rotation about the axis).
struct NozzleModel {
  double coneHalfAngleDeg = 30.0; // half the cone's opening angle
  double coneLength = 8.0;        // mm from the tip to the block
  double blockWidth = 20.0;       // mm across (the block's larger side)
  double blockHeight = 12.0;      // mm along the axis
  // The carriage above the block, held as a cylinder of the block's radius: what of it can come
  // near the part or the cell (mm along the axis).
  double carriageLength = 100.0;
  // Material nearer than this to the tip (along the axis) is where the bead goes, not a
  // collision; negative: one path width.
  double clearance = -1.0;
};

struct ToolpathOptions {
  double pathWidth = -1.0;    // mm between neighbouring passes; negative: the nozzle diameter
  double sampleSpacing = 1.0; // mm between samples after resampling
  // How far (mm) a chord between two samples may miss the path it replaces; the path's corners
  // beyond that are kept as samples too. Negative: a tenth of the path width; 0: samples every
  // sampleSpacing only.
  double cornerTolerance = -1.0;
  // Holes in a region shorter around than this (mm) are bridged by the passes; negative: 2 pi
  // path widths (a hole about two widths across); 0: every hole is boundary.
  double bridgeHolesBelow = -1.0;
  // Passes through the bare spots that the spirals and the medial-axis gap fills leave.
  bool fillBareSpots = true;
  GeodesicMethod geodesic = GeodesicMethod::Exact;
  double maxOrientationStepDeg = 10.0; // §5.2: filtered above, then subdivided at crests
  // The most the printing direction may turn from +z: the 5-axis table's tilt travel. Beyond
  // it, the least tilt back that still frees the head is taken where there is one.
  double maxTiltDeg = 120.0;
  NozzleModel nozzle;
};

// What a pass is for: its role in toolpaths.csv and its colour in the views.
enum class PassKind : uint8_t {
  Spiral,   // a connected spiral over a region (§5.1)
  Sliver,   // a pass along a region too thin for a contour
  GapFill,  // a pass along the medial axis where the spirals leave it bare (§6.2.3's gaps)
  BareSpot, // a pass through a bare spot the spirals and gap fills leave
  Support,  // a pass over support material (a region of support voxels)
};
const char* roleName(PassKind kind); // spiral, sliver, gap_fill, bare_spot, support
std::optional<PassKind> parseRole(const std::string& name);

// One continuous extrusion over one region of one working surface.
struct Toolpath {
  int32_t layer = 0;  // WorkingSurface::index
  int32_t region = 0; // WorkingSurface::region of the surface it covers
  int32_t path = 0;   // its order among the layer's paths, from 0
  PassKind kind = PassKind::Spiral;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> directions; // unit printing orientation t_q at each point
  // Bead width at each point as a fraction of the path width: 1 on spirals, less where a
  // gap-fill pass fills a gap narrower than a bead (the extrusion follows it).
  std::vector<double> flow;
  // The layer's local thickness at each point, mm: its distance down to the material below it
  // (the tops of the earlier layers' beads, or the plate), which the bead is to fill.
  std::vector<double> thickness;
  double length() const;
  // What is laid along the segment that ends at point i, in mm of nominal bead (a cross-section
  // of path width x `layerHeight`): its length x flow x the segment's mean thickness over
  // layerHeight; 0 at the first point. Without thicknesses, the nominal one.
  double extrusionInto(size_t i, double layerHeight) const;
  double extrusion(double layerHeight) const; // over the whole path
};

struct Toolpaths {
  std::vector<Toolpath> paths; // in printing order
  double pathWidth = 0.0;
  double layerHeight = 0.0; // the nominal thickness extrusion is counted in, mm
  int64_t samples = 0;
  double length = 0.0;    // extruded, mm
  double extrusion = 0.0; // mm of nominal bead (Toolpath::extrusionInto)
  // The samples' thickness (Toolpath::thickness) over the extruded ones.
  struct Thickness {
    double p05 = 0.0, p50 = 0.0, p95 = 0.0, max = 0.0; // mm
    double flowRatio = 0.0; // extrusion over length: the mean bead against the nominal one
  };
  Thickness thickness;
  int64_t jumps = 0;       // moves between paths, extrusion off
  double jumpLength = 0.0; // mm
  double coverage = 0.0;   // fraction of the layers' area within half a path width (+2 %) of a path
  int64_t coverageSamples = 0;
  double maxOrientationStepDeg = 0.0;     // between consecutive samples of a path
  int64_t filtered = 0;                   // samples the low-pass filter moved
  int64_t subdivided = 0;                 // samples added at crests
  int64_t gougingCorrected = 0;           // orientations tilted off the printed material
  int64_t gougingViolations = 0;          // samples whose head still meets it
  std::vector<Eigen::Vector3d> gougingAt; // where (at most 100)
  int64_t cellCorrected = 0;              // orientations tilted to keep the head off the cell
  // Orientations tilted off the beads as laid (the verification's model).
  int64_t beadsCorrected = 0;
  // Samples added along a move whose head would meet a bead or the cell between two clear
  // samples (checked at most 0.5 mm and 2 degrees apart).
  int64_t middlesAdded = 0;
  // Samples left out of the paths because every direction tried still puts the head into the
  // plate or the adapter (each path is split there), with a sample left alone between them.
  int64_t cellContacts = 0;
  int64_t beyondTilt = 0; // samples whose direction is still beyond maxTiltDeg from +z
  std::vector<Eigen::Vector3d> cellContactsAt; // where (at most 100)
  // Samples left out so because every direction tried still puts the head into a bead laid
  // before them (at a spot where the head turns with beads laid close round it).
  int64_t beadContacts = 0;
  std::vector<Eigen::Vector3d> beadContactsAt; // where (at most 100)
  struct GeodesicError {
    int64_t regions = 0, vertices = 0; // where the exact field was computed for comparison
    int64_t fallbacks = 0;             // regions the heat method failed on (given exact ones)
    double max = 0.0, mean = 0.0;      // |heat - exact|, mm
  };
  GeodesicError heatError;        // with GeodesicMethod::Heat only
  int64_t regionsWithoutPath = 0; // regions too small to hold a pass
  double areaWithoutPath = 0.0;   // their area, mm^2
  int64_t sliversLeftOut = 0;     // sliver passes whose head would gouge, left out
  int64_t gapFillPaths = 0;       // gap-fill passes printed
  double gapFillLength = 0.0;     // their length, mm
  int64_t gapFillLeftOut = 0;     // gap-fill passes whose head would gouge, left out
  int64_t bareSpotPaths = 0;      // of the gap fills found, those through bare spots
  int64_t holesBridged = 0;       // small holes the passes go across (bridgeSmallHoles)
  // Passes over support (the layers' regions over support voxels), their length, and the share
  // of the support regions' area they cover (as `coverage`).
  int64_t supportPaths = 0;
  double supportLength = 0.0;
  double supportArea = 0.0;
  double supportCoverage = 1.0;
  double secondsGeodesic = 0.0, secondsSpiral = 0.0, secondsOrient = 0.0, secondsThickness = 0.0,
         secondsBeadCheck = 0.0, secondsTotal = 0.0;
};

// §5.1-5.2: every region of every working surface covered by connected spirals, resampled,
// oriented away from the earlier layers (the platform's normal on the first) among the
// directions that keep the head off the material printed before it (voxels of G below the
// layer's isovalue) and off the cell (the plate and its adapter), filtered and subdivided at
// crests.
Toolpaths computeToolpaths(const WorkingSurfaces& surfaces, const VoxelGrid& grid,
                           const GrowingField& growing, const CellModel& cell,
                           const ToolpathOptions& options = {}, Progress* progress = nullptr);

// The pieces, exposed for tests and benchmarks.

// Geodesic distance from each vertex of `surface` to its boundary (sources every quarter of
// `spacing` along it). With the heat method, *fellBack tells where its factorization failed
// and the exact distances were taken instead.
std::vector<double> distancesFromBoundary(const TriangleMesh& surface, double spacing,
                                          GeodesicMethod method, bool* fellBack = nullptr);

// Closed (and, where the field ends, open) polylines where the piecewise-linear `field` on
// `surface` equals `level`, oriented with the larger values on their left seen from the
// triangles' front.
struct Contour {
  std::vector<Eigen::Vector3d> points;
  bool closed = true;
  double length() const;
};
std::vector<Contour> isoContours(const TriangleMesh& surface, const std::vector<double>& field,
                                 double level);

// Connected spirals (§5.1, after Zhao et al. 2016) covering one region: its iso-contours of the
// distance from its boundary every `width`, the first at width / 2, joined into one path per
// connected part. Each contour is entered from the one around it and left next to where it was
// entered, in the opposite direction to its neighbours, so that the path goes in and comes
// back out beside itself and ends next to where it started. `start` picks the entry (the point
// nearest to it).
std::vector<std::vector<Eigen::Vector3d>> connectedSpirals(const TriangleMesh& region,
                                                           const std::vector<double>& distance,
                                                           double width,
                                                           const Eigen::Vector3d& start);

// Passes along the medial axis of `region` where it lies farther than half a path width from
// `passes` (§6.2.3's gaps: ridges of the distance field between the last contours, necks,
// sharp corners and tapered ends), with the bead width each needs (flow, a fraction of the
// width). `distance` is distancesFromBoundary's field on `region`.
struct GapPass {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> flow;
  bool bareSpot = false; // from bareSpotPasses
};
std::vector<GapPass> gapFillPasses(const TriangleMesh& region, const std::vector<double>& distance,
                                   const std::vector<std::vector<Eigen::Vector3d>>& passes,
                                   double width);

// Passes through what `passes` (with their flows, per polyline and point; empty: full width)
// still leave bare on `region` (§6.2.3's gaps where a layer is ragged: notches of its boundary,
// bands between two ragged edges that the medial axis misses, pieces a splice cuts off): the
// area sampled every quarter of a width, the bare samples grouped where they are neighbours, and
// each group of half a bead's area (w^2 / 2) or more gets a pass along its longest direction
// through its middle, narrowed to its width.
std::vector<GapPass> bareSpotPasses(const TriangleMesh& region,
                                    const std::vector<std::vector<Eigen::Vector3d>>& passes,
                                    const std::vector<std::vector<double>>& flows, double width);

// Closes the holes of `mesh` shorter around than `perimeter` by a fan from their centroid (never
// its longest boundary loop, the outline); returns how many. The governed growth leaves layers
// with pinholes a triangle or two across where a sheet of G steps past the isovalue: a bead
// bridges them, and as boundary they would end every contour that passes.
int32_t bridgeSmallHoles(TriangleMesh& mesh, double perimeter);

// Points every `spacing` along the polyline (its ends kept); `values`, one per point, are
// interpolated along with them when given. With a `tolerance`, the polyline's vertices that a
// chord between two samples would miss by more than it are kept too, so that corners (a
// spiral's turns into the next contour, a contour's bends) are printed where they are.
std::vector<Eigen::Vector3d> resample(const std::vector<Eigen::Vector3d>& polyline, double spacing,
                                      std::vector<double>* values = nullptr,
                                      double tolerance = 0.0);

// The fraction of the area of `surface` within `radius` of the polylines, from about one
// sample per (radius / 2)^2 of area (at most maxSamples); `samples` receives their number.
// With `flows` (per polyline, per point), a segment reaches radius times its larger flow.
double coverage(const TriangleMesh& surface,
                const std::vector<std::vector<Eigen::Vector3d>>& polylines, double radius,
                int64_t maxSamples = 300000, int64_t* samples = nullptr,
                const std::vector<std::vector<double>>* flows = nullptr);

} // namespace accrete::core
