// Tool-path figures (§5.1-5.2):
//   bench_toolpaths MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] [--hollow MM]
//                         [--strategy S] [--geodesic exact|heat] [--corner-tolerance MM]
// Seconds per sub-stage, paths, length, jumps, coverage and where the uncovered area lies,
// orientation steps and gouging; never fails on timing.
#include "accrete/core/geometry.h"
#include "accrete/core/plan.h"
#include "accrete/core/resources.h"
#include "accrete/core/toolpaths.h"
#include "bench_options.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

using namespace accrete;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_toolpaths MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] "
                         "[--hollow MM] [--strategy S] [--geodesic exact|heat] "
                         "[--corner-tolerance MM]\n");
    return 2;
  }
  core::PlanOptions options;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (bench::applyModelOption(key, value, options.load, options.voxelize))
      continue;
    if (key == "--strategy")
      options.decompose.grow.strategy =
          core::parseGrowStrategy(value).value_or(core::GrowStrategy::PgSpGcfa);
    else if (key == "--corner-tolerance")
      options.toolpaths.cornerTolerance = std::atof(value);
    else if (key == "--geodesic")
      options.toolpaths.geodesic =
          core::parseGeodesicMethod(value).value_or(core::GeodesicMethod::Exact);
  }
  try {
    const core::Plan plan = core::computePlan(argv[1], options);
    const core::Toolpaths& t = plan.toolpaths;
    const double width = t.pathWidth;
    std::printf("model          %s, %zu working surfaces, %lld regions\n", argv[1],
                plan.surfaces.layers.size(), static_cast<long long>(plan.surfaces.regions));
    std::printf("seconds        geodesic %.2f, spiral %.2f, orient %.2f, total %.2f\n",
                t.secondsGeodesic, t.secondsSpiral, t.secondsOrient, t.secondsTotal);
    std::printf("paths          %zu, %.0f mm, %lld samples; %lld jumps, %.0f mm\n", t.paths.size(),
                t.length, static_cast<long long>(t.samples), static_cast<long long>(t.jumps),
                t.jumpLength);
    std::printf("coverage       %.2f %% (%lld samples); %lld regions without a path, %.0f mm2\n",
                100.0 * t.coverage, static_cast<long long>(t.coverageSamples),
                static_cast<long long>(t.regionsWithoutPath), t.areaWithoutPath);
    std::printf("orientation    largest step %.2f deg, %lld filtered, %lld added at crests\n",
                t.maxOrientationStepDeg, static_cast<long long>(t.filtered),
                static_cast<long long>(t.subdivided));
    std::printf("gouging        %lld tilted free, %lld left; %lld sliver passes left out\n",
                static_cast<long long>(t.gougingCorrected),
                static_cast<long long>(t.gougingViolations),
                static_cast<long long>(t.sliversLeftOut));
    std::printf("gap fill       %lld passes, %.0f mm (extrusion %.0f of %.0f mm), %lld left out; "
                "%lld of those found through bare spots; %lld holes bridged\n",
                static_cast<long long>(t.gapFillPaths), t.gapFillLength, t.extrusion, t.length,
                static_cast<long long>(t.gapFillLeftOut), static_cast<long long>(t.bareSpotPaths),
                static_cast<long long>(t.holesBridged));
    if (options.toolpaths.geodesic == core::GeodesicMethod::Heat)
      std::printf("heat error     max %.3f mm, mean %.3f mm over %lld regions (%lld fell back)\n",
                  t.heatError.max, t.heatError.mean, static_cast<long long>(t.heatError.regions),
                  static_cast<long long>(t.heatError.fallbacks));

    // Where the uncovered area lies: by the geodesic distance d from its region's boundary and
    // the region's deepest point, from triangle centroids.
    double bare[4] = {0, 0, 0, 0}, total = 0.0; // near boundary, near deepest, between, no path
    for (const core::WorkingSurface& layer : plan.surfaces.layers) {
      std::map<int32_t, std::vector<const core::Toolpath*>> byRegion;
      for (const core::Toolpath& p : t.paths)
        if (p.layer == layer.index)
          byRegion[p.region].push_back(&p);
      for (int32_t r = 0; r < layer.regions; ++r) {
        core::TriangleMesh region;
        std::map<int32_t, int32_t> index;
        for (size_t f = 0; f < layer.mesh.triangles.size(); ++f) {
          if (layer.region[f] != r)
            continue;
          std::array<int32_t, 3> tri;
          for (int c = 0; c < 3; ++c) {
            const int32_t v = layer.mesh.triangles[f][c];
            const auto [it, added] = index.try_emplace(v, int32_t(region.vertices.size()));
            if (added)
              region.vertices.push_back(layer.mesh.vertices[size_t(v)]);
            tri[c] = it->second;
          }
          region.triangles.push_back(tri);
        }
        const auto& paths = byRegion[r];
        std::vector<double> d;
        double deepest = 0.0;
        if (!paths.empty()) {
          d = core::distancesFromBoundary(region, width, core::GeodesicMethod::Exact);
          for (double x : d)
            if (std::isfinite(x))
              deepest = std::max(deepest, x);
        }
        for (const auto& tri : region.triangles) {
          const Eigen::Vector3d& a = region.vertices[size_t(tri[0])];
          const Eigen::Vector3d& b = region.vertices[size_t(tri[1])];
          const Eigen::Vector3d& c = region.vertices[size_t(tri[2])];
          const double area = 0.5 * (b - a).cross(c - a).norm();
          total += area;
          if (paths.empty()) {
            bare[3] += area;
            continue;
          }
          const Eigen::Vector3d p = (a + b + c) / 3.0;
          double nearest = 1e300;
          for (const core::Toolpath* path : paths)
            for (size_t i = 0; i + 1 < path->points.size(); ++i)
              nearest = std::min(nearest, std::sqrt(core::squaredDistanceToSegment(
                                              p, path->points[i], path->points[i + 1])));
          if (nearest <= 0.51 * width)
            continue;
          const double dp = (d[size_t(tri[0])] + d[size_t(tri[1])] + d[size_t(tri[2])]) / 3.0;
          bare[dp < 0.5 * width ? 0 : dp > deepest - 0.5 * width ? 1 : 2] += area;
        }
      }
    }
    std::printf("bare area      %.2f %% near a boundary, %.2f %% near the deepest points, %.2f %% "
                "between passes, %.2f %% in regions without a path (of %.0f mm2, centroids)\n",
                100.0 * bare[0] / total, 100.0 * bare[1] / total, 100.0 * bare[2] / total,
                100.0 * bare[3] / total, total);
    std::printf("peak memory    %.0f MB\n", plan.peakMemoryMb);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_toolpaths: %s\n", e.what());
    return 1;
  }
  return 0;
}
