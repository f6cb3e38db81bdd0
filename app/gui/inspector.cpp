#include "inspector.h"

#include "../commands.h"
#include "../views.h"
#include "plan_runner.h"
#include "script.h"

#include "accrete/core/errors.h"
#include "accrete/core/mesh_io.h"
#include "accrete/core/model.h"
#include "accrete/core/output_folder.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/resources.h"
#include "accrete/core/verify.h"
#include "accrete/core/version.h"
#include "accrete/render/context.h"
#include "accrete/render/renderer.h"
#include "accrete/render/window.h"

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>

namespace accrete::app {

namespace {

constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

const char* kUpAxes[] = {"x", "-x", "y", "-y", "z", "-z"};

struct Inspector {
  std::filesystem::path modelPath;
  core::PlanOptions options;
  PlanRunner runner;
  std::optional<core::Plan> plan;
  bool planIsPreview = false;  // up to the working surfaces; the rest is being planned
  core::PrintingSpeeds speeds; // of the plan on screen's printing moves, found as it arrives
  std::string error;
  // The verification of the plan on screen (verify.h), once it is done, and its failures in
  // the order Previous / Next step through them: the failing checks in order, each one's
  // locations in printing order; failureChecks names the check of each.
  std::optional<core::Verification> verification;
  double verifyPeakMemoryMb = 0.0; // for the report, as `accrete plan` gives it
  std::vector<core::VerifyLocation> failures;
  std::vector<std::string> failureChecks;
  int failureIndex = -1; // the one Previous / Next last moved to; -1: none yet
  bool showFailures = true;

  View view = View::Model;
  FieldKind field = FieldKind::Growing;
  int strategyIndex = 2;
  bool screenshotRequested = false;
  int lastLayer = 0;
  bool needles = false;
  int sample = -1;     // robot view: the tool-path sample shown; -1: the last
  bool clipOn = false; // hide what lies beyond clipMm along clipAxis
  int clipAxis = 2;
  float clipMm = 0.0f;
  bool showTimings = true; // scripted sessions hide them for reproducible pictures
  bool playing = false;
  int rotations = 30;
  int deltaF = 1;
  render::Scene scene;
  uint64_t sceneVersion = 0; // counts rebuildScene(): the 3D view is drawn again when it moves on
  render::Camera camera;
  bool cameraFitted = false;
  int viewWidth = 1280, viewHeight = 800; // the 3D view's, to fit the camera to
  // Set by a scripted `measure` for the frame: the camera orbits as a drag would turn it, or the
  // view is drawn at full quality although nothing changed.
  bool scriptOrbit = false, scriptFullQuality = false;
  bool refitOnArrival = false; // a new model or up axis: fit the camera to its first plan

  // Edited copies of the options; applied when a widget is released.
  float nozzle = 1.0f;
  float scaleTo = 0.0f;   // 0: as the file is
  float epsilonMm = 0.0f; // shown as the default (0.625 w) until edited
  int seed = 1;
  bool hollow = false;
  float hollowMm = 3.0f;
  int upIndex = 4;
  char pathBuffer[1024] = {};
  std::string status;
  int drops = 0; // files dropped on the window, counted per drop
  char exportBuffer[1024] = {};
  std::string exportMessage; // the last export's outcome
  bool exportFailed = false;

  bool errorRepairable = false; // error is a mesh defect that repairing addresses

  void startPlan() {
    error.clear();
    runner.start(modelPath, options);
  }

  // Opens a model as the Open button, a drop and a script's `open` do: a plan from scratch,
  // the camera fitted to it once it arrives (the plan on screen stays until then, and stays
  // if the new one fails).
  void openModel(const std::filesystem::path& path) {
    openedModelPath(path);
    refitOnArrival = true;
    status.clear();
    startPlan();
  }

  // Files dropped on the window (or a script's `open`): the first model among them is opened,
  // the rest are named in the status line as ignored.
  void openDropped(const std::vector<std::filesystem::path>& paths) {
    if (paths.empty())
      return;
    const auto model = std::find_if(paths.begin(), paths.end(),
                                    [](const auto& p) { return core::isSupportedMeshFile(p); });
    if (model == paths.end()) {
      status.clear();
      error = paths.front().string() + ": not a model file (expected " +
              core::kSupportedMeshFormats + ")";
      return;
    }
    openModel(*model);
    status = "opened " + model->filename().string();
    if (paths.size() == 1)
      return;
    std::string ignored;
    for (const auto& p : paths)
      if (&p != &*model)
        ignored += (ignored.empty() ? "" : ", ") + p.filename().string();
    status += "; ignored " + std::to_string(paths.size() - 1) + " more dropped file" +
              (paths.size() > 2 ? "s: " : ": ") + ignored;
  }

  // The first plan of a new model or up axis has arrived.
  void fitIfNew() {
    if (refitOnArrival)
      cameraFitted = false;
    refitOnArrival = false;
  }

  // A plan arrives on screen (a preview up to its surfaces, or complete); it is not verified
  // yet. The caller rebuilds the scene.
  void showPlan(core::Plan arrived, bool preview) {
    plan = std::move(arrived);
    planIsPreview = preview;
    speeds = core::printingSpeeds(plan->robot, plan->options.robot);
    verification.reset();
    failures.clear();
    failureChecks.clear();
    failureIndex = -1;
    fitIfNew();
  }

  // The verification of the plan on screen has arrived. The caller rebuilds the scene.
  void showVerification(core::Verification v, double peakMemoryMb) {
    verification = std::move(v);
    verifyPeakMemoryMb = peakMemoryMb;
    failures.clear();
    failureChecks.clear();
    failureIndex = -1;
    for (const core::VerifyCheck& c : verification->checks)
      if (c.ran && !c.passed)
        for (const core::VerifyLocation& l : c.locations) {
          failures.push_back(l);
          failureChecks.push_back(c.name);
        }
  }

  // "all 9 checks hold", or "N of 9 checks fail" (with `names`: and which).
  std::string verificationTotal(bool names) const {
    int failing = 0;
    std::string which;
    for (const core::VerifyCheck& c : verification->checks)
      if (c.ran && !c.passed) {
        ++failing;
        which += (which.empty() ? ": " : ", ") + c.name;
      }
    const std::string all = std::to_string(verification->checks.size());
    if (failing == 0)
      return "all " + all + " checks hold";
    return std::to_string(failing) + " of " + all + " checks fail" + (names ? which : "");
  }

  // The failure Previous / Next moved to: its check, what, value, sample and layer.
  std::string failureText() const {
    if (failureIndex < 0 || failureIndex >= int(failures.size()))
      return {};
    const core::VerifyLocation& f = failures[size_t(failureIndex)];
    char text[512];
    std::snprintf(text, sizeof text,
                  "failure %d of %zu: %s, sample %lld, layer %d: %s (value %.4g)", failureIndex + 1,
                  failures.size(), failureChecks[size_t(failureIndex)].c_str(),
                  static_cast<long long>(f.sample), f.layer, f.what.c_str(), f.value);
    return text;
  }

  // Moves to the next (+1) or previous (-1) failure, round the list: the camera's target to it
  // (from the same direction, and closer when it is far), the layer slider to its layer and the
  // robot's sample slider to its sample. False when there is none.
  bool stepFailure(int step) {
    if (failures.empty() || !plan)
      return false;
    const int n = int(failures.size());
    failureIndex = failureIndex < 0 ? (step > 0 ? 0 : n - 1) : ((failureIndex + step) % n + n) % n;
    const core::VerifyLocation& f = failures[size_t(failureIndex)];
    if (f.layer >= 1)
      lastLayer = f.layer;
    if (f.sample >= 0)
      sample = int(f.sample);
    playing = false;
    fitCamera(); // a fit still to come would undo the move
    if (hasPlace(f)) {
      // The robot view holds the part where the arm has it at the new sample.
      const Eigen::Vector3d at = view == View::Robot ? robotPartPose(viewInput()) * f.at : f.at;
      camera = focusCamera(camera, at, 15.0 * plan->voxels.width,
                           float(viewWidth) / float(std::max(1, viewHeight)));
    }
    rebuildScene();
    return true;
  }

  void fitCamera() {
    if (!plan || cameraFitted)
      return;
    camera = defaultCamera(viewInput(), viewWidth, viewHeight, view);
    cameraFitted = true;
  }

  // A run ended without a plan: the plan on screen stays, and so does the model it is of, so
  // that the next parameter change re-plans what is shown.
  void keepShownModel() {
    refitOnArrival = false;
    if (!plan || plan->model.path == modelPath)
      return;
    openedModelPath(plan->model.path);
  }
  // The model the path field and re-plans refer to; the export folder follows it while it
  // holds the suggestion for the previous model.
  void openedModelPath(const std::filesystem::path& path) {
    if (exportBuffer == defaultOutputFolder(modelPath).string())
      std::snprintf(exportBuffer, sizeof exportBuffer, "%s",
                    defaultOutputFolder(path).string().c_str());
    modelPath = path;
    std::snprintf(pathBuffer, sizeof pathBuffer, "%s", modelPath.string().c_str());
  }

  // Why the plan on screen cannot be exported now; empty when it can.
  std::string exportBlocker() const {
    if (runner.verifying())
      return "verifying: export once the plan is verified";
    if (runner.running())
      return "planning: export once the plan is complete";
    if (!plan)
      return "no plan to export";
    if (planIsPreview) // the surfaces of a run that did not finish
      return "the plan on screen has no tool-paths or robot poses";
    if (!verification) // its report would lack what `accrete plan` writes
      return "the plan on screen is not verified";
    return {};
  }

  // Writes everything `accrete plan` writes into `folder` (report.json with the plan's
  // verification), staged in a hidden sibling and moved into place at the end (as the command
  // line does): a failure leaves no partial files, and only an earlier Accrete result is ever
  // replaced. Sets exportMessage.
  bool exportPlan(const std::string& folder) {
    exportFailed = true;
    if (const std::string why = exportBlocker(); !why.empty()) {
      exportMessage = "cannot export: " + why;
      return false;
    }
    if (folder.empty()) {
      exportMessage = "cannot export: no folder given";
      return false;
    }
    try {
      const core::Stopwatch clock;
      core::StagingFolder staging(folder, "choose another folder");
      try {
        core::writePlanOutputs(*plan, staging.path());
        core::addVerificationToReport(staging.path(), *verification, verifyPeakMemoryMb);
      } catch (const core::Error& e) { // name the folder, not its hidden staging sibling
        const std::string file = std::filesystem::path(e.file()).filename().string();
        throw core::Error(file.empty() ? e.what() : file + ": " + e.what(), folder);
      }
      staging.commit();
      size_t files = 0;
      for (const auto& entry : std::filesystem::directory_iterator(staging.target()))
        files += entry.is_regular_file();
      char text[64];
      std::snprintf(text, sizeof text, " (%.2f s)", clock.seconds());
      exportMessage = "exported " + std::to_string(files) + " files to " +
                      std::filesystem::absolute(staging.target()).lexically_normal().string() +
                      text;
      exportFailed = false;
    } catch (const core::Error& e) {
      exportMessage = e.file().empty() ? folder + ": " + e.what() : e.describe();
    } catch (const std::exception& e) {
      exportMessage = folder + ": " + e.what();
    }
    return !exportFailed;
  }

  // Each parameter as its widget and a script set it: the option, the widget's copy, and a
  // re-plan from the first stage it affects.
  void setUp(int index) {
    upIndex = index;
    options.load.up = *core::parseUpAxis(kUpAxes[index]);
    refitOnArrival = true;
    replan(core::Stage::Load);
  }
  void setNozzle(float mm) {
    options.voxelize.nozzle = nozzle = mm;
    replan(core::Stage::Voxelize);
  }
  void setHollow(bool on, float mm) {
    hollow = on;
    hollowMm = mm;
    options.voxelize.hollow = on ? std::optional<double>(mm) : std::nullopt;
    replan(core::Stage::Voxelize);
  }
  void setStrategy(int index) { // §4: the strategy and the threshold step re-run the growth
    strategyIndex = index;
    options.decompose.grow.strategy = core::GrowStrategy(index);
    replan(core::Stage::Grow);
  }
  void setDeltaF(int steps) {
    options.decompose.grow.deltaF = deltaF = steps;
    replan(core::Stage::Grow);
  }
  void setScaleTo(float mm) { // the longest side in mm; 0: the file's own units (and --scale)
    scaleTo = std::max(0.0f, mm);
    options.load.scaleTo = scaleTo > 0.0f ? std::optional<double>(scaleTo) : std::nullopt;
    cameraFitted = false;
    replan(core::Stage::Load);
  }
  void setEpsilon(float mm) { // Definitions 2-3's tolerance, mm
    epsilonMm = std::max(0.0f, mm);
    options.decompose.grow.epsilon = epsilonMm;
    replan(core::Stage::Grow);
  }
  void setSeed(int value) {
    seed = std::max(0, value);
    options.decompose.grow.seed = uint64_t(seed);
    replan(core::Stage::Grow);
  }
  void setRepair(bool on) { // mend the mesh before validating it (mesh_repair.h)
    options.load.repair = on;
    refitOnArrival = true;
    replan(core::Stage::Load);
  }
  void setRotations(int count) { // §5.3: the rotations re-run only the robot's poses
    options.robot.rotations = rotations = count;
    replan(core::Stage::Robot);
  }

  void replan(core::Stage from) {
    error.clear();
    if (planIsPreview) // its tool-paths and poses are still to come
      from = std::min(from, core::Stage::Toolpaths);
    // While another model is being opened the plan on screen is not the one to continue.
    if (plan && from != core::Stage::Load && plan->model.path == modelPath)
      runner.restart(*plan, from, options);
    else
      runner.start(modelPath, options);
  }

  ViewInput viewInput() const {
    const core::Decomposition& d = plan->decomposition;
    ViewInput input{plan->model.mesh, plan->plate(), d.grid};
    input.layer = &d.growing.layer;
    input.peel = &d.peeling.inverse;
    input.shadowed = &d.growing.shadowed;
    input.layers = &plan->surfaces.layers;
    input.toolpaths = &plan->toolpaths.paths;
    input.lastLayer = lastLayer;
    input.needles = needles;
    input.joints = &plan->robot.joints;
    input.jointSamples = &plan->robot.sample;
    input.cell = &plan->robot.cell;
    input.flangeToPart = plan->robot.flangeToPart;
    input.sample = sample;
    if (showFailures && verification) {
      input.failures = &failures;
      input.selectedFailure = failureIndex;
    }
    return input;
  }

  void rebuildScene() {
    if (!plan)
      return;
    ++sceneVersion;
    scene = buildScene(view, viewInput(), field);
    if (clipOn && view != View::Robot)
      scene.clipPlane = clipPlane(clipAxis, clipMm);
  }
};

// A titled separator (ImGui 1.86 has no SeparatorText).
void section(const char* title) {
  ImGui::Spacing();
  ImGui::TextDisabled("%s", title);
  ImGui::Separator();
}

const ImVec4 kErrorColor(1.0f, 0.45f, 0.4f, 1.0f);

// Every stage of the run in flight with its own bar: kept (from the previous plan, dimmed) and
// done ones full with their seconds, the current one filling, later ones empty; and Cancel.
void drawStages(Inspector& app) {
  using Status = PlanRunner::StageState::Status;
  section("Planning");
  const float barHeight = ImGui::GetTextLineHeight() + 2.0f;
  for (const PlanRunner::StageState& s : app.runner.stages()) {
    char overlay[48] = "";
    switch (s.status) {
    case Status::Kept:
      if (app.showTimings)
        std::snprintf(overlay, sizeof overlay, "kept (%.2f s)", s.seconds);
      else
        std::snprintf(overlay, sizeof overlay, "kept");
      break;
    case Status::Done:
      if (app.showTimings)
        std::snprintf(overlay, sizeof overlay, "%.2f s", s.seconds);
      else
        std::snprintf(overlay, sizeof overlay, "done");
      break;
    case Status::Running:
      if (app.showTimings)
        std::snprintf(overlay, sizeof overlay, "%.0f %%  %.1f s", 100.0 * s.fraction, s.seconds);
      else
        std::snprintf(overlay, sizeof overlay, "%.0f %%", 100.0 * s.fraction);
      break;
    case Status::Pending:
      break;
    }
    if (s.status == Status::Running)
      ImGui::TextUnformatted(s.name.c_str());
    else
      ImGui::TextDisabled("%s", s.name.c_str());
    ImGui::SameLine(80.0f);
    const bool kept = s.status == Status::Kept;
    if (kept)
      ImGui::PushStyleColor(ImGuiCol_PlotHistogram, ImGui::GetStyleColorVec4(ImGuiCol_Button));
    ImGui::ProgressBar(float(s.fraction), ImVec2(-1, barHeight), overlay);
    if (kept)
      ImGui::PopStyleColor();
  }
  if (ImGui::Button("Cancel"))
    app.runner.cancel();
}

const ImVec4 kPassColor(0.55f, 0.85f, 0.55f, 1.0f);

// The plan's verification: the total, the overlay's switch and a row per check.
void drawVerify(Inspector& app) {
  section("Verify");
  if (!app.verification) {
    if (app.runner.verifying()) {
      ImGui::TextDisabled("verifying the plan");
    } else if (app.planIsPreview || app.runner.running()) {
      ImGui::TextDisabled("verified once the plan is complete");
    } else { // its verification was cancelled
      ImGui::TextDisabled("not verified");
      ImGui::SameLine();
      if (ImGui::Button("Verify")) {
        app.error.clear();
        app.runner.verify(*app.plan);
      }
    }
    return;
  }
  const core::Verification& v = *app.verification;
  ImGui::AlignTextToFramePadding();
  ImGui::TextColored(v.passed() ? kPassColor : kErrorColor, "%s",
                     app.verificationTotal(false).c_str());
  ImGui::SameLine();
  if (ImGui::Checkbox("show failures", &app.showFailures))
    app.rebuildScene();
  if (ImGui::BeginTable("verify", 5,
                        ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV |
                            ImGuiTableFlags_SizingFixedFit)) {
    ImGui::TableSetupColumn("check");
    ImGui::TableSetupColumn("result");
    ImGui::TableSetupColumn("count");
    ImGui::TableSetupColumn("%");
    ImGui::TableSetupColumn("worst", ImGuiTableColumnFlags_WidthStretch);
    ImGui::TableHeadersRow();
    for (const core::VerifyCheck& c : v.checks) {
      const bool failing = c.ran && !c.passed;
      const ImVec4 color = !c.ran    ? ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled)
                           : failing ? kErrorColor
                                     : kPassColor;
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextColored(color, "%s", c.name.c_str());
      if (ImGui::IsItemHovered()) {
        if (app.showTimings)
          ImGui::SetTooltip("%s (%lld %s; %.2f s)", c.summary.c_str(),
                            static_cast<long long>(c.count), c.counted.c_str(), c.seconds);
        else
          ImGui::SetTooltip("%s (%lld %s)", c.summary.c_str(), static_cast<long long>(c.count),
                            c.counted.c_str());
      }
      ImGui::TableNextColumn();
      ImGui::TextColored(color, "%s", !c.ran ? "skip" : failing ? "FAIL" : "ok");
      ImGui::TableNextColumn();
      ImGui::TextColored(color, "%lld", static_cast<long long>(c.count));
      ImGui::TableNextColumn();
      ImGui::TextColored(color, "%.2f", 100.0 * c.fraction);
      ImGui::TableNextColumn();
      ImGui::TextColored(color, "%s", c.ran ? core::formatWorst(c).c_str() : "-");
    }
    ImGui::EndTable();
  }
}

// Over the 3D view, where the failures are drawn: Previous / Next through them and the one
// moved to, like a find bar (the panel has no room left for them).
void drawFailureBar(Inspector& app, const Eigen::Vector2i& size) {
  const bool drawn =
      app.view == View::Layers || app.view == View::Toolpaths || app.view == View::Robot;
  if (!drawn || !app.showFailures || app.failures.empty())
    return;
  const float panelRight = 8.0f + 330.0f;
  ImGui::SetNextWindowPos(ImVec2(0.5f * (panelRight + float(size.x())), float(size.y()) - 8.0f),
                          ImGuiCond_Always, ImVec2(0.5f, 1.0f));
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("failures", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing);
  if (ImGui::Button("Previous"))
    app.stepFailure(-1);
  ImGui::SameLine();
  if (ImGui::Button("Next"))
    app.stepFailure(1);
  ImGui::SameLine();
  if (const std::string text = app.failureText(); !text.empty())
    ImGui::TextColored(kErrorColor, "%s", text.c_str());
  else
    ImGui::TextColored(kErrorColor, "%zu failures: Next moves to the first", app.failures.size());
  ImGui::End();
}

void drawPanel(Inspector& app, render::Renderer& renderer, const Eigen::Vector2i& size) {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Once);
  ImGui::SetNextWindowSize(ImVec2(330, float(size.y()) - 16), ImGuiCond_Once);
  ImGui::Begin("Accrete", nullptr, ImGuiWindowFlags_NoCollapse);

  ImGui::TextDisabled("accrete %s", core::kVersion);
  section("Model");
  ImGui::InputText("##path", app.pathBuffer, sizeof app.pathBuffer);
  ImGui::SameLine();
  if (ImGui::Button("Open"))
    app.openModel(app.pathBuffer);
  if (int up = app.upIndex; ImGui::Combo("up axis", &up, kUpAxes, IM_ARRAYSIZE(kUpAxes)))
    app.setUp(up);
  if (bool repair = app.options.load.repair; ImGui::Checkbox("repair the mesh", &repair))
    app.setRepair(repair);
  if (app.plan && app.plan->model.repair.needed) {
    ImGui::SameLine();
    ImGui::TextDisabled("%s", app.plan->model.repair.summary().c_str());
  }

  section("Parameters");
  ImGui::SliderFloat("nozzle mm", &app.nozzle, 0.3f, 4.0f, "%.2f");
  if (ImGui::IsItemDeactivatedAfterEdit())
    app.setNozzle(app.nozzle);
  bool hollowChanged = ImGui::Checkbox("hollow", &app.hollow);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(150);
  ImGui::SliderFloat("##hollow", &app.hollowMm, 0.5f, 10.0f, "%.1f mm");
  hollowChanged |= ImGui::IsItemDeactivatedAfterEdit() && app.hollow;
  if (hollowChanged)
    app.setHollow(app.hollow, app.hollowMm);

  const char* strategies[] = {"gcfa", "sp-gcfa", "pg-sp-gcfa", "auto"}; // GrowStrategy's order
  if (int g = app.strategyIndex; ImGui::Combo("strategy", &g, strategies, IM_ARRAYSIZE(strategies)))
    app.setStrategy(g);
  ImGui::SliderInt("delta f", &app.deltaF, 1, 16);
  if (ImGui::IsItemDeactivatedAfterEdit())
    app.setDeltaF(app.deltaF);
  ImGui::SliderInt("rotations", &app.rotations, 1, 90);
  if (ImGui::IsItemDeactivatedAfterEdit())
    app.setRotations(app.rotations);
  ImGui::InputFloat("scale to mm", &app.scaleTo, 0.0f, 0.0f, app.scaleTo > 0.0f ? "%.1f" : "off");
  if (ImGui::IsItemDeactivatedAfterEdit())
    app.setScaleTo(app.scaleTo);
  if (app.options.decompose.grow.epsilon < 0.0 && app.plan) // the default: 0.625 w
    app.epsilonMm = float(0.625 * app.plan->voxels.width);
  ImGui::SliderFloat("epsilon", &app.epsilonMm, 0.0f, 2.0f, "%.3f mm");
  if (ImGui::IsItemDeactivatedAfterEdit())
    app.setEpsilon(app.epsilonMm);
  ImGui::InputInt("seed", &app.seed);
  if (ImGui::IsItemDeactivatedAfterEdit())
    app.setSeed(app.seed);
  bool support = app.options.decompose.supportMissed;
  if (ImGui::Checkbox("support missed voxels", &support)) {
    app.options.decompose.supportMissed = support;
    app.replan(core::Stage::Grow);
  }

  if (app.runner.running())
    drawStages(app);
  if (!app.error.empty()) {
    ImGui::TextColored(kErrorColor, "%s", app.error.c_str());
    if (app.errorRepairable && !app.options.load.repair && ImGui::Button("Repair"))
      app.setRepair(true);
  }

  section("Export");
  {
    const std::string blocker = app.exportBlocker();
    ImGui::SetNextItemWidth(-70);
    ImGui::InputText("##export", app.exportBuffer, sizeof app.exportBuffer);
    ImGui::SameLine();
    ImGui::BeginDisabled(!blocker.empty());
    if (ImGui::Button("Export", ImVec2(-1, 0)))
      app.exportPlan(app.exportBuffer);
    ImGui::EndDisabled();
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
      ImGui::SetTooltip("%s", blocker.empty() ? "write every output of `accrete plan` into the "
                                                "folder"
                                              : blocker.c_str());
    if (!blocker.empty() && app.plan)
      ImGui::TextDisabled("%s", blocker.c_str());
    else if (app.exportFailed)
      ImGui::TextColored(kErrorColor, "%s", app.exportMessage.c_str());
    else if (!app.exportMessage.empty())
      ImGui::TextDisabled("%s", app.exportMessage.c_str());
  }

  section("View");
  int view = int(app.view);
  bool viewChanged = ImGui::RadioButton("model", &view, int(View::Model));
  ImGui::SameLine();
  viewChanged |= ImGui::RadioButton("voxels", &view, int(View::Voxels));
  ImGui::SameLine();
  viewChanged |= ImGui::RadioButton("field", &view, int(View::Field));
  viewChanged |= ImGui::RadioButton("layers", &view, int(View::Layers));
  ImGui::SameLine();
  viewChanged |= ImGui::RadioButton("spirals", &view, int(View::Toolpaths));
  ImGui::SameLine();
  viewChanged |= ImGui::RadioButton("robot", &view, int(View::Robot));
  if (viewChanged && (View(view) == View::Robot) != (app.view == View::Robot))
    app.cameraFitted = false; // the cell and the part are seen from different distances
  if (View(view) == View::Robot && app.plan && app.plan->toolpaths.samples > 0) {
    const int last = int(app.plan->toolpaths.samples) - 1;
    if (app.sample < 0 || app.sample > last)
      app.sample = last;
    viewChanged |= ImGui::SliderInt("sample", &app.sample, 0, last);
    if (ImGui::Button(app.playing ? "Pause" : "Play")) {
      app.playing = !app.playing;
      if (app.playing && app.sample >= last)
        app.sample = 0;
    }
    if (app.playing) { // about ten seconds for the whole print
      app.sample = std::min(last, app.sample + std::max(1, last / 600));
      app.playing = app.sample < last;
      viewChanged = true;
    }
  }
  const bool layered = View(view) == View::Layers || View(view) == View::Toolpaths;
  if (layered && app.plan && !app.plan->surfaces.layers.empty()) {
    const int last = app.plan->surfaces.layers.back().index;
    if (app.lastLayer <= 0 || app.lastLayer > last)
      app.lastLayer = last;
    viewChanged |= ImGui::SliderInt("layer", &app.lastLayer, 1, last);
  }
  if (View(view) == View::Toolpaths)
    viewChanged |= ImGui::Checkbox("orientation needles", &app.needles);
  if (View(view) != View::Robot && app.plan) {
    // A clipping plane to look inside (§4's fields, the layers and spirals below the surface).
    const Eigen::AlignedBox3d box = app.plan->model.mesh.bounds();
    viewChanged |= ImGui::Checkbox("clip", &app.clipOn);
    if (app.clipOn) {
      const char* axes[] = {"x", "y", "z"};
      ImGui::SameLine();
      ImGui::SetNextItemWidth(50);
      viewChanged |= ImGui::Combo("##clipaxis", &app.clipAxis, axes, 3);
      ImGui::SameLine();
      ImGui::SetNextItemWidth(150);
      viewChanged |= ImGui::SliderFloat("##clipmm", &app.clipMm, float(box.min()[app.clipAxis]),
                                        float(box.max()[app.clipAxis]), "%.1f mm");
    }
  }
  if (View(view) == View::Field) {
    int field = int(app.field);
    const char* fields[] = {"growing G", "peeling F~", "missed"};
    viewChanged |= ImGui::Combo("field", &field, fields, IM_ARRAYSIZE(fields));
    app.field = FieldKind(field);
  }
  if (viewChanged) {
    app.view = View(view);
    app.rebuildScene();
  }
  if (ImGui::Button("Reset camera"))
    app.cameraFitted = false;
  ImGui::SameLine();
  if (ImGui::Button("Save camera")) {
    render::saveCamera(app.camera, "camera.json");
    app.status = "saved camera.json";
  }
  ImGui::SameLine();
  if (ImGui::Button("Screenshot"))
    app.screenshotRequested = true; // taken once the frame, panels included, is drawn
  if (!app.status.empty())
    ImGui::TextDisabled("%s", app.status.c_str());

  if (app.plan)
    drawVerify(app);
  if (app.plan) {
    const core::Plan& p = *app.plan;
    section("Figures");
    ImGui::Text("%zu vertices, %zu triangles", p.model.mesh.vertices.size(),
                p.model.mesh.triangles.size());
    ImGui::Text("%.1f x %.1f x %.1f mm, %.0f mm3", p.model.size.x(), p.model.size.y(),
                p.model.size.z(), p.model.volume);
    ImGui::Text("%lld voxels of %.2f mm (%d x %d x %d)", static_cast<long long>(p.voxels.size()),
                p.voxels.width, p.voxels.dims.x(), p.voxels.dims.y(), p.voxels.dims.z());
    const core::Decomposition& d = p.decomposition;
    ImGui::Text("grown %s: %d layers, %lld missed (%lld shadowed), %lld supports",
                core::toString(d.growing.strategy).c_str(), d.growing.layers,
                static_cast<long long>(d.growing.missed),
                static_cast<long long>(d.growing.shadowedCount),
                static_cast<long long>(d.supportVoxels));
    ImGui::Text("%lld shadow checks, %d peel sheets",
                static_cast<long long>(d.growing.shadowChecks), d.peeling.sheets);
    const core::WorkingSurfaces& w = p.surfaces;
    ImGui::Text("%zu working surfaces, %lld regions, %d steps cut", w.layers.size(),
                static_cast<long long>(w.regions), w.layersThinned);
    ImGui::Text("thickness %.2f +- %.2f mm (p05 %.2f, p95 %.2f; nominal %.2f, max %.2f)",
                w.thickness.mean, w.thickness.stddev, w.thickness.p05, w.thickness.p95,
                w.thickness.nominal, w.thickness.maxAllowed);
    if (w.unboundedVertices > 0)
      ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.2f, 1.0f),
                         "%lld surface vertices beyond the bound where G jumps",
                         static_cast<long long>(w.unboundedVertices));
    ImGui::Text("normal change p50 %.1f, p90 %.1f, p99 %.1f deg; %lld folded edges (> 120 deg)",
                w.fairness.p50Deg, w.fairness.p90Deg, w.fairness.p99Deg,
                static_cast<long long>(w.fairness.folded));
    if (w.fairness.selfIntersecting > 0 || w.fairness.degenerate > 0)
      ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.2f, 1.0f),
                         "%lld of %lld regions intersect themselves, %lld degenerate triangles",
                         static_cast<long long>(w.fairness.selfIntersecting),
                         static_cast<long long>(w.fairness.regions),
                         static_cast<long long>(w.fairness.degenerate));
    else
      ImGui::Text("%lld regions, none intersecting itself; no degenerate triangle",
                  static_cast<long long>(w.fairness.regions));
    if (w.crossingsRemoved > 0)
      ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.2f, 1.0f),
                         "%lld triangles crossing their region dropped (not printed)",
                         static_cast<long long>(w.crossingsRemoved));
    if (w.trimFallbacks > 0)
      ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.2f, 1.0f),
                         "%lld layers not trimmed exactly (kept by the model's inside test)",
                         static_cast<long long>(w.trimFallbacks));
    const core::Toolpaths& t = p.toolpaths;
    ImGui::Text("%zu paths, %.0f mm, %lld jumps, coverage %.1f %%", t.paths.size(), t.length,
                static_cast<long long>(t.jumps), 100.0 * t.coverage);
    ImGui::Text("orientation step <= %.1f deg, %lld gouging left, %lld left out (head in the "
                "cell), %lld (head in a bead)",
                t.maxOrientationStepDeg, static_cast<long long>(t.gougingViolations),
                static_cast<long long>(t.cellContacts), static_cast<long long>(t.beadContacts));
    ImGui::Text("bead thickness p05 %.2f, p50 %.2f, p95 %.2f mm; mean flow %.2f of nominal",
                t.thickness.p05, t.thickness.p50, t.thickness.p95, t.thickness.flowRatio);
    if (d.supportVoxels > 0 || d.supportColumnsOffPlate > 0)
      ImGui::Text("support %.0f mm3, %lld passes over %.0f mm2, covered %.1f %%; %lld columns off "
                  "the plate",
                  double(d.supportVoxels) * std::pow(d.grid.width, 3),
                  static_cast<long long>(t.supportPaths), t.supportArea, 100.0 * t.supportCoverage,
                  static_cast<long long>(d.supportColumnsOffPlate));
    // The roles' colours, as the views draw them (spirals by printing order).
    for (const core::PassKind kind : {core::PassKind::GapFill, core::PassKind::BareSpot,
                                      core::PassKind::Sliver, core::PassKind::Support}) {
      const Eigen::Vector3f c = roleColor(kind);
      ImGui::TextColored(ImVec4(c.x(), c.y(), c.z(), 1.0f), "%s", core::roleName(kind));
      ImGui::SameLine();
    }
    ImGui::TextDisabled("(spirals by order)");
    const core::RobotPlan& r = p.robot;
    ImGui::Text("UR5: %lld of %lld samples unreachable, joint step <= %.1f deg",
                static_cast<long long>(r.unreachable), static_cast<long long>(r.samples),
                r.maxJointStepDeg);
    if (t.beyondTilt > 0)
      ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.3f, 1.0f),
                         "5-axis table: %lld samples beyond its %.0f deg tilt, left out of "
                         "print.gcode",
                         static_cast<long long>(t.beyondTilt), p.options.toolpaths.maxTiltDeg);
    ImGui::Text("fabrication %.1f min at %.0f mm/s", r.fabricationMinutes,
                app.options.robot.printFeed);
    // The printing moves are timed by what they lay: show where that asks more of the arm
    // than its joints can give.
    const core::PrintingSpeeds& speeds = app.speeds;
    if (speeds.beyondJointSpeed > 0)
      ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.3f, 1.0f),
                         "%lld of %lld printing moves ask a joint > %.0f deg/s (up to %.0f)",
                         static_cast<long long>(speeds.beyondJointSpeed),
                         static_cast<long long>(speeds.moves),
                         p.options.robot.maxJointSpeed * kDegreesPerRadian,
                         speeds.maxJointSpeed * kDegreesPerRadian);
    // Fig. 15: the layer thickness; and the joints' largest change along the print.
    if (!w.thickness.histogram.empty()) {
      std::vector<float> bins(w.thickness.histogram.begin(), w.thickness.histogram.end());
      char label[64];
      std::snprintf(label, sizeof label, "%.2f..%.2f mm", w.thickness.histogramMin,
                    w.thickness.histogramMin + w.thickness.binWidth * double(bins.size()));
      const float plotWidth = ImGui::CalcItemWidth();
      ImGui::PlotHistogram("thickness", bins.data(), int(bins.size()), 0, label, 0.0f, FLT_MAX,
                           ImVec2(0, 50));
      // The nominal layer height (white) and the bound (red) over the bins.
      const ImVec2 pad = ImGui::GetStyle().FramePadding;
      const ImVec2 lo(ImGui::GetItemRectMin().x + pad.x, ImGui::GetItemRectMin().y + pad.y);
      const float inner = plotWidth - 2.0f * pad.x;
      const double span = w.thickness.binWidth * double(bins.size());
      auto mark = [&](double value, ImU32 colour) {
        if (!(value > w.thickness.histogramMin) || !(span > 0.0))
          return;
        const float x = lo.x + inner * float((value - w.thickness.histogramMin) / span);
        if (x < lo.x + inner)
          ImGui::GetWindowDrawList()->AddLine(ImVec2(x, lo.y),
                                              ImVec2(x, lo.y + 50.0f - 2.0f * pad.y), colour, 2.0f);
      };
      mark(w.thickness.nominal, IM_COL32(255, 255, 255, 220));
      mark(w.thickness.maxAllowed, IM_COL32(255, 60, 60, 220));
      ImGui::TextDisabled("white: the layer height, red: the bound");
    }
    if (app.verification) {
      // What the beads rest on and how the flow fills it, as verify measured them.
      if (const core::VerifyCheck* c = app.verification->check("resting"); c && c->ran)
        ImGui::Text("resting p50 %.2f, p95 %.2f, p99 %.2f, max %.2f mm",
                    c->figures.value("p50_mm", 0.0), c->figures.value("p95_mm", 0.0),
                    c->figures.value("p99_mm", 0.0), c->figures.value("max_mm", 0.0));
      if (const core::VerifyCheck* c = app.verification->check("flow");
          c && c->ran && c->figures.contains("sources"))
        for (const auto& [name, source] : c->figures["sources"].items())
          ImGui::Text("flow %s: %.1f %% within 0.8-1.2, ratio p50 %.2f", name.c_str(),
                      100.0 * source.value("within_share", 0.0), source.value("ratio_p50", 0.0));
    }
    if (r.joints.size() > 1) {
      const size_t count = std::min<size_t>(400, r.joints.size() - 1);
      std::vector<float> steps(count, 0.0f);
      for (size_t n = 1; n < r.joints.size(); ++n) {
        const size_t bin = (n - 1) * count / (r.joints.size() - 1);
        if (r.extruding[n])
          steps[bin] =
              std::max(steps[bin], float((r.joints[n] - r.joints[n - 1]).cwiseAbs().maxCoeff() *
                                         kDegreesPerRadian));
      }
      ImGui::PlotLines("joint step", steps.data(), int(steps.size()), 0, "deg along the print",
                       0.0f, FLT_MAX, ImVec2(0, 50));
    }
    if (ImGui::BeginTable("stages", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
      ImGui::TableSetupColumn("stage");
      ImGui::TableSetupColumn("seconds");
      ImGui::TableSetupColumn("peak MB");
      ImGui::TableHeadersRow();
      auto row = [&](const char* name, double seconds, double peakMb) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(name);
        ImGui::TableNextColumn();
        if (app.showTimings)
          ImGui::Text("%.3f", seconds);
        else
          ImGui::TextDisabled("-");
        ImGui::TableNextColumn();
        if (app.showTimings)
          ImGui::Text("%.0f", peakMb);
        else
          ImGui::TextDisabled("-");
      };
      for (const core::StageRecord& s : p.stages)
        row(s.name.c_str(), s.seconds, s.peakMemoryMb);
      if (app.verification) // the stage after the pipeline's, as report.json has it
        row("verify", app.verification->seconds, app.verifyPeakMemoryMb);
      ImGui::EndTable();
    }
  }
  const render::RenderStats& stats = renderer.lastStats();
  section("Renderer");
  ImGui::TextWrapped("%s", renderer.context().description().c_str());
  if (app.showTimings)
    ImGui::Text("%.1f ms/frame", 1000.0f / ImGui::GetIO().Framerate);
  ImGui::Text("%lld triangles, %lld voxel faces", static_cast<long long>(stats.triangles),
              static_cast<long long>(stats.voxelFaces));
  ImGui::TextDisabled("drag: orbit, right drag: pan, wheel: zoom");
  ImGui::End();
}

// Orbit, pan and zoom from ImGui's view of the mouse, ignored while ImGui wants it.
// Orbit, pan and zoom with the mouse where ImGui does not want it; whether the camera moved.
bool handleCamera(Inspector& app) {
  const ImGuiIO& io = ImGui::GetIO();
  // ImGui 1.86 indexes keys by the backend's codes; GLFW's letter keys are their ASCII capitals.
  if (!io.WantCaptureKeyboard && ImGui::IsKeyPressed('R', false))
    app.cameraFitted = false;
  if (io.WantCaptureMouse)
    return false;
  bool moved = false;
  if (ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f)) {
    app.camera.orbit(-0.3f * io.MouseDelta.x, 0.3f * io.MouseDelta.y);
    moved = true;
  }
  if (ImGui::IsMouseDragging(ImGuiMouseButton_Right, 0.0f) ||
      ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 0.0f)) {
    app.camera.pan(-io.MouseDelta.x / io.DisplaySize.y, io.MouseDelta.y / io.DisplaySize.y);
    moved = true;
  }
  if (io.MouseWheel != 0.0f) {
    app.camera.zoom(io.MouseWheel > 0 ? 0.9f : 1.0f / 0.9f);
    moved = true;
  }
  return moved;
}

// What the 3D view shows: it is drawn again only when this changes.
struct ShownView {
  uint64_t sceneVersion = ~uint64_t(0);
  render::Camera camera;
  int width = 0, height = 0;
  bool operator==(const ShownView& o) const {
    const render::Camera &a = camera, &b = o.camera;
    return sceneVersion == o.sceneVersion && width == o.width && height == o.height &&
           a.eye == b.eye && a.target == b.target && a.up == b.up &&
           a.fovYDegrees == b.fovYDegrees && a.nearPlane == b.nearPlane && a.farPlane == b.farPlane;
  }
};

// Runs a scripted session's commands, one or more per frame (gui/script.h).
class ScriptRunner {
public:
  ScriptRunner(std::filesystem::path path, std::vector<ScriptCommand> commands)
      : path_(std::move(path)), commands_(std::move(commands)) {}

  bool finished() const { return next_ >= commands_.size(); }
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }

  // Before the frame is drawn: the commands that change state, up to one that must wait.
  void beforeFrame(Inspector& app) {
    while (!finished() && !failed()) {
      const ScriptCommand& c = commands_[next_];
      if (c.verb == "wait" && !c.args.empty()) { // wait drop
        if (app.drops <= dropsTaken_)
          return;
        if (app.runner.running() || app.runner.hasOutcome())
          return;
        ++dropsTaken_;
        // A drop is the user's doing: its failure is reported, and the session goes on with
        // whatever the window then shows.
        if (!app.error.empty())
          std::printf("script: line %d: dropped: %s\n", c.line, app.error.c_str());
        else
          std::printf("script: line %d: dropped: %s; plan shown\n", c.line, app.status.c_str());
        std::fflush(stdout);
        ++next_;
      } else if (c.verb == "wait") {
        if (app.runner.running() || app.runner.hasOutcome() || (!app.plan && app.error.empty()))
          return; // still planning or verifying (or its result not yet taken)
        if (!app.error.empty())
          return fail(c, "the plan failed: " + app.error);
        if (app.verification)
          std::printf("script: line %d: plan verified %.2f s after the change: %s\n", c.line,
                      clock_.seconds(), app.verificationTotal(true).c_str());
        else
          std::printf("script: line %d: plan shown %.2f s after the change, not verified\n", c.line,
                      clock_.seconds());
        std::fflush(stdout);
        ++next_;
      } else if (c.verb == "measure") {
        // Each frame measured turns the camera by a degree, as a slow drag would (interactive
        // quality), or with `full` draws the view again at full quality; the camera is put back.
        if (measured_ == 0)
          measuredCamera_ = app.camera;
        if (c.args.size() > 1) {
          app.scriptFullQuality = true;
        } else {
          app.camera.orbit(1.0f, 0.0f);
          app.scriptOrbit = true;
        }
        return; // timed after the frame
      } else if (c.verb == "screenshot") {
        return; // after the frame
      } else if (c.verb == "quit") {
        return;
      } else {
        apply(app, c);
        ++next_;
      }
    }
  }

  // After the frame is drawn (before it is shown): screenshots and frame timing.
  void afterFrame(Inspector& app, render::Window& window) {
    if (finished() || failed())
      return;
    const ScriptCommand& c = commands_[next_];
    if (c.verb == "screenshot") {
      // Two frames after the last change, so that ImGui's layout has settled.
      if (++settled_ < 3)
        return;
      settled_ = 0;
      render::writePng(window.readFramebuffer(), c.args[0]);
      ++next_;
    } else if (c.verb == "measure") {
      const int frames = std::max(1, std::atoi(c.args[0].c_str()));
      if (measured_ == 0)
        frameClock_ = core::Stopwatch();
      else
        longest_ = std::max(longest_, frameClock_.seconds() - lastFrame_);
      lastFrame_ = frameClock_.seconds();
      if (++measured_ <= frames)
        return;
      const Eigen::Vector2i size = window.framebufferSize();
      std::printf("script: line %d: %d frames at %dx%d, %s, mean %.1f ms, longest %.1f ms\n",
                  c.line, frames, size.x(), size.y(),
                  c.args.size() > 1 ? "drawn at full quality" : "orbiting",
                  1000.0 * lastFrame_ / frames, 1000.0 * longest_);
      std::fflush(stdout);
      app.camera = measuredCamera_;
      measured_ = 0;
      longest_ = 0.0;
      ++next_;
    }
  }

  bool quitRequested() const { return !finished() && commands_[next_].verb == "quit"; }

  // The layers of a re-plan are on screen (the rest is still being planned), or the complete
  // plan (its verification is under way).
  void previewShown(bool complete) {
    if (!finished() && commands_[next_].verb == "wait" && commands_[next_].args.empty()) {
      std::printf("script: line %d: %s shown %.2f s after the change\n", commands_[next_].line,
                  complete ? "plan" : "layers", clock_.seconds());
      std::fflush(stdout);
    }
  }

private:
  void fail(const ScriptCommand& c, const std::string& why) {
    error_ = path_.string() + ": line " + std::to_string(c.line) + ": " + why;
  }

  void apply(Inspector& app, const ScriptCommand& c) {
    const std::string& a = c.args.empty() ? std::string() : c.args[0];
    if (c.verb == "open") { // as if the files were dropped on the window
      clock_ = core::Stopwatch();
      app.openDropped({c.args.begin(), c.args.end()});
      if (!app.error.empty())
        return fail(c, app.error);
      if (!app.status.empty())
        std::printf("script: line %d: %s\n", c.line, app.status.c_str());
      std::fflush(stdout);
      return;
    }
    if (c.verb == "export") {
      if (const std::string why = app.exportBlocker(); !why.empty())
        return fail(c, "cannot export: " + why + " (a 'wait' before 'export' waits for it)");
      if (!app.exportPlan(a))
        return fail(c, app.exportMessage);
      std::printf("script: line %d: %s\n", c.line, app.exportMessage.c_str());
      std::fflush(stdout);
      return;
    }
    if (c.verb == "set") {
      const std::string& v = c.args[1];
      clock_ = core::Stopwatch();
      if (a == "nozzle") {
        app.setNozzle(std::stof(v));
      } else if (a == "hollow") {
        app.setHollow(v != "off", v != "off" ? std::stof(v) : app.hollowMm);
      } else if (a == "up") {
        const auto up = std::find(std::begin(kUpAxes), std::end(kUpAxes), v);
        if (up == std::end(kUpAxes))
          return fail(c, "unknown axis '" + v + "'");
        app.setUp(int(up - std::begin(kUpAxes)));
      } else if (a == "strategy") {
        const auto g = core::parseGrowStrategy(v);
        if (!g)
          return fail(c, "unknown strategy '" + v + "'");
        app.setStrategy(int(*g));
      } else if (a == "delta-f") {
        app.setDeltaF(std::max(1, std::stoi(v)));
      } else if (a == "seed") {
        app.setSeed(std::stoi(v));
      } else if (a == "epsilon") {
        app.setEpsilon(std::stof(v));
      } else if (a == "scale") {
        app.setScaleTo(v == "off" ? 0.0f : std::stof(v));
      } else if (a == "rotations") {
        app.setRotations(std::clamp(std::stoi(v), 1, 255));
      } else if (a == "repair") {
        app.setRepair(v == "on");
      }
      return;
    }
    if (c.verb == "view") {
      const View before = app.view;
      app.view = a == "spirals" ? View::Toolpaths : *parseView(a);
      if ((app.view == View::Robot) != (before == View::Robot))
        app.cameraFitted = false;
    } else if (c.verb == "field") {
      app.field = *parseFieldKind(a);
    } else if (c.verb == "layer") {
      app.lastLayer = std::stoi(a);
    } else if (c.verb == "sample") {
      app.sample = std::stoi(a);
    } else if (c.verb == "needles") {
      app.needles = a == "on";
    } else if (c.verb == "failures") {
      app.showFailures = a == "on";
    } else if (c.verb == "failure") {
      if (!app.verification)
        return fail(c, "the plan on screen is not verified (a 'wait' before 'failure' waits for "
                       "its verification)");
      if (!app.stepFailure(a == "next" ? 1 : -1))
        std::printf("script: line %d: no failures: %s\n", c.line,
                    app.verificationTotal(false).c_str());
      else
        std::printf("script: line %d: %s\n", c.line, app.failureText().c_str());
      std::fflush(stdout);
      return; // the scene is rebuilt
    } else if (c.verb == "timings") {
      app.showTimings = a == "on";
    } else if (c.verb == "clip") {
      app.clipOn = a != "off";
      if (app.clipOn) {
        app.clipAxis = a[0] - 'x';
        app.clipMm = std::stof(c.args[1]);
      }
    } else if (c.verb == "camera") {
      if (a == "reset") {
        app.cameraFitted = false;
      } else {
        try {
          app.camera = render::loadCamera(a);
          app.cameraFitted = true;
        } catch (const std::exception& e) {
          return fail(c, e.what());
        }
      }
    }
    app.rebuildScene();
  }

  std::filesystem::path path_;
  std::vector<ScriptCommand> commands_;
  size_t next_ = 0;
  int dropsTaken_ = 0; // drops already waited for
  std::string error_;
  core::Stopwatch clock_;
  int settled_ = 0;
  int measured_ = 0;
  render::Camera measuredCamera_; // put back after a measure
  core::Stopwatch frameClock_;
  double lastFrame_ = 0.0, longest_ = 0.0;
};

} // namespace

int runInspector(const CommandLine& cl) {
  // A script is read and checked before any window opens: a bad one is a one-line error.
  std::optional<ScriptRunner> script;
  if (cl.script) {
    try {
      script.emplace(*cl.script, readScript(*cl.script));
    } catch (const core::Error& e) {
      printError(e.describe());
      return kExitInput;
    }
  }

  std::unique_ptr<render::Window> window;
  try {
    window = render::Window::create({"Accrete", 1280, 800, true, true});
  } catch (const render::ContextUnavailable& e) {
    printError(std::string("cannot open a window: ") + e.what() +
               " (use `accrete plan` or `accrete render` without a display)");
    return kExitEnvironment;
  }

  Inspector app;
  app.modelPath = cl.input ? *cl.input : defaultModelPath();
  app.options = cl.plan;
  app.nozzle = float(app.options.voxelize.nozzle);
  app.hollow = app.options.voxelize.hollow.has_value();
  if (app.hollow)
    app.hollowMm = float(*app.options.voxelize.hollow);
  app.upIndex = 4;
  for (int i = 0; i < 6; ++i)
    if (core::parseUpAxis(kUpAxes[i]) == app.options.load.up)
      app.upIndex = i;
  std::snprintf(app.pathBuffer, sizeof app.pathBuffer, "%s", app.modelPath.string().c_str());
  std::snprintf(app.exportBuffer, sizeof app.exportBuffer, "%s",
                defaultOutputFolder(app.modelPath).string().c_str());
  app.view = parseView(cl.view).value_or(View::Model);
  app.field = parseFieldKind(cl.field).value_or(FieldKind::Growing);
  app.strategyIndex = int(app.options.decompose.grow.strategy);
  app.deltaF = app.options.decompose.grow.deltaF;
  app.rotations = app.options.robot.rotations;
  app.scaleTo = float(app.options.load.scaleTo.value_or(0.0));
  app.epsilonMm = float(std::max(0.0, app.options.decompose.grow.epsilon));
  app.seed = int(app.options.decompose.grow.seed);
  if (cl.sample)
    app.sample = int(*cl.sample);
  app.startPlan();

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr; // no imgui.ini written next to the user's files
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(static_cast<GLFWwindow*>(window->nativeHandle()), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  render::Renderer renderer(*window);
  const int fullSamples = renderer.samples();
  ShownView shown;
  bool refine = false; // the view was last drawn at interactive quality
  int frame = 0;
  int settledFrames = 0;
  while (!window->shouldClose()) {
    if (app.runner.running() || app.playing || script)
      window->pollEvents();
    else
      window->waitEvents(0.1);

    if (std::vector<std::string> dropped = window->takeDroppedPaths(); !dropped.empty()) {
      app.openDropped({dropped.begin(), dropped.end()});
      ++app.drops;
    }

    if (auto preview = app.runner.takePreview()) {
      app.showPlan(std::move(preview->plan), !preview->complete);
      app.rebuildScene();
      if (script)
        script->previewShown(preview->complete);
    }
    if (auto outcome = app.runner.take()) {
      if (outcome->plan)
        app.showPlan(std::move(*outcome->plan), false);
      else // a preview that got no tool-paths stays marked as one: it is not a complete plan
        app.keepShownModel();
      if (outcome->verification)
        app.showVerification(std::move(*outcome->verification), outcome->verifyPeakMemoryMb);
      if (outcome->plan)
        app.rebuildScene();
      if (!outcome->error.empty() && outcome->error != "cancelled") {
        app.error = outcome->error;
        app.errorRepairable = outcome->repairable;
      }
    }
    if (script) {
      script->beforeFrame(app);
      if (script->failed() || script->finished() || script->quitRequested())
        break;
    }

    const Eigen::Vector2i size = window->framebufferSize();
    if (size.x() > 0 && size.y() > 0 &&
        (size.x() != renderer.width() || size.y() != renderer.height()))
      renderer.resize(size.x(), size.y());
    app.viewWidth = renderer.width();
    app.viewHeight = renderer.height();
    app.fitCamera();

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    const bool moving = handleCamera(app) || app.scriptOrbit;
    drawPanel(app, renderer, size);
    drawFailureBar(app, size);
    ImGui::Render();

    // The 3D view is drawn again only when what it shows has changed: at one sample while the
    // camera follows the mouse (llvmpipe takes about a third of the time 4x takes), and at full
    // quality in the first frame after it stops.
    const ShownView now{app.sceneVersion, app.camera, renderer.width(), renderer.height()};
    if (moving) {
      renderer.setSamples(1);
      renderer.render(app.scene, app.camera);
      refine = true;
    } else if (refine || app.scriptFullQuality || !(now == shown)) {
      renderer.setSamples(fullSamples);
      renderer.render(app.scene, app.camera);
      refine = false;
    }
    shown = now;
    app.scriptOrbit = app.scriptFullQuality = false;
    window->present(renderer);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (script)
      script->afterFrame(app, *window);
    // --screenshot: the first frame drawn after the plan finished (or failed).
    const bool settled = !app.runner.running() && (app.plan || !app.error.empty());
    if (cl.screenshot && settled && ++settledFrames >= 2) {
      render::writePng(window->readFramebuffer(), *cl.screenshot);
      break;
    }
    if (app.screenshotRequested) {
      app.screenshotRequested = false;
      render::writePng(window->readFramebuffer(), "accrete-screenshot.png");
      app.status = "saved accrete-screenshot.png";
    }
    window->swapBuffers();

    if (cl.frames && ++frame >= *cl.frames)
      break;
  }

  app.runner.cancel();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  if (script && script->failed()) {
    printError(script->error());
    return kExitInput;
  }
  return kExitOk;
}

} // namespace accrete::app
