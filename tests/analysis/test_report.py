#!/usr/bin/python3
"""End-to-end test of `chainlab report` and `chainlab replay` (standard library unittest).

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_report.py' -v

Runs two small real campaigns with `chainlab run` (master and two local workers), writes their
reports, and checks every number in the report's tables against the same quantity computed here
by direct SQL on the database (and, for the t-tests, by Welch's formula written out here). Needs
Debian's python3 with numpy, scipy and matplotlib, and CHAINLAB_BINARY (ctest sets it; without it
those tests are skipped, saying so). Fig4OfAHandMadeDatabase needs no chainlab: it checks
campaign_db's reading of store/fig4.sql's views on a database made here.
"""

import math
import os
import random
import re
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

from analysis_path import ROOT  # (and analysis/ on sys.path)
import campaign_db  # noqa: E402
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SHARES = 18

# Both regimes, two trials, 7 runs each (so the best 30 % is 2 runs, and the t-test is defined);
# trial 1 reaches beyond 0.2 m within the budget (two marked successes), trial 2 does not succeed.
CAMPAIGN = """
[campaign]
name = "report-test"
seed = 5
regimes = ["quadruped", "hexapod"]
initial_distances = [0.0, 0.5]
runs_per_trial = 7
[budget]
unit = "steps"
per_run = 14000
"""

# One regime, one trial far away, a CPU budget too small for any success (and under 2 hours, so
# Fig. 4 uses 18ths of it).
NO_SUCCESS = """
[campaign]
name = "report-no-success"
seed = 6
regimes = ["hexapod"]
initial_distances = [3.0]
runs_per_trial = 3
[budget]
unit = "cpu_seconds"
per_run = 0.2
"""


def chainlab():
    binary = os.environ.get("CHAINLAB_BINARY")
    if not binary:
        raise unittest.SkipTest("CHAINLAB_BINARY is not set")
    return binary


def run_campaign(directory, name, toml):
    config = os.path.join(directory, name + ".toml")
    with open(config, "w") as f:
        f.write(toml)
    db = os.path.join(directory, name + ".db")
    subprocess.run([chainlab(), "run", "--db", db, "--config", config, "-j", "2", "-q"], check=True, timeout=300,
                   stdout=subprocess.DEVNULL)
    return db


def report(db, out, *extra):
    return subprocess.run([chainlab(), "report", "--db", db, "--out", out, *extra], capture_output=True, text=True,
                          timeout=300)


def open_report(cls, prefix, make_db):
    """Fixture of a report test class: a temporary folder (cls.dir), the database make_db(cls.dir)
    returns (cls.db, also opened as cls.sql), its report written (cls.out, cls.result) and read
    (cls.markdown, its tables by id as cls.tables). close_report(cls) undoes it."""
    cls.dir = tempfile.mkdtemp(prefix=prefix)
    cls.db = make_db(cls.dir)
    cls.out = os.path.join(cls.dir, "report")
    cls.result = report(cls.db, cls.out)
    cls.sql = sqlite3.connect(cls.db)
    with open(os.path.join(cls.out, "report.md")) as f:
        cls.markdown = f.read()
    cls.tables = tables(cls.markdown)


def close_report(cls):
    cls.sql.close()
    shutil.rmtree(cls.dir, ignore_errors=True)


def tables(markdown):
    """{table id: [row cells]} of the report's tables (each follows a '<!-- table: ID -->' line)."""
    result, current, lines = {}, None, markdown.splitlines()
    for line in lines:
        m = re.match(r"<!-- table: (\S+) -->", line)
        if m:
            current = m.group(1)
            result[current] = []
            continue
        if current is None:
            continue
        if not line.startswith("|"):
            current = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if all(set(c) <= {"-"} for c in cells):
            continue
        result[current].append(cells)
    return {k: v[1:] for k, v in result.items()}  # drop the header rows


def mean_se_formula(values):
    n = len(values)
    mean = sum(values) / n
    se = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1) / n) if n > 1 else math.nan
    return mean, se


def welch_formula(a, b):
    """Welch's t and two-sided p (Welch-Satterthwaite degrees of freedom), written out."""
    from scipy.stats import t as student_t
    ma, va = sum(a) / len(a), sum((x - sum(a) / len(a)) ** 2 for x in a) / (len(a) - 1)
    mb, vb = sum(b) / len(b), sum((x - sum(b) / len(b)) ** 2 for x in b) / (len(b) - 1)
    se2 = va / len(a) + vb / len(b)
    t = (ma - mb) / math.sqrt(se2)
    df = se2 ** 2 / ((va / len(a)) ** 2 / (len(a) - 1) + (vb / len(b)) ** 2 / (len(b) - 1))
    return t, 2 * student_t.sf(abs(t), df)


def parse_mean_se(cell):
    m = re.match(r"(\S+) ± (\S+)", cell)
    return float(m.group(1)), (math.nan if m.group(2) == "n/a" else float(m.group(2)))


class ReportOfASmallCampaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        open_report(cls, "chainlab-report-test-", lambda d: run_campaign(d, "small", CAMPAIGN))

    @classmethod
    def tearDownClass(cls):
        close_report(cls)

    def q(self, query, *args):
        return self.sql.execute(query, args).fetchall()

    def test_the_report_runs_and_writes_every_figure(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        for name in ("fig4.png", "fig3ab.png", "fig3-sensors.png", "gait.png", "fig1.png"):
            path = os.path.join(self.out, name)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), PNG_MAGIC, name)
            self.assertGreater(os.path.getsize(path), 10000, name)
            self.assertIn(f"]({name})", self.markdown)
        # Without variants: nothing to compare, and no figure of a variant.
        self.assertNotIn("## Variants compared", self.markdown)
        self.assertEqual([n for n in os.listdir(self.out) if "variant" in n or n == "comparison.png"], [])

    def test_campaign_tables_equal_sql(self):
        (row,) = self.tables["campaign"]
        runs, evaluations, steps, successes = self.q(
            "SELECT count(*), sum(evaluations), sum(steps_spent), sum(successes) FROM runs")[0]
        self.assertEqual(int(row[3]), runs)
        self.assertEqual(int(row[5]), evaluations)
        self.assertEqual(int(row[7]), steps)
        self.assertEqual(int(row[8]), successes)
        self.assertEqual(int(row[4]), self.q("SELECT count(*) FROM runs WHERE status = 'done'")[0][0])
        confirmed, self_confirmed, unconfirmed = self.q(
            "SELECT sum(results_verified), sum(results_self_confirmed), sum(results_unconfirmed) FROM workers")[0]
        self.assertEqual([int(row[10]), int(row[11]), int(row[12])], [confirmed, self_confirmed, unconfirmed])
        self.assertGreater(self_confirmed + unconfirmed, 0, "the test campaign's verification counts are all 0")
        trials = self.tables["trials"]
        self.assertEqual(len(trials), 4)
        for cells in trials:
            regime = 0 if cells[0] == "regime I (quadruped)" else 1  # the campaign lists the quadruped first
            trial = int(cells[1]) - 1
            n, ev, st, su, furthest = self.q(
                "SELECT count(*), sum(evaluations), sum(steps_spent), sum(successes), max(target_distance) "
                "FROM runs WHERE regime = ? AND trial = ?", regime, trial)[0]
            self.assertEqual([int(cells[3]), int(cells[5]), int(cells[7]), int(cells[8])], [n, ev, st, su], cells)
            self.assertAlmostEqual(float(cells[9]), furthest, places=2)
            ever, mean_gain, best_gain = self.q(
                "SELECT sum(successes > 0), avg(target_distance - initial_distance), "
                "max(target_distance - initial_distance) FROM runs WHERE regime = ? AND trial = ?", regime, trial)[0]
            self.assertEqual(int(cells[10]), ever, cells)
            self.assertAlmostEqual(float(cells[11]), mean_gain, places=2)
            self.assertAlmostEqual(float(cells[12]), best_gain, places=2)
        self.assertGreater(successes, 0, "the test campaign should have successes")

    def best(self, regime, trial):
        n = self.q("SELECT count(*) FROM runs WHERE regime = ? AND trial = ?", regime, trial)[0][0]
        k = max(1, math.floor(0.3 * n + 0.5))
        return [r[0] for r in self.q("SELECT run_id FROM runs WHERE regime = ? AND trial = ? "
                                     "ORDER BY target_distance DESC, run_id LIMIT ?", regime, trial, k)]

    def performance_at_share(self, run_id, share):
        """From the successes (each moved the target one harden_distance further), not through the
        scaffold events the report's view reads."""
        budget = self.q("SELECT budget_per_run FROM campaign")[0][0]
        initial, = self.q("SELECT initial_distance FROM runs WHERE run_id = ?", run_id)[0]
        successes = self.q("SELECT count(*) FROM successes WHERE run_id = ? AND steps_spent <= ?", run_id,
                           share * budget / SHARES)[0][0]
        return initial + 0.01 * successes

    def test_fig4_means_and_errors_equal_sql(self):
        for regime in (0, 1):
            rows = self.tables[f"fig4-regime-{regime}"]
            self.assertEqual(len(rows), 2)
            for cells in rows:
                trial = int(cells[0]) - 1
                best = self.best(regime, trial)
                self.assertEqual(len(best), 2)
                self.assertEqual(cells[3].split(), [str(r) for r in best])
                self.assertEqual(len(cells), 4 + SHARES + 1)  # shares 0..17, then the end
                for share in range(SHARES):
                    mean, se = mean_se_formula([self.performance_at_share(r, share) for r in best])
                    got_mean, got_se = parse_mean_se(cells[4 + share])
                    self.assertAlmostEqual(got_mean, mean, places=4, msg=(regime, trial, share))
                    self.assertAlmostEqual(got_se, se, places=4, msg=(regime, trial, share))
                # The end is the runs' final performance: every success counted.
                mean, se = mean_se_formula([self.performance_at_share(r, 10 ** 9) for r in best])
                self.assertAlmostEqual(parse_mean_se(cells[-1])[0], mean, places=4)
                self.assertAlmostEqual(parse_mean_se(cells[-1])[1], se, places=4)
                finals = [self.q("SELECT target_distance FROM runs WHERE run_id = ?", r)[0][0] for r in best]
                self.assertAlmostEqual(parse_mean_se(cells[-1])[0], sum(finals) / len(finals), places=4)

    def test_fig4_hourly_points_of_a_cpu_budget_equal_sql(self):
        # The same campaign read as if it had a CPU-seconds budget of several hours: every CPU time
        # scaled so that the longest run spent about 5.5 h (the hourly path of the paper's preset).
        db = os.path.join(self.dir, "hourly.db")
        shutil.copy(self.db, db)
        with sqlite3.connect(db) as sql:
            longest = sql.execute("SELECT max(cpu_seconds_spent) FROM runs").fetchone()[0]
            scale = 5.5 * 3600 / longest
            for table in ("runs", "lineage", "scaffold_events", "successes", "reevaluations"):
                sql.execute(f"UPDATE {table} SET cpu_seconds_spent = cpu_seconds_spent * ?", (scale,))
            sql.execute("UPDATE campaign SET budget_unit = 'cpu_seconds', budget_per_run = ?", (5.0 * 3600,))
        out = os.path.join(self.dir, "report-hourly")
        result = report(db, out)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "report.md")) as f:
            markdown = f.read()
        self.assertIn("each CPU hour of the run", markdown)
        sql = sqlite3.connect(db)
        try:
            for regime in (0, 1):
                for cells in tables(markdown)[f"fig4-regime-{regime}"]:
                    best = [int(r) for r in cells[3].split()]
                    self.assertEqual(len(cells), 4 + 5 + 1)  # start, 1 h .. 4 h, end
                    for hour in range(5):
                        values = []
                        for r in best:
                            initial, spent = sql.execute(
                                "SELECT initial_distance, cpu_seconds_spent FROM runs WHERE run_id = ?", (r,)).fetchone()
                            if spent < hour * 3600:
                                continue  # the run never reached this hour
                            n = sql.execute("SELECT count(*) FROM successes WHERE run_id = ? AND cpu_seconds_spent <= ?",
                                            (r, hour * 3600.0)).fetchone()[0]
                            values.append(initial + 0.01 * n)
                        if not values:
                            self.assertTrue(cells[4 + hour].startswith("n/a ± n/a (n=0)"), cells)
                            continue
                        mean, se = mean_se_formula(values)
                        got_mean, got_se = parse_mean_se(cells[4 + hour])
                        self.assertAlmostEqual(got_mean, mean, places=4, msg=(regime, cells[0], hour))
                        if not math.isnan(se):
                            self.assertAlmostEqual(got_se, se, places=4, msg=(regime, cells[0], hour))
                        self.assertEqual(f"(n={len(values)})" in cells[4 + hour], len(values) != len(best))
        finally:
            sql.close()

    def test_welch_p_values_equal_the_formula_on_sql(self):
        defined = 0
        for regime in (0, 1):
            (cells,) = self.tables[f"welch-regime-{regime}"]
            a = [self.q("SELECT target_distance FROM runs WHERE run_id = ?", r)[0][0] for r in self.best(regime, 0)]
            b = [self.q("SELECT target_distance FROM runs WHERE run_id = ?", r)[0][0] for r in self.best(regime, 1)]
            self.assertAlmostEqual(float(cells[1]), sum(a) / len(a), places=4)
            self.assertAlmostEqual(float(cells[2]), sum(b) / len(b), places=4)
            if len(set(a)) == 1 and len(set(b)) == 1:
                self.assertEqual(cells[4], "n/a")
                continue
            t, p = welch_formula(a, b)
            self.assertAlmostEqual(float(cells[3]), t, places=3)
            self.assertAlmostEqual(float(cells[4]), p, delta=max(1e-12, 1e-3 * p))
            defined += 1
        self.assertGreater(defined, 0, "the test campaign should give at least one defined t-test")

    def test_fig3_marks_equal_sql(self):
        run_id = self.best(0, 0)[0]
        self.assertIn(f"run {run_id}, the best run of regime I, trial 1 ", self.markdown)
        marks = self.tables["fig3-marks"]
        self.assertGreaterEqual(len(marks), 2, "the test campaign's best run should pass 0.2 m")
        for k, cells in enumerate(marks):
            # The first success at or beyond k * 0.2 m.
            seq, distance, generation, steps = self.q(
                "SELECT seq, target_distance, generation, steps_spent FROM successes WHERE run_id = ? AND "
                "target_distance >= ? - 1e-6 ORDER BY seq LIMIT 1", run_id, 0.2 * k)[0]
            self.assertEqual(int(cells[2]), seq)
            self.assertAlmostEqual(float(cells[1]), distance, places=2)
            self.assertEqual(int(cells[3]), generation)
            self.assertEqual(int(cells[5]), steps)
            mutations = self.q("SELECT coalesce(sum(replaced_tau + replaced_w + replaced_theta + replaced_n), 0) "
                               "FROM lineage WHERE run_id = ? AND ordinal > 0 AND steps_spent <= ?", run_id, steps)[0][0]
            self.assertEqual(int(cells[6]), mutations)

    def test_fig3_sensor_replays_reproduce_the_recorded_fitness(self):
        rows = self.tables["fig3-replays"]
        self.assertEqual(len(rows), len(self.tables["fig3-marks"]))
        run_id = self.best(0, 0)[0]
        for cells in rows:
            fitness = self.q("SELECT fitness FROM successes WHERE run_id = ? AND seq = ?", run_id, int(cells[2]))[0][0]
            self.assertAlmostEqual(float(cells[3]), fitness, places=6)
            self.assertEqual(cells[4], cells[3])
            self.assertEqual(cells[5], "yes")

    def test_the_gait_table_is_one_row_per_fig3_controller_with_every_foot(self):
        rows = self.tables["gait"]
        self.assertEqual(len(rows), len(self.tables["fig3-marks"]))
        run_id = self.best(0, 0)[0]
        legs = 4 if self.q("SELECT morphology FROM runs WHERE run_id = ?", run_id)[0][0] == "quadruped" else 6
        for cells in rows:
            shares = cells[2].split(", ")
            self.assertEqual(len(shares), legs, cells)
            for share in shares:
                self.assertTrue(0 <= int(share.rsplit(" ", 1)[1].rstrip("%")) <= 100, share)

    def test_fig1_is_the_furthest_success(self):
        (cells,) = self.tables["fig1"]
        run_id = self.best(0, 0)[0]
        seq, distance = self.q("SELECT seq, target_distance FROM successes WHERE run_id = ? ORDER BY seq DESC LIMIT 1",
                               run_id)[0]
        self.assertEqual(int(cells[0]), run_id)
        self.assertEqual(int(cells[1]), seq)
        self.assertAlmostEqual(float(cells[2]), distance, places=2)
        self.assertEqual(len(cells[3].split()), 7)

    def test_another_run_can_be_chosen(self):
        run_id = self.best(1, 0)[0]
        out = os.path.join(self.dir, "report-run")
        result = report(self.db, out, "--run", str(run_id))
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "report.md")) as f:
            self.assertIn(f"run {run_id} (chosen with --run)", f.read())

    def test_replay_of_a_lineage_entry_with_frames(self):
        run_id = self.best(0, 0)[0]
        generation, ordinal, fitness = self.q(
            "SELECT generation, ordinal, fitness FROM lineage WHERE run_id = ? AND ordinal = 5", run_id)[0]
        trace = os.path.join(self.dir, "replay.csv")
        frames = os.path.join(self.dir, "frames")
        result = subprocess.run([chainlab(), "replay", "--db", self.db, "--run", str(run_id), "--generation",
                                 str(generation), "--trace", trace, "--frames", frames, "--frame-every", "50"],
                                capture_output=True, text=True, timeout=120)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn(f"lineage entry {ordinal}", result.stdout)
        self.assertIn(f"recorded {fitness:.6f}: reproduced exactly", result.stdout)
        with open(trace) as f:
            self.assertTrue(f.readline().startswith("step,time,"))
        pngs = sorted(os.listdir(frames))
        self.assertGreaterEqual(len(pngs), 2)
        with open(os.path.join(frames, pngs[0]), "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC)

    def test_replay_errors_name_what_is_missing(self):
        result = subprocess.run([chainlab(), "replay", "--db", self.db, "--run", "999"], capture_output=True,
                                text=True, timeout=60)
        self.assertEqual(result.returncode, 2)
        self.assertIn("no run 999", result.stderr)
        result = subprocess.run([chainlab(), "replay", "--db", self.db, "--run", "0", "--success", "100000"],
                                capture_output=True, text=True, timeout=60)
        self.assertEqual(result.returncode, 2)
        self.assertIn("no success 100000", result.stderr)


class ReportOfACampaignWithoutSuccesses(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="chainlab-report-test-")
        cls.db = run_campaign(cls.dir, "none", NO_SUCCESS)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_the_report_says_what_it_cannot_draw(self):
        with sqlite3.connect(self.db) as sql:
            self.assertEqual(sql.execute("SELECT count(*) FROM successes").fetchone()[0], 0)
        out = os.path.join(self.dir, "report")
        os.makedirs(out)
        with open(os.path.join(out, "fig1.png"), "wb") as f:  # an earlier report's figure
            f.write(PNG_MAGIC)
        result = report(self.db, out)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "report.md")) as f:
            markdown = f.read()
        self.assertIn("no successes yet", markdown)
        self.assertIn("Only one trial: no t-test", markdown)
        self.assertIn("Regime II (hexapod)", markdown)  # the paper's numbering, whatever the campaign's order
        self.assertIn("this campaign having no quadruped trial at d = 0.0 m", markdown)
        self.assertIn("lacks regime 'quadruped'", markdown)
        self.assertIn("the trials at 0.0, 0.5, 1.0, 1.5, 2.0, 2.5 m", markdown)
        self.assertIn("The budget is in CPU seconds, under 2 hours", markdown)
        (row,) = tables(markdown)["fig4-regime-0"]
        self.assertEqual(len(row), 4 + SHARES + 1)
        self.assertTrue(all(cell.startswith("3.0000 ± ") for cell in row[4:]), row)
        self.assertTrue(row[-1].startswith("3.0000 ± "), row)
        self.assertTrue(os.path.exists(os.path.join(out, "fig4.png")))
        self.assertTrue(os.path.exists(os.path.join(out, "fig3ab.png")))
        self.assertFalse(os.path.exists(os.path.join(out, "fig1.png")))
        self.assertFalse(os.path.exists(os.path.join(out, "fig3-sensors.png")))


    def test_unwritable_out_is_a_clear_error(self):
        db = self.db
        with tempfile.TemporaryDirectory() as d:
            blocker = os.path.join(d, "a-file")
            with open(blocker, "w") as f:
                f.write("x")
            result = report(db, os.path.join(blocker, "out"))
            self.assertEqual(result.returncode, 2, result.stderr)
            self.assertIn("a-file", result.stderr)

    def test_a_path_with_uri_characters_is_opened_read_only(self):
        db = self.db
        with tempfile.TemporaryDirectory() as d:
            odd = os.path.join(d, "odd#name?x=1%.db")
            shutil.copy(db, odd)
            result = report(odd, os.path.join(d, "out"))
            self.assertEqual(result.returncode, 0, result.stderr)
            # Nothing was made under a name cut at '#' or '?' (SQLite's own -wal/-shm files aside).
            self.assertEqual([n for n in os.listdir(d) if not n.startswith(os.path.basename(odd))], ["out"])


class ReportRefusesWhatIsNotACampaign(unittest.TestCase):
    def test_foreign_and_corrupt_files(self):
        with tempfile.TemporaryDirectory() as d:
            foreign = os.path.join(d, "foreign.db")
            with sqlite3.connect(foreign) as sql:
                sql.execute("CREATE TABLE t (x)")
            garbage = os.path.join(d, "garbage.db")
            with open(garbage, "wb") as f:
                f.write(os.urandom(4096))
            for path, words in ((foreign, "another application"), (garbage, "not an SQLite database"),
                                (os.path.join(d, "missing.db"), "no such file")):
                result = report(path, os.path.join(d, "out"))
                self.assertEqual(result.returncode, 2, path)
                self.assertIn(path, result.stderr)
                self.assertIn(words, result.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "out", "report.md")))


# What store/fig4.sql reads: the schema of version 1 (the campaign, runs and scaffold_events tables
# and the two run_performance_* views have not changed since), read from store/schema.cc's
# kSchemaV1 so that the schema is written once.
def schema_v1_ddl():
    source = os.path.join(ROOT, "store", "schema.cc")
    with open(source, encoding="utf-8") as f:
        match = re.search(r'kSchemaV1 = R"sql\((.*?)\)sql"', f.read(), re.S)
    if match is None:
        raise AssertionError(f"{source}: no kSchemaV1 raw string")
    return match.group(1)


FIG4_DDL = schema_v1_ddl()


class Fig4OfAHandMadeDatabase(unittest.TestCase):
    """campaign_db's fig4_* functions (store/fig4.sql's views) against the rules written out here:
    the best 30 % rounded half up, at least one, ties by run id; a run counts at a point once it has
    spent that much, with its target distance after the last harden at or under that spend."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="chainlab-fig4-test-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def database(self, unit, budget, runs, hardens=()):
        """A database with `runs` (regime, trial, initial distance, target distance, status, steps
        spent, CPU s spent; run ids in order) and `hardens` (run id, steps spent, CPU s spent,
        distance after), opened read-only."""
        path = os.path.join(self.dir, f"fig4-{len(os.listdir(self.dir))}.db")
        with sqlite3.connect(path) as sql:
            sql.executescript(FIG4_DDL)
            sql.execute("INSERT INTO campaign VALUES (1, 'fig4-test', '', 1, ?, ?, ?, '', '', 1, '')",
                        (unit, budget, len(runs)))
            for run_id, (regime, trial, d0, distance, status, steps, cpu) in enumerate(runs):
                sql.execute("INSERT INTO runs VALUES (?, ?, 'quadruped', ?, ?, 0, 0, ?, NULL, 0, ?, 100, 0, 0, 0, "
                            "?, ?, 0, 0, 0, '', 0)", (run_id, regime, trial, d0, status, distance, steps, cpu))
            for seq, (run_id, steps, cpu, after) in enumerate(hardens):
                sql.execute("INSERT INTO scaffold_events VALUES (?, ?, 'harden', 0, 0, ?, 100, 100, 0, ?, ?)",
                            (run_id, seq, after, steps, cpu))
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        self.addCleanup(conn.close)
        return conn

    def test_the_best_runs_are_30_percent_rounded_half_up_ties_by_run_id(self):
        runs = []
        for trial, n in enumerate(range(1, 8)):  # groups of 1 .. 7 runs, distances falling, two ties
            runs += [(0, trial, 0.0, [0.5, 0.7, 0.7, 0.2, 0.9, 0.1, 0.3][k], "done", 10, 1.0) for k in range(n)]
        conn = self.database("steps", 1800, runs)
        best = campaign_db.fig4_best_runs(conn)
        cells = campaign_db.fig4_cells(conn)
        first = 0
        for trial, n in enumerate(range(1, 8)):
            ids = list(range(first, first + n))
            first += n
            k = max(1, math.floor(0.3 * n + 0.5))
            expected = sorted(ids, key=lambda r: (-runs[r][3], r))[:k]
            self.assertEqual([r["run_id"] for r in best[(0, trial)]], expected, n)
            self.assertEqual([r["target_distance"] for r in best[(0, trial)]], [runs[r][3] for r in expected])
            self.assertEqual({(c["runs"], c["best_runs"]) for c in cells[(0, trial)]}, {(n, k)})
        self.assertEqual([len(best[(0, t)]) for t in range(7)], [1, 1, 1, 1, 2, 2, 2])
        self.assertEqual([r["run_id"] for r in best[(0, 6)]], [25, 22])  # 0.9, then the lower of the 0.7s

    def test_cells_of_a_step_budget_equal_the_rule(self):
        # Budget 1800 steps: share k is k * 100 steps. Group (0, 0): runs 0 and 1 are the best 2 of 5;
        # run 1 stopped at 1000 steps. Group (0, 1): run 5 alone, stopped at 50 steps.
        runs = [(0, 0, 1.0, 1.05, "done", 1800, 9.0), (0, 0, 1.0, 1.04, "running", 1000, 5.0),
                (0, 0, 1.0, 1.0, "done", 1800, 9.0), (0, 0, 1.0, 1.01, "done", 1800, 9.0),
                (0, 0, 1.0, 1.0, "done", 1800, 9.0), (0, 1, 2.0, 2.0, "running", 50, 0.1)]
        hardens = [(0, 150, 1.0, 1.01), (1, 300, 2.0, 1.02), (3, 400, 2.0, 1.01), (1, 900, 4.0, 1.04),
                   (0, 950, 5.0, 1.03), (0, 1750, 8.0, 1.05)]
        conn = self.database("steps", 1800, runs, hardens)
        layout = campaign_db.fig4_layout(conn)
        self.assertEqual((layout["best_fraction"], layout["hourly"], layout["points"]), (0.3, False, 18))
        self.assertEqual(layout["labels"], [f"{k}/18" for k in range(18)] + ["end"])
        cells = campaign_db.fig4_cells(conn)

        def value(run_id, steps):
            after = [a for r, s, _, a in hardens if r == run_id and s <= steps]
            return after[-1] if after else runs[run_id][2]

        for k in range(18):
            values = [value(r, k * 100) for r in (0, 1) if k * 100 <= runs[r][5]]
            cell = cells[(0, 0)][k]
            self.assertEqual((cell["label"], cell["n"], cell["not_done"]), (f"{k}/18", len(values), 0))
            mean, se = mean_se_formula(values)
            self.assertAlmostEqual(cell["mean"], mean, places=12)
            if math.isnan(se):
                self.assertTrue(math.isnan(cell["se"]), (k, cell))
            else:
                self.assertAlmostEqual(cell["se"], se, places=12)
            lone = cells[(0, 1)][k]
            self.assertEqual(lone["n"], 1 if k == 0 else 0)
            self.assertTrue(math.isnan(lone["se"]))
            if k == 0:
                self.assertEqual(lone["mean"], 2.0)
            else:
                self.assertTrue(math.isnan(lone["mean"]), (k, lone))
        end = cells[(0, 0)][18]
        self.assertEqual((end["label"], end["n"], end["not_done"]), ("end", 2, 1))
        self.assertAlmostEqual(end["mean"], (1.05 + 1.04) / 2, places=12)
        self.assertAlmostEqual(end["se"], mean_se_formula([1.05, 1.04])[1], places=12)
        self.assertEqual((cells[(0, 1)][18]["n"], cells[(0, 1)][18]["mean"], cells[(0, 1)][18]["not_done"]),
                         (1, 2.0, 1))
        self.assertNotIn((0, 2), cells)  # no runs, no cells

    def test_hourly_points_of_a_cpu_budget_of_2_hours_or_more(self):
        runs = [(0, 0, 0.0, 0.03, "done", 100, 3.5 * 3600), (0, 0, 0.0, 0.02, "done", 100, 1.5 * 3600)] + [
            (0, 0, 0.0, 0.0, "done", 100, 3.5 * 3600)] * 3
        hardens = [(0, 10, 1800.0, 0.01), (1, 20, 3600.0, 0.02), (0, 30, 7300.0, 0.03)]
        conn = self.database("cpu_seconds", 3.5 * 3600, runs, hardens)
        layout = campaign_db.fig4_layout(conn)
        self.assertEqual((layout["hourly"], layout["points"]), (True, 4))
        self.assertEqual(layout["labels"], ["start", "1 h", "2 h", "3 h", "end"])
        cells = campaign_db.fig4_cells(conn)[(0, 0)]
        # Best runs: 0 (0.03) and 1 (0.02); run 1 spent 1.5 h, so it counts at the start and 1 h only.
        self.assertEqual([c["n"] for c in cells], [2, 2, 1, 1, 2])
        for got, want in zip([c["mean"] for c in cells], [0.0, (0.01 + 0.02) / 2, 0.01, 0.03, 0.025]):
            self.assertAlmostEqual(got, want, places=12)
        for budget, hourly in ((7200.0, True), (7199.5, False)):
            conn = self.database("cpu_seconds", budget, runs)
            layout = campaign_db.fig4_layout(conn)
            self.assertEqual(layout["hourly"], hourly, budget)
            self.assertEqual(layout["labels"], ["start", "1 h", "end"] if hourly else
                             [f"{k}/18" for k in range(18)] + ["end"])

    def test_paper_sized_groups_sum_in_rank_order_bit_for_bit(self):
        """100 runs per group (30 best), many hardens: every cell equals, to the bit, the rule
        written out in Python: sums over the best runs best first, mean = sum / n, se =
        sqrt(squares / (n - 1) / n), as the dashboard's C++ computed it before the views."""
        rnd = random.Random(2008)
        for unit, budget in (("steps", 1800000.0), ("cpu_seconds", 18 * 3600.0), ("cpu_seconds", 5000.0)):
            runs, hardens = [], []
            for trial in range(2):
                for _ in range(100):
                    steps = rnd.randint(0, int(budget * 1.1)) if unit == "steps" else 1000
                    cpu = rnd.uniform(0, budget * 1.1) if unit == "cpu_seconds" else 1.0
                    d, own = 0.5 * trial, []
                    for _ in range(rnd.randint(0, 40)):
                        d = round(d + 0.01, 10) + rnd.choice([0.0, 1e-15, -1e-15])
                        own.append((len(runs), rnd.randint(0, steps), rnd.uniform(0, cpu), d))
                    own.sort(key=lambda h: h[1] if unit == "steps" else h[2])
                    hardens += own
                    runs.append((0, trial, 0.5 * trial, own[-1][3] if own else 0.5 * trial, "done", steps, cpu))
            conn = self.database(unit, budget, runs, hardens)
            layout = campaign_db.fig4_layout(conn)
            cells = campaign_db.fig4_cells(conn)
            for trial in range(2):
                group = sorted((run_id for run_id, r in enumerate(runs) if r[1] == trial),
                               key=lambda run_id: (-runs[run_id][3], run_id))[:30]
                for point, cell in enumerate(cells[(0, trial)]):
                    values = []
                    for run_id in group:
                        r = runs[run_id]
                        limit = point * 3600.0 if layout["hourly"] else point * budget / 18
                        spent = r[6] if unit == "cpu_seconds" else float(r[5])
                        if point == layout["points"]:
                            values.append(r[3])
                        elif (r[6] >= limit if layout["hourly"] else limit <= spent + 1e-9):
                            at = [h[3] for h in hardens if h[0] == run_id and (h[2] if unit == "cpu_seconds"
                                                                               else float(h[1])) <= limit]
                            values.append(at[-1] if at else r[2])
                    total = 0.0
                    for v in values:
                        total += v
                    self.assertEqual(cell["n"], len(values), (unit, trial, point))
                    if not values:
                        continue
                    mean = total / len(values)
                    self.assertEqual(cell["mean"], mean, (unit, trial, point))
                    if len(values) > 1:
                        squares = 0.0
                        for v in values:
                            squares += (v - mean) * (v - mean)
                        self.assertEqual(cell["se"], math.sqrt(squares / (len(values) - 1) / len(values)),
                                         (unit, trial, point))

    def test_the_views_need_their_sql_file(self):
        conn = self.database("steps", 1800, [(0, 0, 0.0, 0.0, "done", 10, 1.0)])
        campaign_db.create_fig4_views(conn)  # read-only: TEMP views only
        campaign_db.create_fig4_views(conn)  # again: replaced
        self.assertEqual(campaign_db.fig4_best_runs(conn), {(0, 0): [{"run_id": 0, "target_distance": 0.0,
                                                                       "status": "done"}]})
        missing = os.path.join(self.dir, "store", "fig4.sql")
        with self.assertRaises(campaign_db.CampaignDbError) as raised:
            campaign_db.create_fig4_views(conn, missing)
        self.assertIn(missing, str(raised.exception))
        self.assertTrue(os.path.isfile(campaign_db.FIG4_SQL), campaign_db.FIG4_SQL)


class TrialNumbers(unittest.TestCase):
    """campaign_db.trial_numbers: the paper's numbers where every distance is one of its seven."""

    def test_the_papers_distances_get_the_papers_numbers(self):
        self.assertEqual(campaign_db.trial_numbers([0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]), [1, 2, 3, 4, 5, 6, 7])
        self.assertEqual(campaign_db.trial_numbers([0.0, 1.0, 2.0, 3.0]), [1, 3, 5, 7])
        self.assertEqual(campaign_db.trial_numbers([3.0]), [7])

    def test_any_other_distance_numbers_them_in_order(self):
        self.assertEqual(campaign_db.trial_numbers([0.0, 0.25]), [1, 2])
        self.assertEqual(campaign_db.trial_numbers([1.0, 3.5]), [1, 2])


if __name__ == "__main__":
    unittest.main()
