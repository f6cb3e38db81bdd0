// The voxel order of voxels.ply: every voxel of layer g rests on a voxel of an earlier layer or
// on the plate (Definition 1), none is left without a layer, and each can see out along some
// direction without crossing an earlier voxel (sampled).
#include "verify_checks.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

namespace accrete::core::verify {

namespace {

// Whether the ray from voxel v's centre along d leaves the grid without entering a cell of an
// earlier layer than `layer`, or the plate (the platform's outline at the grid's floor).
bool seesOut(const VerifyInput& in, int32_t v, const Eigen::Vector3d& d, int32_t layer) {
  const VoxelGrid& g = in.voxels;
  Eigen::Vector3i cell = g.voxels[size_t(v)];
  // Amanatides and Woo's traversal, in cell units from the voxel's centre.
  Eigen::Vector3i step;
  Eigen::Vector3d next, delta;
  for (int a = 0; a < 3; ++a) {
    step[a] = d[a] > 0.0 ? 1 : -1;
    delta[a] =
        std::abs(d[a]) > 1e-12 ? 1.0 / std::abs(d[a]) : std::numeric_limits<double>::infinity();
    next[a] = 0.5 * delta[a];
  }
  while (true) {
    int a = 0;
    if (next[1] < next[a])
      a = 1;
    if (next[2] < next[a])
      a = 2;
    const double travelled = next[a];
    cell[a] += step[a];
    next[a] += delta[a];
    if (!g.contains(cell)) {
      if (cell.z() >= 0 || d.z() >= 0.0)
        return true;
      // Through the floor: blocked where the plate is.
      const Eigen::Vector3d p = g.center(v) + travelled * g.width * d;
      return !in.platform.contains(p.head<2>());
    }
    const int32_t u = g.voxelAt(cell);
    if (u >= 0) {
      const int32_t l = in.voxelLayer[size_t(u)];
      if (l > 0 && l < layer)
        return false;
    }
  }
}

} // namespace

void checkVoxelOrder(const VerifyInput& in, const VerifyOptions& o, VerifyCheck& check,
                     Progress* progress) {
  const VoxelGrid& g = in.voxels;
  const size_t n = g.size();
  // Resting (Definition 1): a face or edge neighbour of an earlier layer, or the plate (the
  // floor within its outline: a voxel on the floor beside it stands on nothing).
  std::vector<uint8_t> floating(n, 0), offPlate(n, 0);
  tbb::parallel_for(size_t(0), n, [&](size_t v) {
    const int32_t layer = in.voxelLayer[v];
    const Eigen::Vector3i& c = g.voxels[v];
    if (layer <= 0)
      return;
    if (c.z() == 0) {
      if (!in.platform.contains(g.center(int32_t(v)).head<2>()))
        floating[v] = offPlate[v] = 1;
      return;
    }
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int m = std::abs(dx) + std::abs(dy) + std::abs(dz);
          if (m == 0 || m == 3)
            continue;
          const int32_t u = g.voxelAt({c.x() + dx, c.y() + dy, c.z() + dz});
          if (u >= 0 && in.voxelLayer[size_t(u)] > 0 && in.voxelLayer[size_t(u)] < layer)
            return;
        }
    floating[v] = 1;
  });
  reportProgress(progress, 0.9);
  // Accessibility, sampled: a seeded choice of voxels, directions spread over the sphere
  // (Fibonacci, from straight up down to straight down).
  std::vector<int32_t> chosen(n);
  std::iota(chosen.begin(), chosen.end(), 0);
  const size_t samples = std::min<size_t>(n, size_t(std::max<int64_t>(0, o.accessSamples)));
  std::mt19937_64 random(o.seed);
  for (size_t i = 0; i < samples; ++i) {
    std::uniform_int_distribution<size_t> pick(i, n - 1);
    std::swap(chosen[i], chosen[pick(random)]);
  }
  chosen.resize(samples);
  std::sort(chosen.begin(), chosen.end());
  std::vector<Eigen::Vector3d> directions;
  const int count = std::max(1, o.accessDirections);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (i + 0.5) * 2.0 / count, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    directions.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  std::vector<uint8_t> enclosed(samples, 0);
  tbb::parallel_for(size_t(0), samples, [&](size_t i) {
    const int32_t v = chosen[i];
    const int32_t layer = in.voxelLayer[size_t(v)];
    if (layer <= 0)
      return;
    for (const Eigen::Vector3d& d : directions)
      if (seesOut(in, v, d, layer))
        return;
    enclosed[i] = 1;
  });

  int64_t missed = 0, floats = 0, closed = 0, beside = 0;
  std::vector<uint8_t> enclosedVoxel(n, 0);
  for (size_t i = 0; i < samples; ++i)
    enclosedVoxel[size_t(chosen[i])] = enclosed[i];
  for (size_t v = 0; v < n; ++v) {
    const int32_t layer = in.voxelLayer[v];
    const char* what = layer == 0         ? "a voxel no layer prints (missed)"
                       : offPlate[v]      ? "a voxel on the floor beside the plate"
                       : floating[v]      ? "a voxel resting on nothing earlier"
                       : enclosedVoxel[v] ? "a voxel enclosed by earlier ones"
                                          : nullptr;
    if (!what)
      continue;
    missed += layer == 0;
    floats += floating[v];
    beside += offPlate[v];
    closed += enclosedVoxel[v];
    ++check.count;
    locate(check, o.maxLocations, {-1, layer, g.center(int32_t(v)), double(layer), what});
  }
  conclude(check, "voxels", int64_t(n));
  check.ran = n > 0;
  check.figures = {{"voxels", n},
                   {"missed", missed},
                   {"resting_on_nothing", floats},
                   {"beside_the_plate", beside},
                   {"sampled_for_access", samples},
                   {"directions", count},
                   {"enclosed", closed}};
  char line[240];
  std::snprintf(
      line, sizeof line,
      "%lld missed, %lld resting on nothing earlier (%lld beside the plate), %lld of %lld "
      "sampled enclosed by earlier voxels",
      static_cast<long long>(missed), static_cast<long long>(floats),
      static_cast<long long>(beside), static_cast<long long>(closed),
      static_cast<long long>(samples));
  check.summary = line;
}

} // namespace accrete::core::verify
