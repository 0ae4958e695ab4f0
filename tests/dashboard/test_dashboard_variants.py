#!/usr/bin/python3
"""The dashboard on a campaign of variants, in its API and in a real browser (headless Chromium:
browser.py), and while the campaign grows under it.

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/dashboard \
      -p test_dashboard_variants.py -v

A real campaign of three variants (2 runs each) is run to its end with `chainlab run`, then served.
Checks, in order: the API's variants, each run's variant, Fig. 4 per variant and the comparison
(distances, medians, runs past 2.5 and 3.0 m, the runs paired by place, whose initial genomes are
the same in every variant) against SQL; the page: the variant picker, the Variants view's numbers
against SQL, Fig. 4 and the runs of one picked variant; then, without restarting the dashboard or
reloading the page, `chainlab grow` adds a fourth variant and a third run per variant, and the page
shows them; the grown campaign is resumed, and the page follows it to its end. Screenshots go to
$CHAINLAB_SCREENSHOT_DIR (tests/dashboard/make_screenshots.sh: docs/dashboard-variants.png), else to
a temporary folder.
"""

import decimal
import os
import shutil
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dashboard_process as dp  # noqa: E402
from browser import Browser  # noqa: E402

# Three variants of the quadruped at d = 0, 2 runs each, 30,000 steps per run: about 35 s on two
# busy cores. Grown: a fourth variant and a third run per variant (6 runs more).
CAMPAIGN = """
[campaign]
name = "dashboard-variants"
seed = 1729
regimes = ["quadruped"]
initial_distances = [0.0]
runs_per_trial = {runs}
[budget]
unit = "steps"
per_run = 30000
[[variants]]
name = "default"
[[variants]]
name = "sensor_back"
model.back_sensor_x = 0.9
[[variants]]
name = "eqn3"
model.fitness_form = "eqn3"
"""
FOURTH = """
[[variants]]
name = "slow_ease"
scaffold.ease_steps = 100
"""
THRESHOLDS_CM = (250, 300)  # dashboard/variant_comparison.h kComparisonThresholdsCm
RUN_TIMEOUT_S = 600


def js_fixed(value, digits):
    """Number.prototype.toFixed: the exact binary value rounded half up (Python's format rounds half even)."""
    return str(decimal.Decimal(value).quantize(decimal.Decimal(1).scaleb(-digits), rounding=decimal.ROUND_HALF_UP))


class DashboardVariants(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="chainlab-dashboard-variants-")
        cls.addClassCleanup(shutil.rmtree, cls.dir, True)
        cls.shots = os.environ.get("CHAINLAB_SCREENSHOT_DIR") or cls.dir
        cls.db = os.path.join(cls.dir, "v.db")
        started = time.monotonic()
        dp.run_campaign(cls.db, dp.write_config(cls.dir, "v", CAMPAIGN.format(runs=2)), timeout=RUN_TIMEOUT_S)
        cls.campaign_seconds = time.monotonic() - started
        cls.dash = dp.Dashboard(cls.db, log_dir=cls.dir)
        cls.addClassCleanup(cls.dash.close)
        cls.browser = Browser(width=1400, height=900)
        cls.addClassCleanup(cls.browser.close)
        cls.browser.open(cls.dash.url + "#campaign")
        cls.browser.wait_for("!!document.getElementById('campaign-evaluations')")
        cls.browser.evaluate("window.notReloaded = true")

    @classmethod
    def sql(cls, query, args=()):
        conn = sqlite3.connect(f"file:{cls.db}?mode=ro", uri=True, timeout=10)
        try:
            return conn.execute(query, args).fetchall()
        finally:
            conn.close()

    def get(self, path):
        status, body = self.dash.json(path)
        self.assertEqual(status, 200, f"{path}: {body}")
        return body

    def rows(self, selector):
        return self.browser.evaluate(f"Array.from(document.querySelectorAll('{selector}')).map(r => "
                                     "Array.from(r.cells).map(c => c.textContent))")

    def pick(self, variant):
        """Chooses `variant` ('' for all) in the page's variant picker, as a person would."""
        self.browser.evaluate(f"{{ const s = document.getElementById('variant-select'); s.value = '{variant}'; "
                              "s.dispatchEvent(new Event('change')); }")

    def show(self, hash_, ready, name):
        self.browser.evaluate(f"location.hash = '{hash_}'")
        self.browser.wait_for(ready, timeout=60)
        time.sleep(0.5)  # let the charts settle for the picture
        return self.browser.screenshot(os.path.join(self.shots, f"dashboard-{name}.png"))

    def expected_comparison_rows(self):
        """The Variants view's table of the one group, as SQL has it, written as the page writes it."""
        rows = []
        for v, name, settings in self.sql("SELECT variant, name, settings FROM variants ORDER BY variant"):
            runs = self.sql("SELECT target_distance, target_cm, status FROM run_state WHERE variant = ? "
                            "ORDER BY run_index", (v,))
            distances = [d for d, _, _ in runs]
            rows.append([name, settings or "(nothing)", str(len(runs)), str(sum(s == "done" for _, _, s in runs)),
                         " ".join(js_fixed(d, 2) for d in distances), js_fixed(statistics.median(distances), 2)] +
                        [str(sum(cm >= t for _, cm, _ in runs)) for t in THRESHOLDS_CM])
        return rows

    # ----- the API against SQL ----------------------------------------------------------------
    def test_1_the_api_carries_the_variants_and_compares_them_as_sql_does(self):
        print(f"\n(the 3-variant campaign ran in {self.campaign_seconds:.0f} s)", file=sys.stderr)
        c = self.get("/api/campaign")
        self.assertEqual([(v["variant"], v["name"], v["settings"]) for v in c["variants"]],
                         self.sql("SELECT variant, name, settings FROM variants ORDER BY variant"))
        self.assertEqual([v["name"] for v in c["variants"]], ["default", "sensor_back", "eqn3"])
        runs = self.get("/api/runs")
        self.assertEqual([(r["run_id"], r["variant"], r["run_index"], r["target_cm"]) for r in runs],
                         self.sql("SELECT run_id, variant, run_index, target_cm FROM run_state ORDER BY run_id"))

        comparison = self.get("/api/variants")
        self.assertEqual(comparison["thresholds_m"], [t / 100 for t in THRESHOLDS_CM])
        [group] = comparison["groups"]  # one regime, one trial
        for entry in group["variants"]:
            v = entry["variant"]
            rows = self.sql("SELECT run_id, target_distance, target_cm FROM run_state WHERE variant = ? "
                            "ORDER BY run_index", (v,))
            self.assertEqual(entry["run_ids"], [r[0] for r in rows])
            self.assertEqual(entry["distances"], [r[1] for r in rows])
            self.assertEqual(entry["median"], statistics.median(r[1] for r in rows))
            self.assertEqual(entry["past"], [sum(r[2] >= t for r in rows) for t in THRESHOLDS_CM])
            self.assertEqual(entry["done"], 2)
        # The pairs: one run per variant at each run index, whose initial random genome (lineage
        # ordinal 0) is the same in every variant: common random numbers.
        self.assertEqual(len(group["pairs"]), 2)
        for pair in group["pairs"]:
            expected = self.sql("SELECT run_id, target_distance FROM runs WHERE run_index = ? ORDER BY variant",
                                (pair["run_index"],))
            self.assertEqual(pair["run_ids"], [r[0] for r in expected])
            self.assertEqual(pair["distances"], [r[1] for r in expected])
            genomes = self.sql("SELECT count(DISTINCT genome), count(*) FROM lineage WHERE ordinal = 0 AND run_id IN "
                               f"({','.join(str(i) for i in pair['run_ids'])})")
            self.assertEqual(genomes, [(1, 3)], f"run index {pair['run_index']}")
        # Fig. 4: one entry per variant; each variant's best run is its own best.
        fig4 = self.get("/api/fig4")
        [regime] = fig4["regimes"]
        self.assertEqual([(t["trial"], t["variant"]) for t in regime["trials"]], [(0, 0), (0, 1), (0, 2)])
        for t in regime["trials"]:
            best = self.sql("SELECT run_id, target_distance FROM runs WHERE variant = ? "
                            "ORDER BY target_distance DESC, run_id LIMIT 1", (t["variant"],))
            self.assertEqual(t["best_runs"], [best[0][0]])
            self.assertEqual(t["runs"], 2)
            self.assertEqual(t["cells"][-1]["mean"], best[0][1])
        self.expect_error("/api/variants?variant=1", 400, "unknown query parameter 'variant'")

    def expect_error(self, path, status, text):
        got, body = self.dash.json(path)
        self.assertEqual(got, status, body)
        self.assertIn(text, body["error"])

    # ----- the page ---------------------------------------------------------------------------------
    def test_2_the_page_compares_the_variants_and_shows_a_picked_one(self):
        b = self.browser
        names = [n for (n,) in self.sql("SELECT name FROM variants ORDER BY variant")]
        b.wait_for("!document.getElementById('variant-picker').hidden")
        self.assertEqual(b.evaluate("Array.from(document.getElementById('variant-select').options).map(o => o.text)"),
                         ["all"] + names)
        self.assertFalse(b.evaluate("document.getElementById('nav-variants').hidden"))
        self.show("#campaign", "document.querySelectorAll('#campaign-variants tbody tr').length === 3", "campaign-variants")
        self.assertEqual(self.rows("#campaign-variants tbody tr"),
                         [[str(v), n, s or "(nothing: the model as it is)"]
                          for v, n, s in self.sql("SELECT variant, name, settings FROM variants ORDER BY variant")])

        # The Variants view: every number as SQL has it, and the paired plot drawn.
        shot = self.show("#variants", "document.querySelectorAll('#variants-table-0 tbody tr').length === 3",
                         "variants")
        self.assertEqual(self.rows("#variants-table-0 tbody tr"), self.expected_comparison_rows())
        self.assertEqual(self.rows("#variants-table-0 thead tr")[0][-2:], ["≥ 2.5 m", "≥ 3.0 m"])
        self.assertEqual(b.evaluate("document.getElementById('variants-pairs-0').dataset.pairs"), "2")
        self.assert_drawn(shot, "variants-pairs-0")

        # All variants in Fig. 4: a row per variant, named.
        self.show("#fig4", "document.querySelectorAll('#fig4-table-0 tbody tr').length === 3", "fig4-variants")
        self.assertEqual([r[1] for r in self.rows("#fig4-table-0 tbody tr")], names)

        # Pick the second variant: Fig. 4 of its runs alone, its best run as SQL ranks them.
        self.pick("1")
        shot = self.show("#fig4", "document.querySelectorAll('#fig4-table-0 tbody tr').length === 1",
                         "fig4-variant")
        [row] = self.rows("#fig4-table-0 tbody tr")
        best_id, best_distance = self.sql("SELECT run_id, target_distance FROM runs WHERE variant = 1 "
                                          "ORDER BY target_distance DESC, run_id LIMIT 1")[0]
        self.assertEqual(row[:4], ["1", "0.00", "1 of 2", str(best_id)])
        self.assertEqual(row[-1], js_fixed(best_distance, 4) + " ± n/a")
        self.assertIn("variant sensor_back", b.evaluate("document.querySelector('#fig4-regimes h2').textContent"))
        self.assert_drawn(shot, "fig4-chart-0")
        gain = self.rows("#fig4-gain-0 tbody tr")
        expected_gain = self.sql("SELECT count(*), sum(successes > 0) FROM runs WHERE variant = 1")[0]
        self.assertEqual([g[2:4] for g in gain], [[str(expected_gain[0]), str(expected_gain[1])]])

        # The runs of the picked variant only; the variant column names it.
        self.show("#runs", "document.getElementById('runs-count').textContent.includes('sensor_back')", "runs-variant")
        column = b.evaluate("Array.from(document.querySelectorAll('#runs th')).findIndex(th => th.dataset.key === 'variant')")
        shown = self.rows("#runs tbody tr")
        self.assertEqual(sorted(int(r[0]) for r in shown),
                         [i for (i,) in self.sql("SELECT run_id FROM runs WHERE variant = 1 ORDER BY run_id")])
        self.assertEqual({r[column] for r in shown}, {"sensor_back"})
        self.pick("")
        b.wait_for(f"document.querySelectorAll('#runs tbody tr').length === {len(self.sql('SELECT run_id FROM runs'))}")

    def assert_drawn(self, shot, canvas_id):
        """The canvas in the screenshot has coloured pixels (lines), not only white, grey and black."""
        from PIL import Image  # Debian's python3-pil
        box = self.browser.evaluate(f"(() => {{ const r = document.getElementById('{canvas_id}').getBoundingClientRect(); "
                                    "return [r.left, r.top, r.right, r.bottom]; })()")
        pixels = Image.open(shot).convert("RGB").crop(tuple(int(v) for v in box)).getdata()
        coloured = sum(1 for r, g, b in pixels if max(r, g, b) - min(r, g, b) > 60)
        self.assertGreater(coloured, 200, f"no lines in {canvas_id} of {shot}")

    # ----- the campaign grows under the dashboard ---------------------------------------------------------
    def test_3_a_variant_added_while_the_dashboard_serves_appears_without_a_restart(self):
        b = self.browser
        self.show("#variants", "document.querySelectorAll('#variants-table-0 tbody tr').length === 3", "variants")
        grown = dp.write_config(self.dir, "grown", CAMPAIGN.format(runs=3) + FOURTH)
        subprocess.run([dp.chainlab(), "grow", "--db", self.db, "--config", grown], check=True, timeout=60,
                       stdout=subprocess.DEVNULL)
        self.assertEqual(self.sql("SELECT count(*) FROM runs")[0][0], 12)  # 4 variants x 3 runs
        # Within a poll or two: the picker, the campaign's list and the Variants view have the fourth.
        b.wait_for("document.getElementById('variant-select').options.length === 5", timeout=20)
        b.wait_for("document.querySelectorAll('#variants-table-0 tbody tr').length === 4", timeout=20)
        self.assertEqual(self.rows("#variants-table-0 tbody tr"), self.expected_comparison_rows())
        self.assertEqual(self.rows("#variants-table-0 tbody tr")[3][:4], ["slow_ease", "scaffold.ease_steps = 100", "3", "0"])
        self.assertEqual(self.rows("#campaign-variants tbody tr")[3][:2], ["3", "slow_ease"])
        self.assertTrue(b.evaluate("window.notReloaded === true"))
        c = self.get("/api/campaign")
        self.assertEqual(c["layout_version"], 1)
        self.assertEqual(c["total_runs"], 12)
        self.assertEqual([g["field"] for g in c["changes"]], ["campaign.runs_per_trial", "variants"])
        # The renumbered runs, as SQL has them now.
        self.assertEqual([(r["run_id"], r["variant"], r["run_index"]) for r in self.get("/api/runs")],
                         self.sql("SELECT run_id, variant, run_index FROM runs ORDER BY run_id"))

        # Resume the grown campaign: the page follows its new runs to the end.
        with open(os.path.join(self.dir, "resume.log"), "w") as log:
            resumed = subprocess.Popen([dp.chainlab(), "run", "--db", self.db, "-j", "2", "-q"], stdout=log,
                                       stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        self.addCleanup(dp.stop, resumed)
        self.pick("3")
        self.show("#runs", "document.getElementById('runs-count').textContent.includes('slow_ease')", "runs-grown")
        evaluations = self.browser.evaluate(
            "Array.from(document.querySelectorAll('#runs th')).findIndex(th => th.dataset.key === 'evaluations')")
        b.wait_for("Array.from(document.querySelectorAll('#runs tbody tr')).some(r => "
                   f"parseInt(r.cells[{evaluations}].textContent) > 0)", timeout=120)
        resumed.wait(timeout=RUN_TIMEOUT_S)
        self.assertEqual(resumed.returncode, 0)
        self.pick("")
        b.wait_for("document.querySelectorAll('#variants-table-0 tbody tr').length === 4")
        self.show("#variants", "Array.from(document.querySelectorAll('#variants-table-0 tbody tr')).every(r => "
                  "r.cells[3].textContent === '3')", "variants-grown")
        self.assertEqual(self.rows("#variants-table-0 tbody tr"), self.expected_comparison_rows())
        self.assertTrue(b.evaluate("window.notReloaded === true"))


if __name__ == "__main__":
    unittest.main()
