// Working-surface figures (§4.5, Fig. 15):
//   bench_surfaces MODEL|PLAN-DIR [--up AXIS] [--scale-to MM] [--nozzle MM] [--hollow MM]
//                        [--contour dual|tetra] [--layer-height MM]
//                        [--strategy S] [--delta-f N] [--calibration measured|paper]
// A plan folder gives its voxels, G and model: only the surfaces are computed again (the
// folder's layer height is not read; give --layer-height when it was not the default).
// Seconds for contouring and trimming, triangle counts and layer thickness; never fails on
// timing.
#include "accrete/core/decomposition.h"
#include "bench_options.h"

#include "accrete/core/model.h"
#include "accrete/core/peeling_field.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/platform.h"
#include "accrete/core/resources.h"
#include "accrete/core/voxelization.h"
#include "accrete/core/working_surfaces.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

using namespace accrete;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_surfaces MODEL [--up AXIS] [--scale-to MM] [--nozzle MM] "
                         "[--hollow MM] [--contour dual|tetra] [--layer-height MM] [--strategy S] "
                         "[--delta-f N] [--calibration measured|paper]\n");
    return 2;
  }
  core::LoadOptions load;
  core::VoxelizeOptions voxelize;
  core::SurfaceOptions surfaces;
  core::DecomposeOptions decompose;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (bench::applyModelOption(key, value, load, voxelize))
      continue;
    if (key == "--contour")
      surfaces.method =
          core::parseContourMethod(value).value_or(core::ContourMethod::DualContouring);
    else if (key == "--strategy")
      decompose.grow.strategy =
          core::parseGrowStrategy(value).value_or(core::GrowStrategy::PgSpGcfa);
    else if (key == "--delta-f")
      decompose.grow.deltaF = std::atoi(value);
    else if (key == "--layer-height")
      surfaces.layerHeight = std::atof(value);
    else if (key == "--calibration")
      surfaces.calibration =
          core::parseLayerCalibration(value).value_or(core::LayerCalibration::Measured);
  }
  try {
    core::VoxelGrid grid;
    core::TriangleMesh mesh;
    core::GrowingField growing;
    if (std::filesystem::is_directory(argv[1])) {
      core::PlanFolder plan = core::readPlanFolder(argv[1]);
      grid = std::move(plan.voxels);
      mesh = std::move(plan.mesh);
      growing.layer = std::move(plan.layer);
      for (int32_t g : growing.layer) {
        growing.layers = std::max(growing.layers, g);
        growing.missed += g == 0;
      }
    } else {
      const core::Model model = core::loadModel(argv[1], load);
      const core::VoxelGrid voxels = core::computeVoxelization(model.mesh, voxelize);
      const core::Platform platform = core::computePlatform(model.mesh, voxels.width);
      const core::PeelingField peeling = core::computePeelingField(voxels, platform);
      core::Decomposition d = core::computeDecomposition(voxels, platform, peeling, decompose);
      grid = std::move(d.grid);
      growing = std::move(d.growing);
      mesh = model.mesh;
    }
    core::resetPeakMemory();
    const core::WorkingSurfaces s = core::computeWorkingSurfaces(grid, growing, mesh, surfaces);
    const core::LayerThickness& t = s.thickness;
    std::printf("model          %s, %lld voxels, %d layers of G, %lld missed\n", argv[1],
                static_cast<long long>(grid.size()), growing.layers,
                static_cast<long long>(growing.missed));
    std::printf("surfaces       %zu layers, %lld regions, %lld triangles (%lld before trimming), "
                "%s contouring\n",
                s.layers.size(), static_cast<long long>(s.regions),
                static_cast<long long>(s.triangles), static_cast<long long>(s.untrimmedTriangles),
                core::toString(surfaces.method).c_str());
    std::printf("isovalues      step %.3f of G (%s; G climbs %.3f per mm, %.2f per voxel)\n",
                s.isovalueStep, core::toString(s.calibration).c_str(), s.rate.perMm,
                s.rate.perVoxel);
    std::printf("seconds        spacing %.2f, contour %.2f, trim %.2f, mend %.2f, fillers %.2f, "
                "thickness %.2f, fairness %.2f, total %.2f\n",
                s.secondsSpacing, s.secondsContour, s.secondsTrim, s.secondsMend, s.secondsFillers,
                s.secondsThickness, s.secondsFairness, s.secondsTotal);
    std::printf("gap fillers    %d, %.1f mm^2\n", s.gapFillers, s.gapFillerArea);
    const core::SurfaceFairness& f = s.fairness;
    std::printf(
        "fairness       p50 %.1f, p90 %.1f, p99 %.1f deg, %lld folded, %lld of %lld regions "
        "self-intersecting, %lld degenerate; %lld slivers, %lld creases, %lld crossing\n",
        f.p50Deg, f.p90Deg, f.p99Deg, static_cast<long long>(f.folded),
        static_cast<long long>(f.selfIntersecting), static_cast<long long>(f.regions),
        static_cast<long long>(f.degenerate), static_cast<long long>(s.slivers),
        static_cast<long long>(s.creasesCut), static_cast<long long>(s.crossingsRemoved));
    for (const auto& [layer, at] : f.selfIntersectingAt)
      std::printf("  self-intersecting region on layer %d near (%.2f, %.2f, %.2f)\n", layer, at.x(),
                  at.y(), at.z());
    std::printf(
        "thickness mm   mean %.3f, std %.3f, p05 %.3f, p95 %.3f, mean/w %.3f (%lld samples)\n",
        t.mean, t.stddev, t.p05, t.p95, t.ratio, static_cast<long long>(t.samples));
    std::printf("histogram      ");
    for (size_t b = 0; b < t.histogram.size(); ++b)
      std::printf("%lld ", static_cast<long long>(t.histogram[b]));
    std::printf("(bins of %.3f mm)\n", t.binWidth);
    std::printf("peak memory    %.0f MB\n", core::peakMemoryMb());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_surfaces: %s\n", e.what());
    return 1;
  }
  return 0;
}
