#!/usr/bin/python3
"""The dashboard's page in a real browser: headless Chromium (Debian's `chromium`, driven through its
DevTools protocol: browser.py) against `chainlab dashboard` serving a campaign that `chainlab run` is
writing at the same time.

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/dashboard \
      -p test_dashboard_browser.py -v

Checks, in order: the campaign numbers on the page equal the same quantities from SQL while the
campaign runs; the evaluation count grows without a reload; the runs table sorts and filters; once
the campaign is done, the Fig. 4 table on the page equals `chainlab report`'s; the replay of a real
success draws the robot (its colours are in a screenshot of the 3D view, not a blank canvas) and
shows the recorded fitness. It saves a screenshot of each view as dashboard-VIEW.png into
$CHAINLAB_SCREENSHOT_DIR (tests/dashboard/make_screenshots.sh: docs/), else into a temporary
folder. $CHAINLAB_BROWSER_CONFIG names another campaign (e.g. the demo preset) for those pictures.
"""

import csv
import os
import subprocess
import shutil
import sqlite3
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dashboard_process as dp  # noqa: E402
from browser import Browser  # noqa: E402

# One regime, two trials of 3 runs: about 20 s on two cores, successes in trial 1. Its trials at 1.0 and
# 0.0 m are the paper's trials 3 and 1, and the page must name them so and list them by distance (trial
# 1 first), whatever their order in the config.
CAMPAIGN = """
[campaign]
name = "dashboard-browser"
seed = 1729
regimes = ["quadruped"]
initial_distances = [1.0, 0.0]
runs_per_trial = 3
[budget]
unit = "steps"
per_run = 60000
"""
RUN_TIMEOUT_S = 600
ROBOT_BLUE = lambda r, g, b: b > 110 and b > r + 60 and b > g + 25  # noqa: E731  the main body, 0x1f5fbf
TARGET_RED = lambda r, g, b: r > 110 and r > g + 60 and r > b + 50  # noqa: E731  the target, 0xc0392b


class DashboardInBrowser(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="chainlab-dashboard-browser-")
        cls.addClassCleanup(shutil.rmtree, cls.dir, True)
        cls.shots = os.environ.get("CHAINLAB_SCREENSHOT_DIR") or cls.dir
        config = os.environ.get("CHAINLAB_BROWSER_CONFIG") or dp.write_config(cls.dir, "c", CAMPAIGN)
        cls.db = os.path.join(cls.dir, "c.db")
        cls.campaign = dp.start_campaign(cls.db, config, os.path.join(cls.dir, "run.log"))
        cls.addClassCleanup(dp.stop, cls.campaign)
        # The dashboard needs the database to exist with its campaign: wait for the first commit.
        deadline = time.monotonic() + 60
        while not cls.has_evaluations():
            if time.monotonic() > deadline or cls.campaign.poll() is not None:
                raise RuntimeError("the campaign did not start: " + open(os.path.join(cls.dir, "run.log")).read())
            time.sleep(0.2)
        cls.dash = dp.Dashboard(cls.db, log_dir=cls.dir)
        cls.addClassCleanup(cls.dash.close)
        cls.browser = Browser(width=1400, height=900)
        cls.addClassCleanup(cls.browser.close)

    @classmethod
    def sql(cls, query, args=()):
        conn = sqlite3.connect(f"file:{cls.db}?mode=ro", uri=True, timeout=10)
        try:
            return conn.execute(query, args).fetchall()
        finally:
            conn.close()

    @classmethod
    def has_evaluations(cls):
        if not os.path.exists(cls.db):
            return False
        try:
            return (cls.sql("SELECT coalesce(sum(evaluations), 0) FROM runs")[0][0] or 0) > 0
        except sqlite3.Error:
            return False

    def text(self, element_id):
        return self.browser.evaluate(f"document.getElementById('{element_id}').textContent")

    def show(self, hash_, ready, name):
        self.browser.evaluate(f"location.hash = '{hash_}'")
        self.browser.wait_for(ready, timeout=120)
        time.sleep(0.8)  # let the charts and the 3D view settle for the picture
        return self.browser.screenshot(os.path.join(self.shots, f"dashboard-{name}.png"))

    def wait_for_campaign_end(self):
        self.campaign.wait(timeout=RUN_TIMEOUT_S)
        self.assertEqual(self.campaign.returncode, 0)
        # The page shows the final numbers within a poll or two.
        final = self.sql("SELECT sum(evaluations) FROM runs")[0][0]
        self.browser.wait_for(f"document.getElementById('campaign-evaluations').textContent === '{final}'", 30)

    def test_1_live_campaign_numbers_equal_sql_and_grow_without_a_reload(self):
        b = self.browser
        b.open(self.dash.url + "#campaign")
        b.wait_for("!!document.getElementById('campaign-evaluations')")
        b.evaluate("window.notReloaded = true")
        self.assertIsNone(self.campaign.poll(), "the campaign ended before the page was checked: make it longer")
        # A snapshot the page fetched lies between two SQL reads around it.
        before = self.sql("SELECT sum(evaluations), sum(status = 'done') FROM runs")[0]
        shown = b.evaluate("refreshCampaign().then(() => [document.getElementById('campaign-evaluations').textContent, "
                           "document.getElementById('campaign-runs-done').textContent])")
        after = self.sql("SELECT sum(evaluations), sum(status = 'done') FROM runs")[0]
        self.assertLessEqual(before[0], int(shown[0]))
        self.assertLessEqual(int(shown[0]), after[0])
        self.assertLessEqual(before[1], int(shown[1]))
        self.assertLessEqual(int(shown[1]), after[1])
        name, seed, total = self.sql("SELECT name, seed, total_runs FROM campaign")[0]
        self.assertEqual(self.text("campaign-name"), name)
        self.assertEqual(self.text("campaign-seed"), str(seed))
        self.assertEqual(int(self.text("campaign-runs-active")) + int(self.text("campaign-runs-done")), total)
        workers = self.sql("SELECT count(*) FROM workers")[0][0]
        self.assertEqual(b.evaluate("document.querySelectorAll('#workers tbody tr').length"), workers)
        # The count grows by polling alone.
        first = int(self.text("campaign-evaluations"))
        b.wait_for(f"parseInt(document.getElementById('campaign-evaluations').textContent) > {first}", timeout=30)
        self.assertTrue(b.evaluate("window.notReloaded === true"))
        self.show("#campaign", "['live', 'finished'].includes(document.getElementById('live').textContent)", "campaign")

    def test_2_runs_table_sorts_and_filters(self):
        b = self.browser
        self.show("#runs", "document.querySelectorAll('#runs tbody tr').length > 0", "runs")
        total = self.sql("SELECT count(*) FROM runs")[0][0]
        self.assertEqual(b.evaluate("document.querySelectorAll('#runs tbody tr').length"), total)
        for _ in range(2):  # the second click sorts descending
            b.evaluate("document.querySelector('#runs th[data-key=\"target_distance\"]').click()")
        index = lambda key: b.evaluate(  # noqa: E731  a column by its key (the variant column is hidden here)
            f"Array.from(document.querySelectorAll('#runs th')).findIndex(th => th.dataset.key === '{key}')")
        target, trial = index("target_distance"), index("trial")
        self.assertTrue(b.evaluate("document.getElementById('variant-picker').hidden"))  # one variant: no picker
        column = b.evaluate(f"Array.from(document.querySelectorAll('#runs tbody tr')).map(r => parseFloat(r.cells[{target}].textContent))")
        self.assertEqual(column, sorted(column, reverse=True))
        self.assertEqual(len(column), total)
        # The trial filter lists the trials by distance: trial 1 (d = 0.0 m, the config's second) first.
        self.assertEqual(b.evaluate("Array.from(document.getElementById('filter-trial').options).map(o => o.textContent)"),
                         ["all", "1 (d = 0.0 m)", "3 (d = 1.0 m)"])
        far = self.sql("SELECT DISTINCT trial FROM runs WHERE initial_distance = 1.0")[0][0]  # 0: the config's first
        b.evaluate(f"{{ const s = document.getElementById('filter-trial'); s.value = '{far}'; s.oninput(); }}")
        trials = b.evaluate(f"Array.from(document.querySelectorAll('#runs tbody tr')).map(r => r.cells[{trial}].textContent)")
        self.assertEqual(set(trials), {"3"})  # the trial at 1.0 m: the paper's trial 3
        self.assertEqual(len(trials), self.sql("SELECT count(*) FROM runs WHERE trial = ?", (far,))[0][0])
        b.evaluate("{ const s = document.getElementById('filter-trial'); s.value = ''; s.oninput(); }")
        # Sorted by the trial column: by distance, trial 1's runs first (by position they would come last).
        b.evaluate("document.querySelector('#runs th[data-key=\"trial\"]').click()")
        trials = b.evaluate(f"Array.from(document.querySelectorAll('#runs tbody tr')).map(r => r.cells[{trial}].textContent)")
        ones = self.sql("SELECT count(*) FROM runs WHERE initial_distance = 0.0")[0][0]
        self.assertEqual(trials, ["1"] * ones + ["3"] * (total - ones))

    def test_3_fig4_on_the_page_equals_the_report(self):
        self.wait_for_campaign_end()
        tables = dp.report_tables(self.db, os.path.join(self.dir, "report"))
        self.show("#fig4", "!!document.querySelector('#fig4-table-0 tbody td')", "fig4")
        self.browser.evaluate("refreshView()")
        regimes = self.sql("SELECT count(DISTINCT regime) FROM runs")[0][0]
        for g in range(regimes):
            page = self.browser.evaluate(
                f"Array.from(document.querySelectorAll('#fig4-table-{g} tr')).map(r => "
                "Array.from(r.cells).map(c => c.textContent))")
            self.assertEqual(page, tables[f"fig4-regime-{g}"], f"regime {g}")
        self.assertNotEqual(tables["fig4-regime-0"][1][-1].split()[0], "0.0000")  # trial 1 moved
        self.assertEqual([row[0] for row in tables["fig4-regime-0"][1:]], ["1", "3"])  # the paper's numbers
        # Beside the performance: the runs that ever succeeded and the distance gained, per trial, as SQL has them.
        gain = self.browser.evaluate("Array.from(document.querySelectorAll('#fig4-gain-0 tbody tr')).map(r => "
                                     "Array.from(r.cells).map(c => c.textContent))")
        expected = [[str(k), f"{d0:.2f}", str(n), str(ok), f"{mean:.2f}", f"{best:.2f}"] for k, (d0, n, ok, mean, best) in
                    zip((1, 3), self.sql("SELECT initial_distance, count(*), sum(successes > 0), "
                                         "avg(target_distance - initial_distance), max(target_distance - initial_distance) "
                                         "FROM runs WHERE regime = 0 GROUP BY trial ORDER BY initial_distance"))]
        self.assertEqual(gain, expected)
        # A finished campaign shows no rate: its last minute is history, not a speed.
        self.browser.evaluate("location.hash = '#campaign'")
        self.browser.wait_for("document.getElementById('campaign-rate') && "
                              "document.getElementById('campaign-rate').textContent.startsWith('none (finished; last seen')",
                              timeout=30)

    def test_4_a_replayed_success_draws_the_robot_and_shows_its_recorded_fitness(self):
        self.wait_for_campaign_end()
        run_id, seq, fitness = self.sql("SELECT run_id, seq, fitness FROM successes "
                                        "ORDER BY target_distance DESC, run_id, seq LIMIT 1")[0]
        self.show(f"#run/{run_id}", "document.querySelectorAll('#run-successes tbody tr').length > 0", "run")
        shot = self.show(f"#replay/{run_id}/success/{seq}",
                         "Replay3D.state.ready && Replay3D.state.drawn > 10 && "
                         "document.getElementById('replay-recorded-fitness').textContent !== ''", "replay")
        self.assertEqual(self.text("replay-recorded-fitness"), f"{fitness:.6f}")
        self.assertEqual(self.text("replay-fitness"), f"{fitness:.6f}")
        self.assertEqual(self.text("replay-reproduced"), "yes, exactly")
        # The robot's colours in the picture of the 3D view.
        from PIL import Image  # Debian's python3-pil
        box = self.browser.evaluate("(() => { const r = document.getElementById('replay-3d').getBoundingClientRect(); "
                                    "return [r.left, r.top, r.right, r.bottom]; })()")
        pixels = list(Image.open(shot).convert("RGB").crop(tuple(int(v) for v in box)).getdata())
        blue = sum(1 for p in pixels if ROBOT_BLUE(*p))
        red = sum(1 for p in pixels if TARGET_RED(*p))
        self.assertGreater(blue, 300, f"no robot body in {shot}")
        self.assertGreater(red, 150, f"no target in {shot}")
        # The gait figure: one bar row per foot of the run's robot, dark bars drawn, and each foot's share of
        # steps on the ground as the trace of `chainlab replay` (the same controller re-evaluated) has it.
        morphology = self.sql("SELECT morphology FROM runs WHERE run_id = ?", (run_id,))[0][0]
        legs = 4 if morphology == "quadruped" else 6
        self.assertEqual(self.browser.evaluate("document.getElementById('replay-gait').dataset.feet"), str(legs))
        trace = os.path.join(self.dir, "gait-trace.csv")
        subprocess.run([dp.chainlab(), "replay", "--db", self.db, "--run", str(run_id), "--success", str(seq),
                        "--trace", trace], check=True, capture_output=True, timeout=120)
        with open(trace, newline="") as f:
            rows = list(csv.DictReader(f))
        feet = [c for c in rows[0] if c.startswith("contact_")]
        self.assertEqual(len(feet), legs)
        expected = "On the ground: " + ", ".join(
            c[len("contact_lower_leg_"):].replace("_", " ", 1) + " " +
            str(int(100 * sum(int(r[c]) for r in rows) / len(rows) + 0.5)) + "%" for c in feet) + "."  # Math.round
        self.assertEqual(self.text("replay-gait-summary"), expected)
        gait = self.browser.evaluate("(() => { const r = document.getElementById('replay-gait').getBoundingClientRect(); "
                                     "return [r.left, r.top, r.right, r.bottom]; })()")
        bars = sum(1 for p in Image.open(shot).convert("RGB").crop(tuple(int(v) for v in gait)).getdata()
                   if abs(p[0] - 0x2c) < 12 and abs(p[1] - 0x3e) < 12 and abs(p[2] - 0x50) < 12)
        self.assertGreater(bars, 2000, f"no footfall bars in {shot}")
        # The player moves the robot: a later frame differs from the first.
        self.browser.evaluate("Replay3D.pause(); Replay3D.seek(0)")
        start = self.browser.evaluate("Replay3D.row()")
        self.browser.evaluate("Replay3D.seek(1e9)")
        self.assertGreater(self.browser.evaluate("Replay3D.row()"), start)


if __name__ == "__main__":
    unittest.main()
