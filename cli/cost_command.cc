// `chainlab cost [--config PRESET|FILE] [--cores N] [--seconds S]`: what a campaign costs on this
// machine. Measures this machine's CPU time per simulated step for each robot of the config
// (worker/step_speed.h: random genomes, one thread, the numerics pin in force as in every chainlab
// process), then prints the campaign's steps, CPU hours (without and with verification's second
// answers, campaign/campaign_cost.h) and the days on N cores. A CPU-seconds budget needs no
// measurement. The main build has no benchmarks: this is the user's benchmark.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "campaign/campaign_config.h"
#include "campaign/campaign_cost.h"
#include "cli/commands.h"
#include "cli/fail.h"
#include "common/duration_text.h"
#include "common/host.h"
#include "common/rng.h"
#include "worker/numerics_fingerprint.h"
#include "worker/step_speed.h"

namespace chainlab {
namespace {

// Steps of each measured evaluation: the benchmark table's length (README, "Benchmarks").
constexpr int kMeasureEvaluationSteps = 1000;
constexpr std::uint64_t kMeasureSeed = 2008;  // the random genomes' generator, as bench/evaluation_bench's

// 12345678.9 as "12,345,679".
std::string Grouped(double value) {
  std::string digits = std::to_string(static_cast<long long>(std::llround(value)));
  for (int i = static_cast<int>(digits.size()) - 3; i > (digits[0] == '-' ? 1 : 0); i -= 3) digits.insert(i, ",");
  return digits;
}

// Hours (or millions) as a person reads them: "12,230" from 100 on, "3.42" below.
std::string Hours(double hours) {
  if (hours >= 100) return Grouped(hours);
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", hours);
  return text;
}

struct Options {
  std::string config = "paper";
  int cores = 0;         // 0: this machine's
  double seconds = 10;   // CPU seconds of measurement per robot
};

int Cost(const Options& o) {
  auto config = LoadCampaignConfig(o.config);
  if (!config.ok()) return Fail("cost", config.status().message());
  const CampaignConfig& c = config.value();
  const int cores = o.cores > 0 ? o.cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto numerics = NumericsFingerprint();
  std::cout << "cost of campaign '" << c.name << "' (" << o.config << ") on this machine: " << CpuDescription()
            << ", numerics " << (numerics.ok() ? numerics.value() : std::string("unknown")) << "\n";

  std::map<Morphology, double> us_per_step;
  if (c.budget_unit == BudgetUnit::kSteps) {
    const CampaignConfig base = VariantConfig(c, 0);  // the variants' open choices rarely change the speed much
    Rng rng(kMeasureSeed);
    for (Morphology m : c.regimes) {
      if (us_per_step.count(m)) continue;
      auto speed = MeasureStepSpeed(m, base.rules, base.model, kMeasureEvaluationSteps, o.seconds, rng);
      if (!speed.ok()) return Fail("cost", speed.status().message());
      const StepSpeed& s = speed.value();
      us_per_step[m] = s.us_per_step;
      char line[200];
      std::snprintf(line, sizeof line, "  %-9s %7.1f us per step (%s steps of random genomes, %ld evaluations, %.1f s of CPU)\n",
                    std::string(MorphologyName(m)).c_str(), s.us_per_step, Grouped(static_cast<double>(s.steps)).c_str(),
                    s.evaluations, s.cpu_seconds);
      std::cout << line;
    }
  }
  const CampaignCost cost = EstimateCost(c, us_per_step, cores);
  int runs = 0;
  double steps = 0;
  for (const RegimeCost& r : cost.regimes) {
    runs += r.runs;
    steps += r.steps;
  }
  std::cout << "budget: " << runs << " runs x "
            << (c.budget_unit == BudgetUnit::kSteps ? Grouped(c.budget_per_run) + " steps"
                                                    : Grouped(c.budget_per_run) + " CPU seconds")
            << " per run";
  if (c.budget_unit == BudgetUnit::kSteps) std::cout << " = " << Hours(steps / 1e6) << " M steps";
  std::cout << "\n";
  for (const RegimeCost& r : cost.regimes) {
    std::cout << "  " << MorphologyName(r.morphology) << ": " << r.runs << " runs, " << Hours(r.cpu_hours)
              << " CPU h (" << FormatDuration(r.cpu_hours * 3600.0 / r.runs) << " per run)\n";
  }
  char share[64];
  std::snprintf(share, sizeof share, "%+.1f%%", 100 * cost.verify_extra_share);
  std::cout << "CPU time: " << Hours(cost.cpu_hours) << " h of evaluations; " << Hours(cost.cpu_hours_verified)
            << " h with verify = " << VerifyPolicyName(c.scheduler.verify) << " (" << share
            << " evaluations for second answers)\n";
  std::cout << "on " << cores << " core" << (cores == 1 ? "" : "s") << ": " << FormatDuration(cost.days * 86400.0)
            << (o.cores > 0 ? "" : " (this machine's cores; --cores N for another count)") << "\n";
  if (c.budget_unit == BudgetUnit::kSteps) {
    std::cout << "(random genomes; evolved controllers that walk and grip may cost more per step. The machine's\n"
                 " load counts: measure on an idle node of the kind that will run the campaign.)\n";
  }
  return 0;
}

}  // namespace

void AddCostCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("cost", "Measure this machine's speed and print a campaign's CPU hours and days");
  cmd->add_option("--config", o->config, "demo, trials, variants, paper, or a TOML file (docs/config.md)")
      ->capture_default_str();
  cmd->add_option("--cores", o->cores, "Cores the campaign will run on (default: this machine's)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--seconds", o->seconds, "CPU seconds of measurement per robot")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  cmd->callback([o, exit_code] { *exit_code = Cost(*o); });
}

}  // namespace chainlab
