// The scheduler's one reading for a monitoring stack: a MasterMetrics snapshot (master/metrics.h).
#include <algorithm>

#include "master/metrics.h"
#include "master/scheduler_impl.h"

namespace chainlab {
namespace scheduling {

void Scheduler::PublishMetrics(Clock::time_point now) {
  last_metrics_ = now;
  MasterMetrics m;
  m.at_unix = UnixSeconds();
  m.campaign = config_.name;
  m.applied = applied_;
  m.session_seconds = Seconds(now - start_);
  m.budget_unit = config_.budget_unit == BudgetUnit::kSteps ? "steps" : "cpu_seconds";
  for (const RunPipeline& r : queue_.runs()) {
    const RunState& s = r.state();
    m.evaluations += s.evaluations;
    m.runs[std::string(RunPhaseName(s.phase))] += 1;
    const double spent =
        config_.budget_unit == BudgetUnit::kSteps ? static_cast<double>(s.steps_spent) : s.cpu_seconds_spent;
    m.budget_spent += std::min(spent, config_.budget_per_run);
    m.budget_total += config_.budget_per_run;
    m.queue_depth += r.Computing();
  }
  m.queue_depth += static_cast<int>(book_.wanted().size());
  m.in_flight = static_cast<int>(book_.size());
  m.waiting = static_cast<int>(waits_.size());
  std::map<std::string, MachineMetrics> machines;
  for (const auto& [routing_id, worker] : pool_.connected()) {
    MachineMetrics& machine = machines[worker.machine.str()];
    machine.machine = worker.machine.str();
    machine.workers += 1;
    machine.slots += worker.capacity();
  }
  for (auto& [name, machine] : machines) m.machines.push_back(machine);
  m.commits = store_.commit_stats();
  options_.metrics->Publish(m);
}

}  // namespace scheduling
}  // namespace chainlab
