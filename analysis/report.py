#!/usr/bin/python3
"""The campaign report: the paper's figures and statistics regenerated from a campaign database.

    chainlab report --db campaign.db --out report/          (the installed wrapper)
    /usr/bin/python3 analysis/report.py --db campaign.db --out report/ [--chainlab PATH] [--run ID]

Writes into --out: report.md (every table behind every figure, and what could not be drawn and
why), fig4.png (mean performance of the best 30 % of runs per regime and trial, with Welch's t-tests
of trial 1 against the others at the end), fig3ab.png (one run's parent fitness over CPU time and over
cumulative mutations, with the first success at each 0.2 m marked), fig3-sensors.png (the sensor
series of those successes, re-evaluated with `chainlab replay`), gait.png (their footfall patterns and
forward positions, from the same traces) and fig1.png (a filmstrip of the
run's furthest success, drawn by render_robot.py). The run of Figs. 1 and 3 is --run, by default
the best run of regime I, trial 1.

A campaign with variants (docs/config.md, "Variants") gets those per variant: variant 0's under the
names above, variant k's as fig4-variant-k.png and so on (the best run of regime I, trial 1 of each
variant for Figs. 1 and 3, unless --run), and a comparison section (report_comparison.py): per
regime, trial and variant the runs' final distances, their median with a 95 % percentile-bootstrap
interval (10,000 resamples, seeded: variant_stats.py), the runs past 2.5 m and 3.0 m, and each
variant's paired Wilcoxon signed-rank test against variant 0 with Holm's correction; and
comparison.png, the paired distributions.

Reads the database only (read-only); the re-evaluations go through `chainlab replay` (--chainlab,
default: `chainlab` on PATH). Needs Debian's python3-numpy, -scipy and -matplotlib (hence
/usr/bin/python3). Exit status 0 when the report was written (also when parts of it could not be
drawn: report.md says which and why), 2 for a database that cannot be read or an --out that cannot be
written, 1 if a re-evaluation or a rendering failed.
"""

import argparse
import datetime
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import campaign_db  # noqa: E402
import campaign_stats  # noqa: E402
import report_comparison  # noqa: E402
import report_fig4  # noqa: E402
import report_figures  # noqa: E402
import trace_csv  # noqa: E402
from report_markdown import fmt, fmt_p, table  # noqa: E402
from render_robot import filmstrip_steps, find_chainlab  # noqa: E402  (one lookup of chainlab, one filmstrip)

REPLAY_TIMEOUT_S = 900      # one re-evaluation: seconds even for thousands of steps; a hang is an error
# The figures drawn once per variant: variant 0's under these names (a campaign without variants has
# only it), variant k's as NAME-variant-k.png (variant_name).
VARIANT_FIGURES = ("fig4.png", "fig3ab.png", "fig3-sensors.png", "gait.png", "fig1.png")
OUTPUTS = ("report.md",) + VARIANT_FIGURES + (report_comparison.FIGURE,)
VARIANT_OUTPUT = re.compile("(" + "|".join(re.escape(n.rsplit(".", 1)[0]) for n in VARIANT_FIGURES)
                            + r")-variant-[0-9]+\.png")


def variant_name(name, variant):
    """A figure's file name or a table's id for `variant`: `name` for variant 0, else `name` with
    -variant-k before its extension (fig4.png: fig4-variant-2.png; fig3-marks: fig3-marks-variant-2)."""
    if variant == 0:
        return name
    stem, dot, extension = name.partition(".")
    return f"{stem}-variant-{variant}{dot}{extension}"


def settings_text(variant):
    """A variant's settings (campaign_db.variants: one `key = value` line each) on one line, '; '
    between them; '' for none."""
    return "; ".join(line.strip() for line in variant["settings"].splitlines() if line.strip())


class Report:
    def __init__(self, db_path, out_dir, chainlab, run_choice):
        self.db_path = db_path
        self.out = out_dir
        self.chainlab = chainlab
        self.run_choice = run_choice
        self.conn = campaign_db.open_campaign(db_path)
        self.campaign = campaign_db.campaign(self.conn)
        self.runs = campaign_db.runs(self.conn)
        self.trial_no = campaign_db.trial_numbers(self.campaign["initial_distances"])  # the paper's numbers
        self.trial_order = campaign_db.trial_order(self.campaign["initial_distances"])  # by distance: as listed
        self.variants = campaign_db.variants(self.conn)  # one, "default", without variants
        # Fig. 4, as store/fig4.sql defines it: its points, and per variant its cells and the best runs
        # of each group (also the default run of Figs. 1 and 3).
        self.fig4_layout = campaign_db.fig4_layout(self.conn)
        self.fig4_cells = {v["variant"]: campaign_db.fig4_cells(self.conn, v["variant"]) for v in self.variants}
        self.fig4_best = {v["variant"]: campaign_db.fig4_best_runs(self.conn, v["variant"]) for v in self.variants}
        self.fig4_ranked = {v["variant"]: campaign_db.fig4_ranked_runs(self.conn, v["variant"]) for v in self.variants}
        self.lines = []
        self.figures = []  # PNG files written

    def compares_variants(self):
        """Whether the campaign has more than one variant (a comparison section, a Fig. 4 and Figs. 3
        and 1 per variant)."""
        return len(self.variants) > 1

    def variant_title(self, v):
        """'variant 1 (sensor_back: model.back_sensor_x = 0.9)', for headings and sentences."""
        return f"variant {v} ({self.variants[v]['name']}: {settings_text(self.variants[v]) or 'sets nothing'})"

    # ----- the campaign table -------------------------------------------------------------------
    def campaign_section(self):
        c, runs = self.campaign, self.runs
        unit = c["budget_unit"]
        budget = (f"{c['budget_per_run']:,.0f} simulated steps per run" if unit == "steps"
                  else f"{c['budget_per_run']:,.0f} CPU seconds ({c['budget_per_run'] / 3600:.1f} h) per run")
        done = sum(1 for r in runs if r["status"] == "done")
        workers, _ = campaign_db.workers_seen(self.conn)
        L = self.lines
        L.append("## The campaign")
        L.append("")
        confirmed, self_confirmed, unconfirmed = campaign_db.verification_counts(self.conn)
        table(L, "campaign", ["campaign", "seed", "budget", "runs", "done", "evaluations", "CPU hours",
                              "simulated steps", "successes", "workers seen", "confirmed by two machines",
                              "self-confirmed (one machine)", "applied unconfirmed", "schema", "created"],
              [[c["name"], c["seed"], budget, len(runs), done, sum(r["evaluations"] for r in runs),
                fmt(sum(r["cpu_seconds_spent"] for r in runs) / 3600, 3), sum(r["steps_spent"] for r in runs),
                sum(r["successes"] for r in runs), workers, confirmed, self_confirmed, unconfirmed,
                campaign_db.schema_version(self.conn), c["created_at"]]])
        rows = []
        per_variant = self.compares_variants()
        for g, morphology, t, d0, v in self.groups(per_variant):
            group = [r for r in runs if r["regime"] == g and r["trial"] == t and (v is None or r["variant"] == v)]
            rows.append([f"{self.regime_label(g)} ({morphology})", self.trial_no[t]]
                        + ([f"{v} ({self.variants[v]['name']})"] if per_variant else [])
                        + [fmt(d0, 2), len(group),
                           sum(1 for r in group if r["status"] == "done"), sum(r["evaluations"] for r in group),
                           fmt(sum(r["cpu_seconds_spent"] for r in group) / 3600, 3),
                           sum(r["steps_spent"] for r in group), sum(r["successes"] for r in group),
                           fmt(max((r["target_distance"] for r in group), default=math.nan), 2),
                           sum(1 for r in group if r["successes"] > 0),
                           fmt(sum(r["target_distance"] - d0 for r in group) / len(group), 2) if group else "",
                           fmt(max((r["target_distance"] - d0 for r in group), default=math.nan), 2)])
        L.append("Trials are numbered as the paper numbers them where every initial distance is one of its seven "
                 "(trial k at d = 0.5 (k − 1) m). Beside the absolute performance (the furthest target), the runs "
                 "that ever succeeded and the distance the runs gained from their trial's start:")
        L.append("")
        table(L, "trials", ["regime", "trial"] + (["variant"] if per_variant else []) + [
            "initial distance (m)", "runs", "done", "evaluations", "CPU hours", "simulated steps", "successes",
            "furthest target (m)", "runs that ever succeeded", "mean gained (m)", "best gained (m)"], rows)
        if per_variant:
            self.variants_table()
        all_changes = campaign_db.campaign_changes(self.conn)
        changes = [c for c in all_changes if not campaign_db.is_setting_change(c)]
        for at, field, old, new in (c for c in all_changes if campaign_db.is_setting_change(c)):
            L.append(f"The master changed `{field}` from {old} to {new} at {at} (docs/verification.md).")
            L.append("")
        if changes:
            L.append("The campaign was grown after its creation (`chainlab grow`: exactly the campaign created with "
                     "the larger numbers, docs/config.md):")
            L.append("")
            table(L, "changes", ["when", "field", "from", "to"], [list(c) for c in changes])
        if done < len(runs):
            L.append(f"**The campaign is not finished**: {len(runs) - done} of {len(runs)} runs are still going; "
                     "their performance below is where they are now.")
            L.append("")
        missing = [name for name in ("quadruped", "hexapod") if name not in c["regimes"]]
        paper_trials = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
        absent = [d for d in paper_trials if not any(abs(d - x) < 1e-9 for x in c["initial_distances"])]
        if missing or absent:
            notes = []
            if missing:
                notes.append("regime " + " and ".join(f"'{m}'" for m in missing))
            if absent:
                notes.append("the trials at " + ", ".join(f"{d:.1f}" for d in absent) + " m")
            L.append("Compared with the paper's campaign (2 regimes x 7 trials x 100 runs), this one lacks "
                     + " and ".join(notes) + ": those parts of the figures are absent.")
            L.append("")

    def groups(self, per_variant):
        """(regime, morphology, trial, initial distance, variant) of every group in the order listed:
        regime, then trial by initial distance, and x variant if per_variant (else variant None: all
        of them)."""
        c = self.campaign
        return [(g, morphology, t, c["initial_distances"][t], v) for g, morphology in enumerate(c["regimes"])
                for t in self.trial_order
                for v in ([v["variant"] for v in self.variants] if per_variant else [None])]

    def variants_table(self):
        """The variants: what each sets (the variants table) and its runs."""
        L = self.lines
        L.append(f"The campaign compares {len(self.variants)} variants of the model's open choices "
                 "(docs/config.md, \"Variants\"): the same runs, with the same random numbers, in each.")
        L.append("")
        rows = []
        for v in self.variants:
            own = [r for r in self.runs if r["variant"] == v["variant"]]
            rows.append([v["variant"], v["name"], settings_text(v) or "nothing (the defaults)", len(own),
                         sum(1 for r in own if r["status"] == "done")])
        table(L, "variants", ["variant", "name", "sets", "runs", "done"], rows)

    # ----- Fig. 4 -----------------------------------------------------------------------------------
    def budget_points(self):
        """(x label, description) of Fig. 4's points (fig4_layout): the start and each CPU hour before
        the budget's end (CPU budgets of 2 h or more), or each 18th of the budget before its end."""
        layout = self.fig4_layout
        if layout["hourly"]:
            return ("CPU hours",
                    "The points are the start and each CPU hour of the run before its budget ends (the paper's "
                    "Fig. 4 shows the start to hour 17 of 18), then the end: each run's final performance.")
        unit = "simulated steps" if layout["budget_unit"] == "steps" else "CPU seconds, under 2 hours"
        return (f"share of the run's budget ({unit}), the equivalent of the paper's CPU hours",
                f"The budget is in {unit}, so the points are the start and each 18th of the budget before its "
                "end, labelled k/18 (the equivalent of the paper's hours 0 to 17 of 18), then the end: each "
                "run's final performance.")

    def reference_trial(self):
        """The trial the tests compare the others with: the one at d = 0.0 m (the paper's trial 1),
        else the nearest (the first listed)."""
        d = self.campaign["initial_distances"]
        return next((t for t in self.trial_order if abs(d[t]) < 1e-9), self.trial_order[0])

    def fig4_section(self):
        L = self.lines
        L.append("## Fig. 4: performance of the best runs per trial")
        L.append("")
        x_label, description = self.budget_points()
        L.append(description)
        L.append(f"Performance is read two ways (docs/fig4-plan.md, \"The measures\"): P, the furthest target (the "
                 "target distance, m: the ruled reading), and G, the distance gained (P minus the trial's initial "
                 f"distance d, m). Per regime and trial, the best {self.fig4_layout['best_fraction']:.0%} of the runs by "
                 "final performance (the paper's 30 of 100; rounded half up, at least one; ties by run id; the same "
                 "runs under P and G); mean ± standard error of the mean; (n=k) where fewer of those runs have "
                 "reached the point. Trials are listed by their initial distance d, whatever their order in the "
                 "config, and numbered as the paper numbers them where it can.")
        L.append("")
        if self.compares_variants():
            L.append("One Fig. 4 per variant: the best runs of a regime and trial are chosen among that variant's "
                     "runs alone (store/fig4.sql's views made of them, as the dashboard draws a variant's Fig. 4), and "
                     "the tests compare its trials. Variant 0's tables and figure have the names a campaign without "
                     "variants has; variant k's end in -variant-k.")
            L.append("")
        for v in self.variants:
            self.fig4_variant(v["variant"], x_label)

    def fig4_variant(self, v, x_label):
        """Variant v's Fig. 4: per regime its tables under P and G and its tests, and the figure."""
        L = self.lines
        labels = self.fig4_layout["labels"]
        level = "###"
        if self.compares_variants():
            L.append(f"### Fig. 4 of {self.variant_title(v)}")
            L.append("")
            level = "####"
        header = ["trial", "d (m)", "best runs", "run ids"] + labels
        panels = {m.key: [] for m in report_fig4.MEASURES}
        for g, morphology in enumerate(self.campaign["regimes"]):
            name = self.regime_label(g)
            title = f"{name}: {morphology}" + (f", {self.variants[v]['name']}" if self.compares_variants() else "")
            L.append(f"{level} {name[0].upper() + name[1:]} ({morphology})")
            L.append("")
            for m in report_fig4.MEASURES:
                trials_plot, rows = report_fig4.fig4_rows(self.fig4_cells[v], self.fig4_best[v], g, self.trial_order,
                                                          self.trial_no, self.campaign["initial_distances"], m,
                                                          len(labels))
                panels[m.key].append((title, trials_plot))
                if m.key != "P":
                    L.append(f"The same best runs under {m.key}, the {m.name} (m):")
                    L.append("")
                table(L, variant_name(f"fig4-regime-{g}" if m.key == "P" else f"fig4-gained-regime-{g}", v), header,
                      rows)
            self.fig4_tests(g, v)
        figure = variant_name("fig4.png", v)
        path = os.path.join(self.out, figure)
        report_figures.fig4(path, [(f"{m.key}: {m.name} (m)", panels[m.key]) for m in report_fig4.MEASURES], labels,
                            x_label)
        self.figures.append(path)
        L.append(f"![Fig. 4]({figure})")
        L.append("")

    def fig4_tests(self, g, v):
        """Regime g's tests of variant v (report_fig4.tests_section): the reference trial against each
        other, in the order they are listed."""
        L = self.lines
        if len(self.trial_order) < 2:
            L.append("Only one trial: no test of trial 1 against the others.")
            L.append("")
            return
        ref = self.reference_trial()
        d = self.campaign["initial_distances"]
        if abs(d[ref]) >= 1e-9:
            L.append(f"This campaign has no trial at d = 0.0 m (the paper's trial 1): the tests take trial "
                     f"{self.trial_no[ref]} (d = {d[ref]:.1f} m), the nearest, as the reference.")
            L.append("")
        name = self.regime_label(g) + (f", {self.variants[v]['name']}" if self.compares_variants() else "")
        report_fig4.tests_section(L, self.fig4_ranked[v], g, ref, [t for t in self.trial_order if t != ref],
                                  self.trial_no, d, name, self.fig4_layout["far_target_cm"],
                                  lambda table_id: variant_name(table_id, v))

    def regime_label(self, g):
        """'regime I' for the quadruped and 'regime II' for the hexapod, as in the paper (whatever the
        campaign's order), else 'regime 1', 'regime 2', ... (campaign_db.regime_names)."""
        return f"regime {campaign_db.regime_names(self.campaign['regimes'])[g]}"

    # ----- Fig. 3 and Fig. 1 ------------------------------------------------------------------------
    def chosen_runs(self):
        """The runs of Figs. 1 and 3, each as (run, why): the --run, or the best run of regime I,
        trial 1 of each variant."""
        if self.run_choice is not None:
            matches = [r for r in self.runs if r["run_id"] == self.run_choice]
            if not matches:
                raise campaign_db.CampaignDbError(
                    f"{self.db_path}: no run {self.run_choice} (runs 0 to {len(self.runs) - 1})")
            variant = (f", of {self.variant_title(matches[0]['variant'])}" if self.compares_variants() else "")
            return [(matches[0], f"run {self.run_choice} (chosen with --run){variant}")]
        return [self.best_run(v["variant"]) for v in self.variants]

    def best_run(self, v):
        """(run, why): the paper's sample run, the best of regime I (quadruped), trial 1 (d = 0.0 m),
        of variant v; where the campaign lacks either, its first regime or trial, said so."""
        regimes = self.campaign["regimes"]
        g = regimes.index("quadruped") if "quadruped" in regimes else 0
        t = self.reference_trial()
        best_id = self.fig4_best[v][(g, t)][0]["run_id"]  # the group's best run in Fig. 4 (fig4_best_runs)
        best = next(r for r in self.runs if r["run_id"] == best_id)
        d0 = self.campaign["initial_distances"][t]
        paper = regimes[g] == "quadruped" and abs(d0) < 1e-9
        of = f" of {self.variant_title(v)}" if self.compares_variants() else ""
        where = (f"the best run{of} of regime I, trial 1" if paper else
                 f"the best run{of} of {self.regime_label(g)} ({regimes[g]}), trial {self.trial_no[t]} "
                 f"(d = {d0:.1f} m), this campaign having no quadruped trial at d = 0.0 m")
        return best, f"run {best['run_id']}, {where} (final target distance {best['target_distance']:.2f} m)"

    def replay(self, run_id, seq, trace):
        command = [self.chainlab, "replay", "--db", self.db_path, "--run", str(run_id), "--success", str(seq),
                   "--trace", trace, "--json"]
        what = f"chainlab replay --run {run_id} --success {seq}"
        try:
            out = subprocess.run(command, capture_output=True, text=True, check=False, timeout=REPLAY_TIMEOUT_S)
        except subprocess.TimeoutExpired as e:
            raise RuntimeError(f"{what} did not finish within {REPLAY_TIMEOUT_S} s") from e
        if out.returncode < 0:
            raise RuntimeError(f"{what} was killed by signal {-out.returncode}")
        if out.returncode != 0:
            raise RuntimeError(f"{what} failed (exit status {out.returncode}): {out.stderr.strip()}")
        try:
            result = json.loads(out.stdout)
            result["fitness"], result["reproduced"], result["steps"], result["first_success_step"]
        except (ValueError, KeyError, TypeError) as e:
            raise RuntimeError(f"{what} printed no result this report understands: {out.stdout[:200]!r}") from e
        return result

    def fig3_and_fig1_sections(self, scratch):
        """Figs. 3 and 1 (and the gait) of each chosen run: its figures and tables carry its variant's
        names (variant_name)."""
        for run, why in self.chosen_runs():
            self.fig3_and_fig1_of(run, why, scratch)

    def fig3_and_fig1_of(self, run, why, scratch):
        L = self.lines
        run_id, v = run["run_id"], run["variant"]
        L.append(f"## Fig. 3: the fitness progression of {why}")
        L.append("")
        lineage = campaign_db.lineage(self.conn, run_id)
        reevaluations = campaign_db.reevaluations(self.conn, run_id)
        successes = campaign_db.successes(self.conn, run_id)
        if not lineage:
            L.append(f"Run {run_id} has not been evaluated yet: Figs. 1 and 3 need a run that has. "
                     f"No {variant_name('fig3ab.png', v)}, {variant_name('fig3-sensors.png', v)} or "
                     f"{variant_name('fig1.png', v)} was written.")
            L.append("")
            return
        max_cpu = max(e["cpu_seconds_spent"] for e in lineage + reevaluations)
        scale, unit = (3600.0, "h") if max_cpu >= 7200 else ((60.0, "min") if max_cpu >= 120 else (1.0, "s"))
        # The parent's fitness after each evaluation that changed it: adoptions and re-evaluations, in
        # evaluation order (steps_spent grows with every evaluation).
        points = sorted([(e["steps_spent"], e["cpu_seconds_spent"], e["fitness"]) for e in lineage] +
                        [(e["steps_spent"], e["cpu_seconds_spent"], e["fitness"]) for e in reevaluations])
        curve = [(cpu / scale, campaign_stats.cumulative_mutations(lineage, steps), fitness)
                 for steps, cpu, fitness in points]
        marks = campaign_stats.marked_successes(successes, run["initial_distance"])
        mark_rows, plot_marks = [], []
        previous = None
        for i, s in enumerate(marks):
            mutations = campaign_stats.cumulative_mutations(lineage, s["steps_spent"])
            plot_marks.append((s["cpu_seconds_spent"] / scale, mutations, f"{s['target_distance']:.1f} m"))
            mark_rows.append([chr(ord("c") + i) if i < 24 else str(i), fmt(s["target_distance"], 2), s["seq"],
                              s["generation"], fmt(s["cpu_seconds_spent"], 2), s["steps_spent"], mutations,
                              "" if previous is None else mutations - previous, fmt(s["fitness"])])
            previous = mutations
        schema_note = ("" if campaign_db.schema_version(self.conn) >= 2 else
                       " (a schema-1 database has no re-evaluations: the drops after each harden show only at the "
                       "next adoption)")
        L.append(f"Parent fitness after every adoption ({len(lineage)}) and every re-evaluation after a harden "
                 f"or ease ({len(reevaluations)}){schema_note}; "
                 f"x: CPU time in {unit} (a) and cumulative mutations, the genes replaced along the lineage (b). "
                 f"The run reached {run['target_distance']:.2f} m with {len(successes)} successes.")
        L.append("")
        figure = variant_name("fig3ab.png", v)
        path = os.path.join(self.out, figure)
        variant = f", {self.variants[v]['name']}" if self.compares_variants() else ""
        report_figures.fig3ab(path, f"run {run_id}: {run['morphology']}, trial {self.trial_no[run['trial']]} "
                                    f"(d = {run['initial_distance']:.1f} m){variant}", curve, plot_marks, unit)
        self.figures.append(path)
        L.append(f"![Fig. 3a, b]({figure})")
        L.append("")
        if not marks:
            L.append(f"Run {run_id} has no successes yet: nothing to mark, and no controller to re-evaluate for "
                     f"Figs. 3c–r or to draw for Fig. 1 (no {variant_name('fig3-sensors.png', v)} or "
                     f"{variant_name('fig1.png', v)} was written).")
            L.append("")
            return
        gaps = [int(r[7]) for r in mark_rows if r[7] != ""]
        mean_gap = (f"; on average {sum(gaps) / len(gaps):.1f} mutations separate one mark from the next "
                    "(the paper: 50 to 100)" if gaps else "")
        L.append(f"The first success at each {campaign_stats.MARK_STEP:.1f} m of target distance beyond the initial "
                 f"distance (the paper's 16 controllers at 0.0, 0.2, … 3.0 m). Mutations are the genes replaced in "
                 f"the children the run adopted (the lineage's replaced_* columns), counted from its random "
                 f"initial parent: rejected children do not count, as they leave no trace in the controller"
                 f"{mean_gap}.")
        L.append("")
        table(L, variant_name("fig3-marks", v), ["panel", "target distance (m)", "success seq", "generation", "CPU s",
                                                 "steps spent", "cumulative mutations", "since previous", "fitness"],
              mark_rows)
        self.fig3_sensors_section(run, marks, scratch)
        self.fig1_section(run, successes, scratch)

    def fig3_sensors_section(self, run, marks, scratch):
        L = self.lines
        v = run["variant"]
        L.append("## Fig. 3c–r: the sensors of those controllers")
        L.append("")
        panels, rows, gaits = [], [], []
        for i, s in enumerate(marks):
            trace = os.path.join(scratch, f"run-{run['run_id']}-success-{s['seq']}.csv")
            result = self.replay(run["run_id"], s["seq"], trace)
            header, trace_rows = trace_csv.read_trace(trace)
            times, series = trace_csv.time_series(trace_rows, [c for c, _, _ in report_figures.SENSOR_SERIES])
            panels.append((f"{s['target_distance']:.1f} m", times, series))
            feet = trace_csv.foot_contacts(header, trace_rows)
            if feet:
                gaits.append((f"{s['target_distance']:.1f} m", times, feet, [row["main_body_x"] for row in trace_rows]))
            rows.append([chr(ord("c") + i) if i < 24 else str(i), fmt(s["target_distance"], 2), s["seq"],
                         fmt(s["fitness"], 6), fmt(result["fitness"], 6), "yes" if result["reproduced"] else "NO",
                         result["first_success_step"], result["steps"]])
        figure = variant_name("fig3-sensors.png", v)
        path = os.path.join(self.out, figure)
        report_figures.fig3_sensors(path, panels)
        self.figures.append(path)
        L.append("Each controller re-evaluated from its genome in the database (`chainlab replay --success SEQ`), "
                 "in the environment it succeeded in. Blue: claw base rotation; black: distance sensor on the "
                 "back; red: left claw tip; green: right claw tip (touch sensors not shown).")
        L.append("")
        table(L, variant_name("fig3-replays", v), ["panel", "target distance (m)", "success seq", "recorded fitness",
                                  "re-evaluated fitness", "reproduced", "first success step", "steps"], rows)
        L.append(f"![Fig. 3c-r]({figure})")
        L.append("")
        self.gait_section(gaits, v)

    def gait_section(self, gaits, v):
        """The footfall pattern of the same controllers (of a run of variant v): does a controller walk
        (the paper: rhythmic gaits beyond ~1.4 m)?"""
        L = self.lines
        L.append("## Gait: the footfall of those controllers")
        L.append("")
        if not gaits:
            L.append(f"The replays' traces have no foot contacts (a chainlab before 0.2): no "
                     f"{variant_name('gait.png', v)} was written.")
            L.append("")
            return
        figure = variant_name("gait.png", v)
        path = os.path.join(self.out, figure)
        report_figures.gait(path, gaits)
        self.figures.append(path)
        L.append("The same re-evaluations as Fig. 3c–r: a bar where a foot is on the ground (from the simulator's "
                 "contacts), the main body's forward position in red. Feet that leave the ground and land ahead, "
                 "in turn, are steps; all bars full is a robot standing (or lifting) in place.")
        L.append("")
        rows = []
        for i, (title, times, feet, forward) in enumerate(gaits):
            rows.append([chr(ord("c") + i) if i < 24 else str(i), title,
                         ", ".join(f"{label.replace('_', ' ')} {100 * sum(down) / len(down):.0f}%" for label, down in feet),
                         sum(sum(1 for a, b in zip(down, down[1:]) if a and not b) for _, down in feet),
                         fmt(forward[-1] - forward[0], 3)])
        table(L, variant_name("gait", v), ["panel", "target distance", "share of steps on the ground",
                                           "lift-offs (all feet)", "forward displacement (m)"], rows)
        L.append(f"![Gait]({figure})")
        L.append("")

    def fig1_section(self, run, successes, scratch):
        L = self.lines
        v = run["variant"]
        furthest = successes[-1]
        L.append(f"## Fig. 1: the furthest success of run {run['run_id']} ({furthest['target_distance']:.2f} m)")
        L.append("")
        trace = os.path.join(scratch, f"run-{run['run_id']}-fig1.csv")
        result = self.replay(run["run_id"], furthest["seq"], trace)
        last = max(0, result["steps"] - 1)
        steps = filmstrip_steps(last)
        figure = variant_name("fig1.png", v)
        path = os.path.join(self.out, figure)
        render = os.path.join(os.path.dirname(os.path.abspath(__file__)), "render_robot.py")
        try:
            out = subprocess.run([sys.executable, render, "--trace", trace, "--steps", ",".join(map(str, steps)),
                                  "--out", path, "--chainlab", self.chainlab, "--dpi", "80"],
                                 capture_output=True, text=True, check=False, timeout=REPLAY_TIMEOUT_S)
        except subprocess.TimeoutExpired as e:
            raise RuntimeError(f"render_robot.py did not finish within {REPLAY_TIMEOUT_S} s") from e
        if out.returncode != 0:
            raise RuntimeError(f"render_robot.py failed (exit status {out.returncode}): {out.stderr.strip()}")
        self.figures.append(path)
        L.append(f"Success {furthest['seq']} re-evaluated (fitness {result['fitness']:.6f}, recorded "
                 f"{furthest['fitness']:.6f}; first success at step {result['first_success_step']}), frames at steps "
                 + ", ".join(map(str, steps)) + " (0.005 s each).")
        L.append("")
        table(L, variant_name("fig1", v),
              ["run", "success seq", "target distance (m)", "frames (steps)", "first success step"],
              [[run["run_id"], furthest["seq"], fmt(furthest["target_distance"], 2), " ".join(map(str, steps)),
                result["first_success_step"]]])
        L.append(f"![Fig. 1]({figure})")
        L.append("")

    # ----- the whole report ---------------------------------------------------------------------------
    def write(self):
        os.makedirs(self.out, exist_ok=True)
        for name in os.listdir(self.out):  # an earlier report's files must not pass for this one's
            if name in OUTPUTS or VARIANT_OUTPUT.fullmatch(name):
                os.remove(os.path.join(self.out, name))
        c = self.campaign
        self.lines = [f"# Campaign report: {c['name']}", "",
                      f"From `{os.path.basename(self.db_path)}` (`chainlab report --db {os.path.basename(self.db_path)} "
                      f"--out DIR`), {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}. "
                      "Every number below is read from the database; the tables are the data behind the figures.",
                      ""]
        self.campaign_section()
        self.fig4_section()
        if self.compares_variants():
            self.figures.append(report_comparison.section(self.lines, c, self.runs, self.variants, self.trial_no,
                                                          self.trial_order, self.regime_label, self.out))
        scratch = tempfile.mkdtemp(prefix="chainlab-report-")
        try:
            self.fig3_and_fig1_sections(scratch)
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
        with open(os.path.join(self.out, "report.md"), "w") as f:
            f.write("\n".join(self.lines))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--db", required=True, help="the campaign database")
    ap.add_argument("--out", required=True, help="folder for report.md and the figures")
    ap.add_argument("--chainlab", help="the chainlab executable (default: on PATH)")
    ap.add_argument("--run", type=int, help="the run of Figs. 1 and 3 (default: the best of regime I, trial 1)")
    args = ap.parse_args(argv)
    try:
        report = Report(args.db, args.out, find_chainlab(args.chainlab), args.run)
        report.write()
    except campaign_db.CampaignDbError as e:
        print(f"chainlab report: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # e.g. an --out folder that cannot be written
        print(f"chainlab report: error: {e}", file=sys.stderr)
        return 2
    except RuntimeError as e:  # a re-evaluation or a rendering failed
        print(f"chainlab report: error: {e}", file=sys.stderr)
        return 1
    print(f"chainlab report: wrote {os.path.join(args.out, 'report.md')} and {len(report.figures)} figures: "
          + ", ".join(os.path.basename(p) for p in report.figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
