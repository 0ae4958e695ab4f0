#include "cli/campaign_progress.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "common/clock.h"
#include "common/duration_text.h"
#include "store/progress_rate.h"

namespace chainlab {

CampaignProgress ProgressOf(const CampaignSnapshot& s, double now) {
  CampaignProgress p;
  const CampaignConfig& config = s.layout->config;
  const RunTotals& t = s.totals;
  p.runs = t.runs;
  p.done = t.done;
  p.active = t.runs - t.done;
  p.finished = t.runs > 0 && p.active == 0;
  p.budget_total = config.budget_per_run * static_cast<double>(t.runs);
  p.budget_used = t.budget_used;
  p.budget_share = p.budget_total > 0 ? std::min(1.0, t.budget_used / p.budget_total) : 0.0;
  if (p.finished) p.eta_seconds = 0.0;
  if (s.last_progress) p.last_progress_at = s.last_progress->at;
  p.master_running = MasterRunning(s, now);
  if (const std::optional<ProgressRate> r = RateOf(s); r && p.master_running && !p.finished) {
    p.rate = CampaignProgress::Rate{r->evaluations_per_second, r->budget_per_second, r->window_seconds};
    if (r->budget_per_second > 0) {
      p.eta_seconds = std::max(0.0, p.budget_total - p.budget_used) / r->budget_per_second;
    }
  }
  std::map<std::string, HostWorkers> hosts;
  for (const WorkerSeen& w : s.workers) {
    if (now - w.last_seen > kWorkerRecentSeconds || w.status != "ok") continue;
    HostWorkers& h = hosts[w.host];
    h.host = w.host;
    ++h.workers;
    h.slots += w.slots;
    h.evaluations += w.evaluations;
    ++p.workers;
    p.slots += w.slots;
  }
  for (auto& [name, h] : hosts) p.hosts.push_back(std::move(h));
  return p;
}

std::string FormatProgressLines(const CampaignProgress& p, double now) {
  char line[256];
  std::string out;
  std::snprintf(line, sizeof line, "budget %.1f%% spent", 100.0 * p.budget_share);
  out += line;
  if (p.rate) {
    std::snprintf(line, sizeof line, " | %.1f evaluations/s (last %s)", p.rate->evaluations_per_second,
                  FormatDuration(p.rate->window_seconds).c_str());
    out += line;
  }
  if (p.finished) {
    out += " | finished";
  } else if (p.eta_seconds) {
    out += " | ETA " + FormatDuration(*p.eta_seconds);
  } else {
    out += " | ETA unknown";
  }
  out += "\n";
  if (!p.last_progress_at) {
    out += "master: no progress record (none written yet, or a database from before schema 3)\n";
  } else {
    const std::string at = LocalTime(*p.last_progress_at, "%Y-%m-%d %H:%M:%S");
    const std::string ago = FormatDuration(now - *p.last_progress_at);
    if (p.finished) {
      out += "ended: the master's last progress record " + at + " (" + ago + " ago)\n";
    } else if (p.master_running) {
      out += "master: running (last progress record " + ago + " ago)\n";
    } else {
      out += "master: not running since " + at + " (" + ago + " ago; no rate, no ETA)\n";
    }
  }
  if (p.workers > 0) {
    std::snprintf(line, sizeof line, "workers connected: %lld (%lld slots):", static_cast<long long>(p.workers),
                  static_cast<long long>(p.slots));
    out += line;
    for (const HostWorkers& h : p.hosts) {
      std::snprintf(line, sizeof line, " %s %lld (%lld slots)", h.host.c_str(), static_cast<long long>(h.workers),
                    static_cast<long long>(h.slots));
      out += line;
    }
    out += "\n";
  } else if (!p.finished) {
    out += "workers connected: none\n";
  }
  return out;
}

}  // namespace chainlab
