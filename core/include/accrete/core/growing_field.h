#pragma once

#include "accrete/core/peeling_field.h"
#include "accrete/core/platform.h"
#include "accrete/core/progress.h"
#include "accrete/core/voxel_grid.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace accrete::core {

// How the convex front advances (§4.2-4.4, Fig. 13).
enum class GrowStrategy {
  Gcfa,     // greedy convex-front advancing (§4.2)
  SpGcfa,   // with shadow prevention (§4.3)
  PgSpGcfa, // governed by the inverse peeling field, with shadow prevention (§4.4, Alg. 1)
  // SpGcfa where it prints every voxel, else PgSpGcfa. Ungoverned, the front's layers follow
  // the plate (flat on a convex part); the peel order makes every convex part nested shells
  // (its hull is its surface, peeled whole), thin and steep, that hold the part no better.
  // The ungoverned growth is given up at the first voxel it would lose.
  Auto,
};
// How shadow prevention picks the safe subset of a layer (§4.3.1, §4.3.2).
enum class ShadowScheme {
  Incremental, // voxel by voxel in Dijkstra order from a random source
  Recursive,   // split along the principal axis until the parts are shadow-free
};

std::optional<GrowStrategy> parseGrowStrategy(const std::string& name); // "gcfa", ...
std::string toString(GrowStrategy strategy);
std::optional<ShadowScheme> parseShadowScheme(const std::string& name);
std::string toString(ShadowScheme scheme);

struct GrowOptions {
  GrowStrategy strategy = GrowStrategy::Auto;
  ShadowScheme shadow = ShadowScheme::Recursive;
  // Definitions 2-3. Negative: 0.625 w, half the nozzle diameter at w = 0.8 d: a voxel whose
  // centre is less than half a bead inside the front is on it, not behind it. This tolerates
  // the staircase of voxel centres on slanted fronts (one step behind a 45° front is 0.71 w,
  // behind a (1,1,1) front 0.58 w); w/2 shadowed such steps and cost the Armadillo 8 missed
  // voxels and three times the shadow checks (see the benchmark).
  double epsilon = -1.0;
  // The threshold step of the peeling-governed growth (Alg. 1). 1 admits one more peeled sheet
  // at a time: the front never runs ahead of the peel order, which needed the fewest shadow
  // checks and missed nothing on the Armadillo and the Bunny (see the benchmark).
  int32_t deltaF = 1;
  uint64_t seed = 1; // the random sources of the incremental shadow scheme
};

// The growing field G (§3.1): the layer of every voxel in the order of accumulation.
struct GrowingField {
  GrowStrategy strategy = GrowStrategy::PgSpGcfa; // the one it was grown with (never Auto)
  // With GrowStrategy::Auto, the layers the ungoverned growth reached before it lost a voxel
  // (0: it lost none, or it was not tried).
  int32_t ungovernedLayers = 0;
  std::vector<int32_t> layer;    // G: 1 for the voxels on the platform; 0 for a missed voxel
  std::vector<uint8_t> shadowed; // 1: the front closed over it before it was printed (Def. 4)
  int32_t layers = 0;            // max G
  int64_t missed = 0;            // voxels never given a layer
  int64_t shadowedCount = 0;     // of those, the ones shadowed
  int64_t shadowChecks = 0;      // candidate sets tested for new shadows (§4.3)
  int64_t shadowHulls = 0;       // of those, the ones that needed a convex hull
  int64_t deferred = 0;          // times shadow prevention held a voxel back for later
  int64_t sacrificed = 0;        // voxels given up because no candidate could avoid them
  int64_t thresholds = 0;        // values of the peeling threshold f visited
  double secondsGrowing = 0.0;   // front hulls and candidates
  double secondsShadow = 0.0;    // shadow prevention
};

// Grows G from the platform (Alg. 1 and its simpler variants). `peeling` is required by
// PgSpGcfa and Auto and ignored otherwise. Deterministic for the same inputs, options and seed, and
// independent of the number of threads.
GrowingField computeGrowingField(const VoxelGrid& grid, const Platform& platform,
                                 const PeelingField* peeling, const GrowOptions& options = {},
                                 Progress* progress = nullptr);

// The default epsilon for a grid, see GrowOptions::epsilon.
double defaultEpsilon(const VoxelGrid& grid);

} // namespace accrete::core
