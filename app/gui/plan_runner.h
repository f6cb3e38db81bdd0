#pragma once

#include "accrete/core/plan.h"
#include "accrete/core/progress.h"
#include "accrete/core/verify.h"

#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace accrete::app {

// Runs the planner on a background thread so that the window stays responsive; a new request
// cancels the one in flight. A complete plan is then verified on the same thread (verify.h),
// as `accrete plan` verifies what it writes. The GUI polls take() once per frame.
class PlanRunner {
public:
  PlanRunner();
  ~PlanRunner();

  // Plans `model` from scratch.
  void start(const std::filesystem::path& model, const core::PlanOptions& options);
  // Re-plans from `from` on, keeping the earlier stages of `previous`.
  void restart(const core::Plan& previous, core::Stage from, const core::PlanOptions& options);
  // Verifies a complete plan again (its verification was cancelled), keeping every stage.
  void verify(const core::Plan& plan);
  void cancel();

  bool running() const;
  // The run in flight is past the pipeline, checking its plan.
  bool verifying() const;
  // A finished run's outcome is waiting for take().
  bool hasOutcome() const;
  // Every stage of the pipeline and the verification after it (a bar each), as the run in
  // flight (or the last run) sees them.
  struct StageState {
    enum class Status {
      Kept,    // taken from the previous plan, not re-run
      Done,    // finished in this run
      Running, // under way
      Pending  // still to come
    };
    std::string name; // core::stageName, or "verify"
    Status status = Status::Pending;
    double fraction = 0.0; // of this stage: 1 when kept or done
    double seconds = 0.0;  // kept: the previous plan's; done: this run's; running: so far
  };
  std::vector<StageState> stages() const;

  struct Outcome {
    std::optional<core::Plan> plan;                 // set on success
    std::optional<core::Verification> verification; // of plan, once every check has run
    double verifyPeakMemoryMb = 0.0;                // resident memory's peak while they ran
    std::string error;       // set on failure ("cancelled" when cancelled); plan may still be set
                             // when only its verification failed
    bool repairable = false; // the model's mesh has a defect that repairing addresses
  };
  // The outcome of a finished run, once.
  std::optional<Outcome> take();
  // While a run goes on, the plan so far, once each time it grows: up to its working surfaces
  // (without tool-paths or robot poses) as soon as they are done, so that the layers show
  // before the rest is planned; then complete, to be shown while it is verified.
  struct Preview {
    core::Plan plan;
    bool complete = false; // tool-paths and robot poses included
  };
  std::optional<Preview> takePreview();

private:
  class StageTracker; // a core::Progress that times each stage as it begins and ends

  // `from` indexes the bars (the pipeline's stages, then "verify"); `work` makes the plan to
  // verify, published as a complete preview when `previewPlan`.
  void launch(size_t from, const std::vector<core::StageRecord>& kept,
              std::function<core::Plan(core::Progress&)> work, bool previewPlan);
  // Plans `plan` from `from` on, publishing the preview after the surfaces.
  core::Plan planWithPreview(core::Plan plan, core::Stage from, const core::PlanOptions& options,
                             core::Progress& progress);
  void join();

  std::unique_ptr<StageTracker> progress_;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::optional<Outcome> outcome_;
  std::optional<Preview> preview_;
  bool running_ = false;
};

} // namespace accrete::app
