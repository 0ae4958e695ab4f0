#include "master/metrics_text.h"

#include <cmath>

#include <spdlog/fmt/fmt.h>

#include "common/duration_text.h"

namespace chainlab {
namespace {

// A label value with \, " and newlines escaped, as the text format wants.
std::string LabelValue(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string Number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  return fmt::format("{}", v);
}

class Text {
 public:
  // A metric's HELP and TYPE lines.
  void Family(const char* name, const char* type, const char* help) {
    out_ += fmt::format("# HELP {} {}\n# TYPE {} {}\n", name, help, name, type);
  }
  void Sample(const std::string& name, double value, const std::string& labels = "") {
    out_ += name + (labels.empty() ? "" : "{" + labels + "}") + " " + Number(value) + "\n";
  }
  void Sample(const std::string& name, std::int64_t value, const std::string& labels = "") {
    out_ += name + (labels.empty() ? "" : "{" + labels + "}") + " " + std::to_string(value) + "\n";
  }
  std::string str() const { return out_; }

 private:
  std::string out_;
};

}  // namespace

Health HealthOf(const MasterMetrics* latest, double now_unix) {
  if (!latest) return {false, "the master's loop has not reported yet"};
  const double loop_age = now_unix - latest->at_unix;
  if (loop_age > kHealthStaleSeconds) {
    return {false, "the master's loop last turned " + FormatDuration(loop_age) + " ago"};
  }
  if (latest->commits.last_ok_unix <= 0) return {false, "the store has not committed yet"};
  const double commit_age = latest->at_unix - latest->commits.last_ok_unix;
  if (commit_age > kHealthStaleSeconds) {
    return {false, "the store last committed " + FormatDuration(commit_age) + " before the loop's last turn"};
  }
  return {true, "the loop turns and the store commits"};
}

void EvaluationRate::Add(double at_unix, std::int64_t evaluations) {
  samples_.emplace_back(at_unix, evaluations);
  while (samples_.size() > 2 && samples_.back().first - samples_[1].first >= window_) samples_.pop_front();
}

double EvaluationRate::PerSecond() const {
  if (samples_.size() < 2) return 0;
  const double seconds = samples_.back().first - samples_.front().first;
  if (seconds <= 0) return 0;
  return static_cast<double>(samples_.back().second - samples_.front().second) / seconds;
}

std::string FormatPrometheus(const MasterMetrics& m, const RecordedVerification& recorded, double per_second,
                             const Health& health, const std::string& version) {
  Text t;
  t.Family("chainlab_campaign_info", "gauge", "The campaign this master runs, and chainlab's version (always 1).");
  t.Sample("chainlab_campaign_info", std::int64_t{1},
           "campaign=\"" + LabelValue(m.campaign) + "\",version=\"" + LabelValue(version) + "\"");
  t.Family("chainlab_healthy", "gauge", "1 while the loop turns and the store commits (GET /healthz: 200), else 0.");
  t.Sample("chainlab_healthy", std::int64_t{health.healthy ? 1 : 0});

  t.Family("chainlab_evaluations_total", "counter",
           "Evaluations applied, every run's, campaign-wide (runs.evaluations summed).");
  t.Sample("chainlab_evaluations_total", m.evaluations);
  t.Family("chainlab_evaluations_per_second", "gauge", "Evaluations applied per second over the last minute.");
  t.Sample("chainlab_evaluations_per_second", per_second);
  t.Family("chainlab_session_evaluations_total", "counter", "Evaluations applied since this master started.");
  t.Sample("chainlab_session_evaluations_total", m.applied);
  t.Family("chainlab_session_seconds", "gauge", "Seconds since this master's loop started.");
  t.Sample("chainlab_session_seconds", m.session_seconds);

  t.Family("chainlab_runs", "gauge", "Runs by state, as runs.status records it.");
  for (const char* state : {"initial", "child", "reevaluate", "done"}) {
    auto it = m.runs.find(state);
    t.Sample("chainlab_runs", std::int64_t{it == m.runs.end() ? 0 : it->second},
             std::string("state=\"") + state + "\"");
  }

  t.Family("chainlab_workers", "gauge", "Connected evaluators by machine (the address they connect from; local: the master's).");
  for (const MachineMetrics& machine : m.machines) {
    t.Sample("chainlab_workers", std::int64_t{machine.workers}, "machine=\"" + LabelValue(machine.machine) + "\"");
  }
  t.Family("chainlab_worker_slots", "gauge", "Connected evaluators' capacity by machine.");
  for (const MachineMetrics& machine : m.machines) {
    t.Sample("chainlab_worker_slots", std::int64_t{machine.slots}, "machine=\"" + LabelValue(machine.machine) + "\"");
  }

  t.Family("chainlab_results_confirmed_total", "counter",
           "Results confirmed by another machine's identical answer, per agreeing worker (workers.results_verified "
           "summed).");
  t.Sample("chainlab_results_confirmed_total", recorded.confirmed);
  t.Family("chainlab_results_self_confirmed_total", "counter",
           "Results confirmed by one machine only (workers.results_self_confirmed summed).");
  t.Sample("chainlab_results_self_confirmed_total", recorded.self_confirmed);
  t.Family("chainlab_results_disputed_total", "counter",
           "Answers that disagreed with the agreed one or with each other (workers.disagreements summed).");
  t.Sample("chainlab_results_disputed_total", recorded.disputed);
  t.Family("chainlab_results_waiting", "gauge", "Evaluations no connected worker can confirm (the progress line's WAITING).");
  t.Sample("chainlab_results_waiting", std::int64_t{m.waiting});
  t.Family("chainlab_workers_cut_off", "gauge", "Workers cut off now (workers.status = 'cut_off').");
  t.Sample("chainlab_workers_cut_off", recorded.cut_off);

  t.Family("chainlab_queue_depth", "gauge",
           "Evaluations the runs wait on: not answered yet (being computed or waiting for a worker), and "
           "confirmations wanted.");
  t.Sample("chainlab_queue_depth", std::int64_t{m.queue_depth});
  t.Family("chainlab_evaluations_in_flight", "gauge", "Evaluations leased to workers now.");
  t.Sample("chainlab_evaluations_in_flight", std::int64_t{m.in_flight});

  t.Family("chainlab_store_commit_seconds", "summary", "Time of the store's commits that wrote something, this session.");
  t.Sample("chainlab_store_commit_seconds_sum", m.commits.seconds_sum);
  t.Sample("chainlab_store_commit_seconds_count", m.commits.commits);
  t.Family("chainlab_store_last_commit_seconds", "gauge", "Time of the store's last commit that wrote something.");
  t.Sample("chainlab_store_last_commit_seconds", m.commits.last_seconds);
  t.Family("chainlab_store_last_commit_timestamp_seconds", "gauge", "When the store last committed (Unix time).");
  t.Sample("chainlab_store_last_commit_timestamp_seconds", m.commits.last_ok_unix);
  t.Family("chainlab_store_commit_failures_total", "counter", "Commits that failed, this session.");
  t.Sample("chainlab_store_commit_failures_total", m.commits.failures);
  t.Family("chainlab_loop_last_turn_timestamp_seconds", "gauge", "When the master's loop last reported (Unix time).");
  t.Sample("chainlab_loop_last_turn_timestamp_seconds", m.at_unix);

  const std::string unit = "unit=\"" + LabelValue(m.budget_unit) + "\"";
  t.Family("chainlab_budget_spent", "gauge", "Budget spent, every run's (each at most its budget), in its unit.");
  t.Sample("chainlab_budget_spent", m.budget_spent, unit);
  t.Family("chainlab_budget_total", "gauge", "The campaign's budget, every run's, in its unit.");
  t.Sample("chainlab_budget_total", m.budget_total, unit);
  t.Family("chainlab_budget_spent_ratio", "gauge", "Budget spent over the budget, 0 to 1.");
  t.Sample("chainlab_budget_spent_ratio", m.budget_total > 0 ? m.budget_spent / m.budget_total : 1.0);
  return t.str();
}

}  // namespace chainlab
