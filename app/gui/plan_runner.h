#pragma once

#include "accrete/core/plan.h"
#include "accrete/core/progress.h"

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace accrete::app {

// Runs the planner on a background thread so that the window stays responsive; a new request
// cancels the one in flight. The GUI polls take() once per frame.
class PlanRunner {
public:
  PlanRunner();
  ~PlanRunner();

  // Plans `model` from scratch.
  void start(const std::filesystem::path& model, const core::PlanOptions& options);
  // Re-plans from `from` on, keeping the earlier stages of `previous`.
  void restart(const core::Plan& previous, core::Stage from, const core::PlanOptions& options);
  void cancel();

  bool running() const;
  // A finished run's outcome is waiting for take().
  bool hasOutcome() const;
  // Every stage of the pipeline as the run in flight (or the last run) sees it.
  struct StageState {
    enum class Status {
      Kept,    // taken from the previous plan, not re-run
      Done,    // finished in this run
      Running, // under way
      Pending  // still to come
    };
    core::Stage stage = core::Stage::Load;
    Status status = Status::Pending;
    double fraction = 0.0; // of this stage: 1 when kept or done
    double seconds = 0.0;  // kept: the previous plan's; done: this run's; running: so far
  };
  std::vector<StageState> stages() const;

  struct Outcome {
    std::optional<core::Plan> plan; // set on success
    std::string error;              // set on failure ("cancelled" when cancelled)
  };
  // The outcome of a finished run, once.
  std::optional<Outcome> take();
  // While a run goes on: the plan up to its working surfaces, once, as soon as they are done
  // (without tool-paths or robot poses), so that the layers show before the rest is planned.
  std::optional<core::Plan> takePreview();

private:
  class StageTracker; // a core::Progress that times each stage as it begins and ends

  void launch(core::Stage from, const std::vector<core::StageRecord>& kept,
              std::function<core::Plan(core::Progress&)> work);
  // Plans `plan` from `from` on, publishing the preview after the surfaces.
  core::Plan planWithPreview(core::Plan plan, core::Stage from, const core::PlanOptions& options,
                             core::Progress& progress);
  void join();

  std::unique_ptr<StageTracker> progress_;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::optional<Outcome> outcome_;
  std::optional<core::Plan> preview_;
  bool running_ = false;
};

} // namespace accrete::app
