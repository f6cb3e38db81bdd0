#include "commands.h"
#include "terminal_progress.h"
#include "views.h"

#include "accrete/core/errors.h"
#include "accrete/core/plan.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/verify.h"
#include "accrete/render/context.h"
#include "accrete/render/image.h"
#include "accrete/render/renderer.h"

#include <cstdio>
#include <memory>

namespace accrete::app {

int runRender(const CommandLine& cl) {
  const std::filesystem::path input = *cl.input;
  const std::filesystem::path out = *cl.out;
  const View view = parseView(cl.view).value_or(View::Model);
  if (out.has_parent_path() && !std::filesystem::is_directory(out.parent_path()))
    throw core::Error("output folder does not exist", out.string());
  const render::Camera* camera = nullptr;
  render::Camera fromFile;
  if (cl.camera) {
    fromFile = render::loadCamera(*cl.camera);
    camera = &fromFile;
  }

  // The context comes first: without one there is no point in planning.
  std::unique_ptr<render::GlContext> context;
  try {
    context = render::createHeadlessContext();
  } catch (const render::ContextUnavailable& e) {
    printError(std::string("cannot render headless: ") + e.what());
    return kExitEnvironment;
  }

  // A folder holds an earlier plan's outputs; a model file is planned here, in memory.
  core::PlanFolder folder;
  core::Plan plan;
  const core::TriangleMesh* mesh;
  const core::Platform* platform;
  const core::VoxelGrid* voxels;
  std::error_code ec;
  if (std::filesystem::is_directory(input, ec)) {
    folder = core::readPlanFolder(input);
    mesh = &folder.mesh;
    platform = &folder.platform;
    voxels = &folder.voxels;
  } else {
    TerminalProgress progress(!cl.quiet);
    CancelOnSignal cancelOnSignal(progress);
    plan = core::computePlan(input, cl.plan, &progress);
    progress.clear();
    mesh = &plan.model.mesh;
    platform = &plan.plate();
    voxels = &plan.decomposition.grid; // the model's voxels and any supports
  }

  ViewInput viewInput{*mesh, *platform, *voxels};
  if (plan.decomposition.grid.size() > 0) {
    viewInput.layer = &plan.decomposition.growing.layer;
    viewInput.peel = &plan.decomposition.peeling.inverse;
    viewInput.shadowed = &plan.decomposition.growing.shadowed;
    viewInput.layers = &plan.surfaces.layers;
    viewInput.toolpaths = &plan.toolpaths.paths;
  } else if (!folder.layer.empty()) {
    viewInput.layer = &folder.layer;
    viewInput.peel = &folder.peel;
    viewInput.shadowed = &folder.shadowed;
    viewInput.layers = &folder.layers;
    viewInput.toolpaths = &folder.toolpaths;
  }
  if (plan.decomposition.grid.size() > 0) {
    viewInput.joints = &plan.robot.joints;
    viewInput.jointSamples = &plan.robot.sample;
    viewInput.cell = &plan.robot.cell;
    viewInput.flangeToPart = plan.robot.flangeToPart;
  } else if (folder.report.contains("robot")) {
    viewInput.joints = &folder.robot.joints;
    viewInput.jointSamples = &folder.robot.sample;
    viewInput.cell = &folder.cell;
    viewInput.flangeToPart = folder.flangeToPart;
  }
  // The verification's failures, as the window draws them.
  std::vector<core::VerifyLocation> failures;
  if (cl.failures) {
    if (plan.decomposition.grid.size() > 0) {
      failures = core::failureLocations(core::computeVerification(core::verifyInputOf(plan)));
    } else {
      const std::string report = (input / "report.json").string();
      if (!folder.report.contains("verify"))
        throw core::Error("has no verification (plan without --no-verify, or leave out --failures)",
                          report);
      failures =
          core::failureLocations(core::verificationFromJson(folder.report["verify"], report));
    }
    viewInput.failures = &failures;
  }
  viewInput.lastLayer = cl.layer;
  viewInput.needles = cl.needles;
  viewInput.sample = cl.sample ? *cl.sample : -1;
  render::Scene scene =
      buildScene(view, viewInput, parseFieldKind(cl.field).value_or(FieldKind::Growing));
  if (cl.clip)
    scene.clipPlane = clipPlane(cl.clipAxis, *cl.clip);
  const render::Camera cam =
      camera ? *camera : defaultCamera(viewInput, cl.size.x(), cl.size.y(), view);
  render::RendererOptions options;
  options.width = cl.size.x();
  options.height = cl.size.y();
  render::Renderer renderer(*context, options);
  renderer.render(scene, cam);
  render::writePng(renderer.readPixels(), out);
  if (!cl.quiet)
    std::printf("accrete: %s view of %s -> %s (%dx%d)\n", viewName(view), input.string().c_str(),
                out.string().c_str(), cl.size.x(), cl.size.y());
  return kExitOk;
}

} // namespace accrete::app
