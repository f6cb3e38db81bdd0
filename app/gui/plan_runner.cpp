#include "plan_runner.h"

#include "accrete/core/errors.h"
#include "accrete/core/resources.h"

#include <array>
#include <functional>

namespace accrete::app {

namespace {

constexpr std::array<core::Stage, 8> kStages = {
    core::Stage::Load, core::Stage::Voxelize, core::Stage::Platform,  core::Stage::Peel,
    core::Stage::Grow, core::Stage::Surfaces, core::Stage::Toolpaths, core::Stage::Robot};

} // namespace

// Core reports only the current stage and its fraction; the panel shows every stage, so the
// stages are timed here as the pipeline announces them. onChange runs on the planning thread
// (under the base class's lock); stages() reads from the GUI thread under this one's.
class PlanRunner::StageTracker : public core::Progress {
public:
  StageTracker(core::Stage from, const std::vector<core::StageRecord>& kept) {
    for (core::Stage s : kStages) {
      StageState& state = states_[size_t(s)];
      state.stage = s;
      if (s >= from)
        continue;
      state.status = StageState::Status::Kept;
      state.fraction = 1.0;
      for (const core::StageRecord& r : kept)
        if (r.name == core::stageName(s))
          state.seconds = r.seconds;
    }
  }

  std::vector<StageState> states() const {
    std::lock_guard lock(mutex_);
    std::vector<StageState> out(states_.begin(), states_.end());
    for (StageState& s : out)
      if (s.status == StageState::Status::Running) {
        s.fraction = fraction(); // newer than the last onChange
        s.seconds = clocks_[size_t(s.stage)].seconds();
      }
    return out;
  }

protected:
  void onChange(std::string_view stage, double fraction, bool finished) override {
    std::lock_guard lock(mutex_);
    for (core::Stage s : kStages) {
      if (stage != core::stageName(s))
        continue; // "write" and any other non-pipeline stage
      StageState& state = states_[size_t(s)];
      if (finished) {
        state.status = StageState::Status::Done;
        state.fraction = 1.0;
        state.seconds = clocks_[size_t(s)].seconds();
      } else if (state.status != StageState::Status::Running) {
        state.status = StageState::Status::Running;
        state.fraction = fraction;
        clocks_[size_t(s)] = core::Stopwatch();
      } else {
        state.fraction = fraction;
      }
    }
  }

private:
  mutable std::mutex mutex_;
  std::array<StageState, kStages.size()> states_;
  std::array<core::Stopwatch, kStages.size()> clocks_;
};

PlanRunner::PlanRunner() = default;

PlanRunner::~PlanRunner() {
  cancel();
  join();
}

void PlanRunner::start(const std::filesystem::path& model, const core::PlanOptions& options) {
  launch(core::Stage::Load, {}, [this, model, options](core::Progress& progress) {
    core::Plan plan;
    plan.model.path = model;
    return planWithPreview(std::move(plan), core::Stage::Load, options, progress);
  });
}

void PlanRunner::restart(const core::Plan& previous, core::Stage from,
                         const core::PlanOptions& options) {
  launch(from, previous.stages,
         [this, plan = previous, from, options](core::Progress& progress) mutable {
           return planWithPreview(std::move(plan), from, options, progress);
         });
}

core::Plan PlanRunner::planWithPreview(core::Plan plan, core::Stage from,
                                       const core::PlanOptions& options, core::Progress& progress) {
  if (from <= core::Stage::Surfaces) {
    core::recomputePlan(plan, from, options, &progress, core::Stage::Surfaces);
    core::Plan preview = plan;
    preview.toolpaths = {};
    preview.robot = {};
    {
      std::lock_guard lock(mutex_);
      preview_ = std::move(preview);
    }
    from = core::Stage::Toolpaths;
  }
  core::recomputePlan(plan, from, options, &progress);
  return plan;
}

std::optional<core::Plan> PlanRunner::takePreview() {
  std::lock_guard lock(mutex_);
  std::optional<core::Plan> out = std::move(preview_);
  preview_.reset();
  return out;
}

void PlanRunner::cancel() {
  std::lock_guard lock(mutex_);
  if (progress_)
    progress_->cancel();
}

void PlanRunner::join() {
  if (thread_.joinable())
    thread_.join();
}

void PlanRunner::launch(core::Stage from, const std::vector<core::StageRecord>& kept,
                        std::function<core::Plan(core::Progress&)> work) {
  cancel();
  join();
  std::lock_guard lock(mutex_);
  progress_ = std::make_unique<StageTracker>(from, kept);
  outcome_.reset();
  preview_.reset();
  running_ = true;
  thread_ = std::thread([this, work = std::move(work), progress = progress_.get()] {
    Outcome outcome;
    try {
      outcome.plan = work(*progress);
    } catch (const core::Error& e) {
      outcome.error = e.describe();
    } catch (const core::Cancelled&) {
      outcome.error = "cancelled";
    } catch (const std::exception& e) {
      outcome.error = e.what();
    }
    std::lock_guard lock(mutex_);
    outcome_ = std::move(outcome);
    running_ = false;
  });
}

bool PlanRunner::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

std::vector<PlanRunner::StageState> PlanRunner::stages() const {
  std::lock_guard lock(mutex_);
  return progress_ ? progress_->states() : std::vector<StageState>();
}

bool PlanRunner::hasOutcome() const {
  std::lock_guard lock(mutex_);
  return outcome_.has_value();
}

std::optional<PlanRunner::Outcome> PlanRunner::take() {
  std::lock_guard lock(mutex_);
  std::optional<Outcome> out = std::move(outcome_);
  outcome_.reset();
  return out;
}

} // namespace accrete::app
