#include "plan_runner.h"

#include "accrete/core/errors.h"

#include <functional>

namespace accrete::app {

PlanRunner::~PlanRunner() {
  cancel();
  join();
}

void PlanRunner::start(const std::filesystem::path& model, const core::PlanOptions& options) {
  launch([model, options](core::Progress& progress) {
    return core::computePlan(model, options, &progress);
  });
}

void PlanRunner::restart(const core::Plan& previous, core::Stage from,
                         const core::PlanOptions& options) {
  launch([plan = previous, from, options](core::Progress& progress) mutable {
    core::recomputePlan(plan, from, options, &progress);
    return std::move(plan);
  });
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
