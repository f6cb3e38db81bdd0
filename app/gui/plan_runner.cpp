#include "plan_runner.h"

#include "accrete/core/errors.h"
#include "accrete/core/resources.h"

#include <array>

namespace accrete::app {

namespace {

constexpr std::array<core::Stage, 8> kStages = {
    core::Stage::Load, core::Stage::Voxelize, core::Stage::Platform,  core::Stage::Peel,
    core::Stage::Grow, core::Stage::Surfaces, core::Stage::Toolpaths, core::Stage::Robot};
// The bar after the pipeline's: computeVerification reports under this name.
constexpr const char* kVerify = "verify";
constexpr size_t kBars = kStages.size() + 1;

const char* barName(size_t bar) {
  return bar < kStages.size() ? core::stageName(kStages[bar]) : kVerify;
}

} // namespace

// Core reports only the current stage and its fraction; the panel shows every stage, so the
// stages are timed here as the pipeline announces them. onChange runs on the planning thread
// (under the base class's lock); stages() reads from the GUI thread under this one's.
class PlanRunner::StageTracker : public core::Progress {
public:
  StageTracker(size_t from, const std::vector<core::StageRecord>& kept) {
    for (size_t bar = 0; bar < kBars; ++bar) {
      StageState& state = states_[bar];
      state.name = barName(bar);
      if (bar >= from)
        continue;
      state.status = StageState::Status::Kept;
      state.fraction = 1.0;
      for (const core::StageRecord& r : kept)
        if (r.name == state.name)
          state.seconds = r.seconds;
    }
  }

  std::vector<StageState> states() const {
    std::lock_guard lock(mutex_);
    std::vector<StageState> out(states_.begin(), states_.end());
    for (size_t bar = 0; bar < kBars; ++bar)
      if (out[bar].status == StageState::Status::Running) {
        out[bar].fraction = fraction(); // newer than the last onChange
        out[bar].seconds = clocks_[bar].seconds();
      }
    return out;
  }

  bool verifying() const {
    std::lock_guard lock(mutex_);
    return states_.back().status == StageState::Status::Running;
  }

protected:
  void onChange(std::string_view stage, double fraction, bool finished) override {
    std::lock_guard lock(mutex_);
    for (size_t bar = 0; bar < kBars; ++bar) {
      if (stage != barName(bar))
        continue; // "write" and any other stage without a bar
      StageState& state = states_[bar];
      if (finished) {
        state.status = StageState::Status::Done;
        state.fraction = 1.0;
        state.seconds = clocks_[bar].seconds();
      } else if (state.status != StageState::Status::Running) {
        state.status = StageState::Status::Running;
        state.fraction = fraction;
        clocks_[bar] = core::Stopwatch();
      } else {
        state.fraction = fraction;
      }
    }
  }

private:
  mutable std::mutex mutex_;
  std::array<StageState, kBars> states_;
  std::array<core::Stopwatch, kBars> clocks_;
};

PlanRunner::PlanRunner() = default;

PlanRunner::~PlanRunner() {
  cancel();
  join();
}

void PlanRunner::start(const std::filesystem::path& model, const core::PlanOptions& options) {
  launch(
      0, {},
      [this, model, options](core::Progress& progress) {
        core::Plan plan;
        plan.model.path = model;
        return planWithPreview(std::move(plan), core::Stage::Load, options, progress);
      },
      true);
}

void PlanRunner::restart(const core::Plan& previous, core::Stage from,
                         const core::PlanOptions& options) {
  launch(
      size_t(from), previous.stages,
      [this, plan = previous, from, options](core::Progress& progress) mutable {
        return planWithPreview(std::move(plan), from, options, progress);
      },
      true);
}

void PlanRunner::verify(const core::Plan& plan) {
  launch(
      kStages.size(), plan.stages, [plan](core::Progress&) { return plan; }, false);
}

core::Plan PlanRunner::planWithPreview(core::Plan plan, core::Stage from,
                                       const core::PlanOptions& options, core::Progress& progress) {
  if (from <= core::Stage::Surfaces) {
    core::recomputePlan(plan, from, options, &progress, core::Stage::Surfaces);
    Preview preview{plan, false};
    preview.plan.toolpaths = {};
    preview.plan.robot = {};
    {
      std::lock_guard lock(mutex_);
      preview_ = std::move(preview);
    }
    from = core::Stage::Toolpaths;
  }
  core::recomputePlan(plan, from, options, &progress);
  return plan;
}

std::optional<PlanRunner::Preview> PlanRunner::takePreview() {
  std::lock_guard lock(mutex_);
  std::optional<Preview> out = std::move(preview_);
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

void PlanRunner::launch(size_t from, const std::vector<core::StageRecord>& kept,
                        std::function<core::Plan(core::Progress&)> work, bool previewPlan) {
  cancel();
  join();
  std::lock_guard lock(mutex_);
  progress_ = std::make_unique<StageTracker>(from, kept);
  outcome_.reset();
  preview_.reset();
  running_ = true;
  thread_ = std::thread([this, work = std::move(work), previewPlan, progress = progress_.get()] {
    Outcome outcome;
    // What went wrong, for the plan's stages and then for its verification.
    auto attempt = [&outcome](auto&& step) {
      try {
        step();
        return true;
      } catch (const core::RepairableError& e) {
        outcome.error = e.describe();
        outcome.repairable = true;
      } catch (const core::Error& e) {
        outcome.error = e.describe();
      } catch (const core::Cancelled&) {
        outcome.error = "cancelled";
      } catch (const std::exception& e) {
        outcome.error = e.what();
      }
      return false;
    };
    if (attempt([&] { outcome.plan = work(*progress); })) {
      // The plan is shown while it is checked: on a large one that takes seconds.
      if (previewPlan) {
        Preview preview{*outcome.plan, true}; // copied outside the lock the GUI polls
        std::lock_guard lock(mutex_);
        preview_ = std::move(preview);
      }
      const bool verified = attempt([&] {
        // The bar starts before the outputs are written to memory, which is part of the check.
        progress->beginStage(kVerify);
        core::resetPeakMemory();
        const core::VerifyInput input = core::verifyInputOf(*outcome.plan);
        outcome.verification = core::computeVerification(input, {}, progress);
        outcome.verifyPeakMemoryMb = core::peakMemoryMb();
      });
      if (!verified && outcome.error == "cancelled")
        outcome.plan.reset(); // on screen already: the preview, or the plan verified again
      else if (!verified)
        outcome.error = "verify: " + outcome.error;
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

bool PlanRunner::verifying() const {
  std::lock_guard lock(mutex_);
  return running_ && progress_ && progress_->verifying();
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
