#include "accrete/core/growing_field.h"

#include "accrete/core/convex_front.h"
#include "accrete/core/errors.h"
#include "accrete/core/incremental_hull.h"
#include "accrete/core/resources.h"
#include "accrete/core/voxel_neighbors.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>

namespace accrete::core {

std::optional<GrowStrategy> parseGrowStrategy(const std::string& name) {
  if (name == "gcfa")
    return GrowStrategy::Gcfa;
  if (name == "sp-gcfa")
    return GrowStrategy::SpGcfa;
  if (name == "pg-sp-gcfa")
    return GrowStrategy::PgSpGcfa;
  if (name == "auto")
    return GrowStrategy::Auto;
  return std::nullopt;
}

std::string toString(GrowStrategy strategy) {
  switch (strategy) {
  case GrowStrategy::Gcfa:
    return "gcfa";
  case GrowStrategy::SpGcfa:
    return "sp-gcfa";
  case GrowStrategy::PgSpGcfa:
    return "pg-sp-gcfa";
  case GrowStrategy::Auto:
    return "auto";
  }
  return "pg-sp-gcfa";
}

std::optional<ShadowScheme> parseShadowScheme(const std::string& name) {
  if (name == "incremental")
    return ShadowScheme::Incremental;
  if (name == "recursive")
    return ShadowScheme::Recursive;
  return std::nullopt;
}

std::string toString(ShadowScheme scheme) {
  return scheme == ShadowScheme::Incremental ? "incremental" : "recursive";
}

double defaultEpsilon(const VoxelGrid& grid) {
  return 0.625 * grid.width;
}

namespace {

enum VoxelState : uint8_t {
  kUnprocessed = 0,
  kFrontier = 1,  // unprocessed, with a processed AM-stable neighbour
  kProcessed = 2, // given a layer
  kShadowed = 3,  // inside the front before it was processed: lost (Definition 4)
};

// The convex front C(V u T) and its voxel-centre membership, in lattice coordinates.
struct Front {
  IncrementalHull hull;
  InsideColumns inside;
};

class Grower {
public:
  Grower(const VoxelGrid& grid, const Platform& platform, const PeelingField* peeling,
         const GrowOptions& options, Progress* progress, bool stopAtLoss = false)
      : grid_(grid), frame_(grid), peeling_(peeling), options_(options), progress_(progress),
        stopAtLoss_(stopAtLoss),
        eps_(frame_.length(options.epsilon >= 0.0 ? options.epsilon : defaultEpsilon(grid))),
        // The direct tests err towards "inside" by the same hair as InsideColumns, so that
        // neither ever lets through a voxel the exact definition would call inside.
        testEps_(eps_ - 1e-6 * LatticeFrame::kCellWidth), rng_(options.seed),
        state_(size_t(grid.size()), kUnprocessed), mark_(size_t(grid.size()), 0) {
    field_.strategy = options.strategy;
    field_.layer.assign(size_t(grid.size()), 0);
    field_.shadowed.assign(size_t(grid.size()), 0);
    for (const Eigen::Vector2d& p : platform.outline)
      front_.hull.insert(frame_.toLattice({p.x(), p.y(), grid.origin.z()}));
    front_.inside = InsideColumns::build(front_.hull.polyhedron(), eps_, frame_.grid);
  }

  GrowingField run() {
    const bool governed = options_.strategy == GrowStrategy::PgSpGcfa;
    const bool preventShadows = options_.strategy != GrowStrategy::Gcfa;
    if (governed && (!peeling_ || peeling_->inverse.size() != size_t(grid_.size())))
      throw InternalError("pg-sp-gcfa needs the peeling field of the same grid");
    const int32_t step = std::max<int32_t>(1, options_.deltaF);
    const int32_t fMax = governed ? peeling_->sheets : std::numeric_limits<int32_t>::max();
    int32_t threshold = governed ? step : std::numeric_limits<int32_t>::max();
    field_.thresholds = 1;

    // Step 1: the voxels on the platform are the first layer.
    std::vector<int32_t> layer;
    for (int32_t v = 0; v < int32_t(grid_.size()) && grid_.voxels[v].z() == 0; ++v)
      layer.push_back(v);
    int32_t tau = 1;
    assign(layer, tau);
    std::optional<Front> prepared;

    while (true) {
      Stopwatch growClock;
      if (!layer.empty()) {
        // The front now includes the layer just added: C_c = C(C_prev u L_c u T).
        Front next = prepared ? std::move(*prepared) : advance(front_, layer);
        prepared.reset();
        const bool lost = shadowNewlyCovered(front_.inside, next.inside);
        front_ = std::move(next);
        if (lost && stopAtLoss_)
          break;
        for (int32_t v : layer)
          forEachStableNeighbor(grid_, v, [&](int32_t n) {
            if (state_[size_t(n)] == kUnprocessed) {
              state_[size_t(n)] = kFrontier;
              frontier_.push_back(n);
            }
          });
      }
      // Candidates: frontier voxels not inside the front (those inside are shadowed now) and,
      // when governed, under the threshold.
      std::erase_if(frontier_, [&](int32_t v) { return state_[size_t(v)] != kFrontier; });
      std::sort(frontier_.begin(), frontier_.end());
      std::vector<int32_t> candidates;
      bool aboveThreshold = false;
      for (int32_t v : frontier_) {
        if (!governed || peeling_->inverse[size_t(v)] <= threshold)
          candidates.push_back(v);
        else
          aboveThreshold = true;
      }
      field_.secondsGrowing += growClock.seconds();
      if (candidates.empty()) {
        if (governed && aboveThreshold && threshold < fMax) {
          threshold += step; // Alg. 1, line 26
          ++field_.thresholds;
          layer.clear();
          continue;
        }
        break;
      }

      if (preventShadows) {
        Stopwatch shadowClock;
        std::optional<std::vector<int32_t>> safe = preventShadowing(candidates, prepared);
        field_.secondsShadow += shadowClock.seconds();
        if (!safe && governed && aboveThreshold && threshold < fMax) {
          // Every candidate would shadow something: before giving voxels up, let the front
          // advance elsewhere by raising the threshold (a refinement of Alg. 1, line 20).
          threshold += step;
          ++field_.thresholds;
          prepared.reset();
          layer.clear();
          continue;
        }
        if (safe) {
          layer = std::move(*safe);
        } else {
          // Step 6 of §4.3.1 advances with every candidate and sacrifices what they shadow;
          // advancing with the one candidate that shadows least gives up fewer voxels.
          shadowClock = Stopwatch();
          layer = leastShadowing(candidates, prepared);
          field_.secondsShadow += shadowClock.seconds();
          if (field_.sacrificed > 0 && stopAtLoss_)
            break;
        }
      } else {
        layer = std::move(candidates);
      }
      assign(layer, ++tau);
      reportProgress(progress_, double(processed_) / double(std::max<int64_t>(1, grid_.size())));
    }

    field_.layers = tau;
    for (size_t v = 0; v < state_.size(); ++v) {
      if (state_[v] != kProcessed)
        ++field_.missed;
      if (state_[v] == kShadowed) {
        field_.shadowed[v] = 1;
        ++field_.shadowedCount;
      }
    }
    return std::move(field_);
  }

private:
  void assign(const std::vector<int32_t>& layer, int32_t tau) {
    for (int32_t v : layer) {
      state_[size_t(v)] = kProcessed;
      field_.layer[size_t(v)] = tau;
    }
    processed_ += int64_t(layer.size());
  }

  // Adds the centres of `voxels` that can be hull vertices.
  void insertVoxels(IncrementalHull& hull, const std::vector<int32_t>& voxels) const {
    for (int32_t v : hullCandidates(grid_, voxels))
      hull.insert(frame_.centre(grid_.voxels[v]));
  }

  Front advance(const Front& from, const std::vector<int32_t>& added) const {
    Front next{from.hull, {}};
    insertVoxels(next.hull, added);
    next.inside = InsideColumns::build(next.hull.polyhedron(), eps_, frame_.grid);
    return next;
  }

  // Visits the voxels newly inside: in `after` but not in `before`, column by column.
  template <class F>
  void forEachNewlyInside(const InsideColumns& before, const InsideColumns& after, F&& f) const {
    if (after.emptyEverywhere())
      return;
    for (int j = 0; j < grid_.dims.y(); ++j)
      for (int i = 0; i < grid_.dims.x(); ++i) {
        const auto [lo, hi] = after.range(i, j);
        if (lo > hi)
          continue;
        const auto [olo, ohi] = before.range(i, j);
        for (int k = lo; k <= hi; ++k) {
          if (olo <= ohi && k >= olo && k <= ohi) {
            k = ohi;
            continue;
          }
          const int32_t v = grid_.voxelAt({i, j, k});
          if (v >= 0)
            f(v);
        }
      }
  }

  // Whether any voxel was shadowed.
  bool shadowNewlyCovered(const InsideColumns& before, const InsideColumns& after) {
    bool any = false;
    forEachNewlyInside(before, after, [&](int32_t v) {
      if (state_[size_t(v)] == kUnprocessed || state_[size_t(v)] == kFrontier) {
        state_[size_t(v)] = kShadowed;
        any = true;
      }
    });
    return any;
  }

  // §4.3: the subset of `candidates` whose addition shadows no further voxel, with the front
  // it makes in `prepared`; nothing when every candidate would shadow some voxel (then the
  // voxels in danger are kept in lastEndangered_).
  std::optional<std::vector<int32_t>> preventShadowing(const std::vector<int32_t>& candidates,
                                                       std::optional<Front>& prepared) {
    // Step 1: C_p = C(C_prev u T u L_next) and the voxels it would newly shadow, S_p \ S_c.
    Front all = advance(front_, candidates);
    ++field_.shadowChecks;
    ++field_.shadowHulls;
    for (int32_t v : candidates)
      mark_[size_t(v)] = 1;
    std::vector<Eigen::Vector3d> endangered;
    forEachNewlyInside(front_.inside, all.inside, [&](int32_t v) {
      const uint8_t s = state_[size_t(v)];
      if ((s == kUnprocessed || s == kFrontier) && !mark_[size_t(v)])
        endangered.push_back(frame_.centre(grid_.voxels[v]));
    });
    for (int32_t v : candidates)
      mark_[size_t(v)] = 0;
    if (endangered.empty()) { // step 2: nothing new is shadowed
      prepared = std::move(all);
      return candidates;
    }

    // Steps 3-5: grow the safe subset L~ on a copy of the front. Only the endangered voxels
    // can be inside C_t = C(C_prev u T u L~ u v), since C_t ⊂ C_p.
    IncrementalHull accumulated = front_.hull;
    std::vector<int32_t> hints(endangered.size(), -1);
    auto tryAdd = [&](const std::vector<int32_t>& part) {
      ++field_.shadowChecks;
      IncrementalHull trial = accumulated;
      bool changed = false;
      for (int32_t v : hullCandidates(grid_, part))
        changed |= trial.insert(frame_.centre(grid_.voxels[v]));
      if (changed) {
        ++field_.shadowHulls;
        for (size_t e = 0; e < endangered.size(); ++e)
          if (trial.isInside(endangered[e], testEps_, hints[e]))
            return false;
      }
      accumulated = std::move(trial);
      return true;
    };
    std::vector<int32_t> safe;
    if (options_.shadow == ShadowScheme::Recursive) {
      std::vector<std::vector<int32_t>> stack{candidates};
      while (!stack.empty()) {
        std::vector<int32_t> part = std::move(stack.back());
        stack.pop_back();
        if (tryAdd(part)) {
          safe.insert(safe.end(), part.begin(), part.end());
        } else if (part.size() == 1) {
          ++field_.deferred;
        } else {
          auto [left, right] = splitAlongPrincipalAxis(part);
          stack.push_back(std::move(right));
          stack.push_back(std::move(left));
        }
      }
    } else {
      for (int32_t v : dijkstraOrder(candidates)) {
        if (tryAdd({v}))
          safe.push_back(v);
        else
          ++field_.deferred;
      }
    }

    if (safe.empty()) {
      lastEndangered_ = std::move(endangered);
      prepared.reset();
      return std::nullopt;
    }
    std::sort(safe.begin(), safe.end());
    Front next{std::move(accumulated), {}};
    next.inside = InsideColumns::build(next.hull.polyhedron(), eps_, frame_.grid);
    prepared = std::move(next);
    return safe;
  }

  // After preventShadowing found nothing safe: the candidate whose addition shadows the fewest
  // of the endangered voxels (the first such in voxel order), as a layer of its own.
  std::vector<int32_t> leastShadowing(const std::vector<int32_t>& candidates,
                                      std::optional<Front>& prepared) {
    int32_t best = -1;
    size_t fewest = std::numeric_limits<size_t>::max();
    for (int32_t v : candidates) {
      ++field_.shadowChecks;
      ++field_.shadowHulls;
      IncrementalHull trial = front_.hull;
      trial.insert(frame_.centre(grid_.voxels[v]));
      size_t count = 0;
      for (const Eigen::Vector3d& c : lastEndangered_)
        if (trial.isInside(c, testEps_) && ++count >= fewest)
          break;
      if (count < fewest) {
        fewest = count;
        best = v;
        if (count == 0)
          break;
      }
    }
    field_.sacrificed += int64_t(fewest);
    prepared = advance(front_, {best});
    return {best};
  }

  // §4.3.2: halves of a set split across its longest principal axis (PCA of the centres).
  std::pair<std::vector<int32_t>, std::vector<int32_t>>
  splitAlongPrincipalAxis(const std::vector<int32_t>& part) const {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int32_t v : part)
      mean += grid_.voxels[v].cast<double>();
    mean /= double(part.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (int32_t v : part) {
      const Eigen::Vector3d d = grid_.voxels[v].cast<double>() - mean;
      covariance += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    const Eigen::Vector3d axis = solver.eigenvectors().col(2);
    std::vector<std::pair<double, int32_t>> keyed;
    keyed.reserve(part.size());
    for (int32_t v : part)
      keyed.emplace_back(axis.dot(grid_.voxels[v].cast<double>() - mean), v);
    std::sort(keyed.begin(), keyed.end());
    const size_t half = keyed.size() / 2;
    std::vector<int32_t> left, right;
    for (size_t n = 0; n < keyed.size(); ++n)
      (n < half ? left : right).push_back(keyed[n].second);
    std::sort(left.begin(), left.end());
    std::sort(right.begin(), right.end());
    return {std::move(left), std::move(right)};
  }

  // §4.3.1: the candidates by their distance through the layer from a random source voxel,
  // component after component (each from a new random source).
  std::vector<int32_t> dijkstraOrder(const std::vector<int32_t>& candidates) {
    std::vector<int32_t> position(size_t(grid_.size()), -1);
    for (size_t n = 0; n < candidates.size(); ++n)
      position[size_t(candidates[n])] = int32_t(n);
    std::vector<double> distance(candidates.size(), std::numeric_limits<double>::infinity());
    std::vector<uint8_t> done(candidates.size(), 0);
    std::vector<int32_t> order;
    order.reserve(candidates.size());
    using Entry = std::pair<double, int32_t>;
    size_t unvisited = candidates.size();
    while (unvisited > 0) {
      // A random source among the voxels not yet ordered.
      size_t pick = std::uniform_int_distribution<size_t>(0, unvisited - 1)(rng_);
      int32_t source = -1;
      for (size_t n = 0; n < candidates.size(); ++n)
        if (!done[n] && pick-- == 0) {
          source = int32_t(n);
          break;
        }
      std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
      distance[size_t(source)] = 0.0;
      queue.emplace(0.0, source);
      while (!queue.empty()) {
        const auto [d, n] = queue.top();
        queue.pop();
        if (done[size_t(n)] || d > distance[size_t(n)])
          continue;
        done[size_t(n)] = 1;
        --unvisited;
        order.push_back(candidates[size_t(n)]);
        const Eigen::Vector3i& c = grid_.voxels[candidates[size_t(n)]];
        for (const auto& o : kStableNeighbors) {
          const int32_t u = grid_.voxelAt({c.x() + o[0], c.y() + o[1], c.z() + o[2]});
          if (u < 0 || position[size_t(u)] < 0 || done[size_t(position[size_t(u)])])
            continue;
          const double nd = d + std::sqrt(double(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]));
          if (nd < distance[size_t(position[size_t(u)])]) {
            distance[size_t(position[size_t(u)])] = nd;
            queue.emplace(nd, position[size_t(u)]);
          }
        }
      }
    }
    return order;
  }

  const VoxelGrid& grid_;
  const LatticeFrame frame_;
  const PeelingField* peeling_;
  GrowOptions options_;
  Progress* progress_;
  bool stopAtLoss_; // give up at the first voxel shadowed or sacrificed (GrowStrategy::Auto)
  double eps_, testEps_;
  std::mt19937_64 rng_;
  std::vector<uint8_t> state_;
  std::vector<uint8_t> mark_;
  std::vector<int32_t> frontier_;
  Front front_;
  GrowingField field_;
  int64_t processed_ = 0;
  std::vector<Eigen::Vector3d> lastEndangered_;
};

} // namespace

GrowingField computeGrowingField(const VoxelGrid& grid, const Platform& platform,
                                 const PeelingField* peeling, const GrowOptions& options,
                                 Progress* progress) {
  if (grid.size() == 0)
    return {};
  if (options.strategy != GrowStrategy::Auto)
    return Grower(grid, platform, peeling, options, progress).run();
  GrowOptions ungoverned = options;
  ungoverned.strategy = GrowStrategy::SpGcfa;
  GrowingField first = Grower(grid, platform, peeling, ungoverned, progress, true).run();
  if (first.missed == 0)
    return first;
  GrowOptions governed = options;
  governed.strategy = GrowStrategy::PgSpGcfa;
  GrowingField out = Grower(grid, platform, peeling, governed, progress).run();
  out.ungovernedLayers = first.layers;
  out.shadowChecks += first.shadowChecks;
  out.shadowHulls += first.shadowHulls;
  out.secondsGrowing += first.secondsGrowing;
  out.secondsShadow += first.secondsShadow;
  return out;
}

} // namespace accrete::core
