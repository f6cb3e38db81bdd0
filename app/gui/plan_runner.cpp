#include "plan_runner.h"

#include "accrete/core/errors.h"

#include <functional>

namespace accrete::app {

PlanRunner::~PlanRunner() {
  cancel();
  join();
}

void PlanRunner::start(const std::filesystem::path& model, const core::PlanOptions& options) {
  launch([this, model, options](core::Progress& progress) {
    core::Plan plan;
    plan.model.path = model;
    return planWithPreview(std::move(plan), core::Stage::Load, options, progress);
  });
}

void PlanRunner::restart(const core::Plan& previous, core::Stage from,
                         const core::PlanOptions& options) {
  launch([this, plan = previous, from, options](core::Progress& progress) mutable {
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

void PlanRunner::launch(std::function<core::Plan(core::Progress&)> work) {
  cancel();
  join();
  std::lock_guard lock(mutex_);
  progress_ = std::make_unique<core::Progress>();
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

std::string PlanRunner::stage() const {
  std::lock_guard lock(mutex_);
  return progress_ ? progress_->stage() : std::string();
}

double PlanRunner::fraction() const {
  std::lock_guard lock(mutex_);
  return progress_ ? progress_->fraction() : 0.0;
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
