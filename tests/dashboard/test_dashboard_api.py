#!/usr/bin/python3
"""The dashboard's JSON API against a real `chainlab dashboard` process (standard library unittest).

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/dashboard \
      -p test_dashboard_api.py -v

Runs one small real campaign with `chainlab run`, serves it, and checks every endpoint against the
same quantities by direct SQL, Fig. 4 against `chainlab report`'s table for the same database, a
replay's fitness against the recorded one, every kind of bad request (each a 4xx with a JSON error),
the token, the refusals at start (a non-loopback bind without a token; a missing, foreign, corrupt or
newer database), and last that the database file is byte for byte what it was.
"""

import json
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dashboard_process as dp  # noqa: E402

# Both regimes, 5 runs a trial (the best 30 % is 2 runs: a standard error). Run to 5,000 steps with one
# trial (d = 0.5 m, the paper's trial 2), grown to 10,000 steps and by a trial at d = 0.0 m (`chainlab
# grow --per-run 10000 --add-trials 0.0`), run again: the campaign created with initial_distances
# [0.5, 0.0] and 10,000 steps, with two campaign_changes rows for /api/campaign to show. Trial 1 (d = 0,
# the config's second) succeeds within the budget; every endpoint lists it first, by distance.
CAMPAIGN = """
[campaign]
name = "dashboard-api"
seed = 5
regimes = ["quadruped", "hexapod"]
initial_distances = [0.5]
runs_per_trial = 5
[budget]
unit = "steps"
per_run = 5000
"""
TOKEN = "test-token-0123456789abcdef"


class DashboardApi(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="chainlab-dashboard-api-")
        cls.addClassCleanup(shutil.rmtree, cls.dir, True)
        cls.db = os.path.join(cls.dir, "c.db")
        dp.run_campaign(cls.db, dp.write_config(cls.dir, "c", CAMPAIGN))
        subprocess.run([dp.chainlab(), "grow", "--db", cls.db, "--per-run", "10000", "--add-trials", "0.0"], check=True,
                       timeout=60, stdout=subprocess.DEVNULL)
        subprocess.run([dp.chainlab(), "run", "--db", cls.db, "-j", "2", "-q"], check=True, timeout=600,
                       stdout=subprocess.DEVNULL)
        cls.hash_before = dp.file_hash(cls.db)
        cls.dash = dp.Dashboard(cls.db, log_dir=cls.dir)
        cls.addClassCleanup(cls.dash.close)
        cls.sql = sqlite3.connect(f"file:{cls.db}?mode=ro", uri=True)
        cls.sql.row_factory = sqlite3.Row
        cls.addClassCleanup(cls.sql.close)

    def get(self, path):
        status, body = self.dash.json(path)
        self.assertEqual(status, 200, f"{path}: {body}")
        return body

    def expect_error(self, path, status, text="", headers=None, method="GET"):
        got, _, body = self.dash.request(path, headers, method)
        self.assertEqual(got, status, f"{path}: {body[:300]!r}")
        error = json.loads(body)
        self.assertEqual(error["status"], status)
        self.assertIn(text, error["error"], path)
        return error

    # ----- every endpoint against SQL -----------------------------------------------------------
    def test_campaign_equals_sql(self):
        c = self.get("/api/campaign")
        row = self.sql.execute("SELECT name, seed, total_runs, budget_unit, budget_per_run, config_toml FROM campaign")
        name, seed, total, unit, budget, toml = row.fetchone()
        self.assertEqual((c["name"], c["seed"], c["total_runs"], c["budget_unit"], c["budget_per_run"],
                          c["config_toml"]), (name, seed, total, unit, budget, toml))
        runs, done, evaluations, successes, steps = self.sql.execute(
            "SELECT count(*), sum(status = 'done'), sum(evaluations), sum(successes), sum(steps_spent) FROM runs").fetchone()
        self.assertEqual(c["runs_done"], done)
        self.assertEqual(c["runs_active"], runs - done)
        self.assertEqual(c["evaluations"], evaluations)
        self.assertEqual(c["successes"], successes)
        self.assertEqual(c["steps_spent"], steps)
        self.assertEqual(c["runs_active"], 0)
        self.assertEqual(c["budget_spent"], 1.0)
        self.assertEqual(c["eta_seconds"], 0.0)
        workers = self.sql.execute("SELECT worker_id, host, capacity, last_seen, evaluations FROM workers "
                                   "ORDER BY last_seen DESC").fetchall()
        self.assertEqual([(w["worker_id"], w["host"], w["slots"], w["last_seen"], w["evaluations"])
                          for w in c["workers"]], [tuple(w) for w in workers])
        self.assertEqual(len(workers), 4)  # chainlab run -j 2, before and after the grow
        changes = self.sql.execute("SELECT at, field, old_value, new_value FROM campaign_changes ORDER BY id").fetchall()
        self.assertEqual([(g["at"], g["field"], g["old_value"], g["new_value"]) for g in c["changes"]],
                         [tuple(g) for g in changes])
        self.assertEqual([g["field"] for g in c["changes"]], ["budget.per_run", "campaign.initial_distances"])
        self.assertEqual((c["initial_distances"], c["trial_numbers"]), ([0.5, 0.0], [2, 1]))  # the config's order
        # The rate over the minute before the master's last progress row.
        rows = self.sql.execute("SELECT at, evaluations FROM master_progress ORDER BY at").fetchall()
        last = rows[-1]
        first = next(r for r in rows if r["at"] >= last["at"] - 60)
        if last["at"] > first["at"]:
            self.assertAlmostEqual(c["rate"]["evaluations_per_second"],
                                   (last["evaluations"] - first["evaluations"]) / (last["at"] - first["at"]))

    def test_runs_equal_the_run_state_view(self):
        runs = self.get("/api/runs")
        rows = self.sql.execute("SELECT * FROM run_state ORDER BY run_id").fetchall()
        self.assertEqual(len(runs), len(rows))
        for api, row in zip(runs, rows):
            for key in ("run_id", "regime", "morphology", "trial", "initial_distance", "status", "target_distance",
                        "successes", "easings", "evaluations", "generation", "steps_spent", "cpu_seconds_spent",
                        "parent_fitness", "lineage_length", "evaluation_steps"):
                self.assertEqual(api[key], row[key], f"run {row['run_id']} {key}")

    def test_a_campaign_without_variants_has_one_default_variant(self):
        c = self.get("/api/campaign")
        self.assertEqual(c["variants"], [{"variant": 0, "name": "default", "settings": ""}])
        self.assertEqual(c["layout_version"], 0)
        comparison = self.get("/api/variants")
        # The groups by distance: trial 1 (d = 0.0 m, the config's second) first.
        groups = self.sql.execute("SELECT regime, trial, initial_distance, group_concat(run_id, ' ') FROM "
                                  "(SELECT * FROM runs ORDER BY run_index) GROUP BY regime, trial "
                                  "ORDER BY regime, initial_distance, trial").fetchall()
        self.assertEqual([(g["regime"], g["trial"], g["initial_distance"],
                           " ".join(str(i) for i in g["variants"][0]["run_ids"])) for g in comparison["groups"]],
                         [tuple(g) for g in groups])
        self.assertEqual([g["trial"] for g in comparison["groups"]], [1, 0, 1, 0])
        self.assertEqual({len(g["variants"]) for g in comparison["groups"]}, {1})
        for g in self.get("/api/fig4")["regimes"]:
            self.assertEqual([(t["trial"], t["variant"], t["initial_distance"]) for t in g["trials"]],
                             [(1, 0, 0.0), (0, 0, 0.5)])

    def test_one_run_has_its_curve_events_and_successes(self):
        run_id = self.sql.execute("SELECT run_id FROM runs ORDER BY successes DESC, run_id LIMIT 1").fetchone()[0]
        r = self.get(f"/api/runs/{run_id}")
        self.assertEqual(r["run"]["run_id"], run_id)
        lineage = self.sql.execute("SELECT count(*) FROM lineage WHERE run_id = ?", (run_id,)).fetchone()[0]
        reevaluations = self.sql.execute("SELECT count(*) FROM reevaluations WHERE run_id = ?", (run_id,)).fetchone()[0]
        self.assertEqual(sum(p["kind"] == "adoption" for p in r["curve"]), lineage)
        self.assertEqual(sum(p["kind"] == "reevaluation" for p in r["curve"]), reevaluations)
        steps = [p["steps_spent"] for p in r["curve"]]
        self.assertEqual(steps, sorted(steps))  # evaluation order
        successes = self.sql.execute("SELECT seq, target_distance, fitness FROM successes WHERE run_id = ? ORDER BY seq",
                                     (run_id,)).fetchall()
        self.assertGreater(len(successes), 0)
        self.assertEqual([(s["seq"], s["target_distance"], s["fitness"]) for s in r["successes"]],
                         [tuple(s) for s in successes])
        events = self.sql.execute("SELECT seq, kind, distance_after FROM scaffold_events WHERE run_id = ? ORDER BY seq",
                                  (run_id,)).fetchall()
        self.assertEqual([(e["seq"], e["kind"], e["distance_after"]) for e in r["events"]], [tuple(e) for e in events])

    def test_fig4_equals_the_reports_table(self):
        fig4 = self.get("/api/fig4")
        tables = dp.report_tables(self.db, os.path.join(self.dir, "report"))
        ours = dp.fig4_rows(fig4, self.get("/api/campaign")["trial_numbers"])
        self.assertEqual(sorted(ours), [0, 1])
        for g, rows in ours.items():
            theirs = tables[f"fig4-regime-{g}"]
            self.assertEqual(theirs[0][4:], fig4["labels"])  # the header: the points
            self.assertEqual(rows, theirs[1:], f"regime {g}")
        self.assertEqual([row[0] for row in ours[0]], ["1", "2"])  # by distance, as the report lists them
        # Not vacuous: trial 1 of regime I (listed first) moved, with a standard error.
        self.assertGreater(fig4["regimes"][0]["trials"][0]["cells"][-1]["mean"], 0.0)
        self.assertIsNotNone(fig4["regimes"][0]["trials"][0]["cells"][-1]["se"])

    def test_a_replayed_success_reproduces_its_recorded_fitness(self):
        run_id, seq, fitness, steps = self.sql.execute(
            "SELECT run_id, seq, fitness, evaluation_steps FROM successes ORDER BY target_distance DESC, run_id, seq "
            "LIMIT 1").fetchone()
        status, r = self.dash.replay(f"run={run_id}&success={seq}")
        self.assertEqual(status, 200, r)
        self.assertEqual(r["fitness"], fitness)
        self.assertEqual(r["recorded_fitness"], fitness)
        self.assertTrue(r["reproduced"])
        self.assertTrue(r["success"])
        self.assertEqual(r["trace"]["rows"], r["steps"])
        self.assertLessEqual(r["steps"], steps)
        for body in ("main_body", "claw_tip_left", "target"):
            self.assertEqual(len(r["trace"]["bodies"][body]), 7 * r["steps"])
        self.assertEqual(sorted(r["trace"]["sensors"]), sorted(["touch_left", "touch_right", "distance_left",
                                                                "distance_right", "claw_rotation", "distance_back"]))
        # Asked again: the cached answer, at once.
        status, again = self.dash.json(f"/api/replay?run={run_id}&success={seq}")
        self.assertEqual(status, 200)
        self.assertEqual(again["fitness"], fitness)

    def test_a_replayed_lineage_entry_reproduces_its_recorded_fitness(self):
        run_id, ordinal, fitness = self.sql.execute(
            "SELECT run_id, ordinal, fitness FROM lineage WHERE ordinal > 0 ORDER BY run_id, ordinal LIMIT 1").fetchone()
        status, r = self.dash.replay(f"run={run_id}&lineage={ordinal}")
        self.assertEqual(status, 200, r)
        self.assertEqual(r["recorded_fitness"], fitness)
        self.assertEqual(r["fitness"], fitness)
        self.assertIn(f"lineage entry {ordinal}", r["controller"])

    def test_the_models_are_chainlab_models(self):
        for morphology in ("quadruped", "hexapod"):
            model = self.get(f"/api/model/{morphology}")
            printed = json.loads(subprocess.run([dp.chainlab(), "model", "--morphology", morphology],
                                                capture_output=True, text=True, check=True, timeout=30).stdout)
            self.assertEqual(model["parts"], printed["parts"])
            self.assertEqual(model["target"], printed["target"])
            self.assertEqual(model["fingerprint"], printed["fingerprint"])

    def test_the_page_and_three_js_are_served_from_here(self):
        for path, needle, kind in (("/", b"three.min.js", "text/html"), ("/app.js", b"/api/campaign", "javascript"),
                                   ("/three.min.js", b"WebGLRenderer", "javascript"),
                                   ("/OrbitControls.js", b"OrbitControls", "javascript"),
                                   ("/style.css", b"body", "text/css")):
            status, headers, body = self.dash.request(path)
            self.assertEqual(status, 200, path)
            self.assertIn(needle, body, path)
            self.assertIn(kind, headers["Content-Type"], path)
        with open("/usr/share/javascript/three/three.min.js", "rb") as f:
            self.assertEqual(self.dash.request("/three.min.js")[2], f.read())
        _, _, page = self.dash.request("/")
        self.assertNotIn(b"http://", page.replace(b"http://www.w3.org", b""))  # no CDN, nothing from elsewhere
        self.assertNotIn(b"https://", page)

    # ----- bad requests ------------------------------------------------------------------------------
    def test_malformed_ids_and_unknown_runs_are_4xx_with_a_json_error(self):
        self.expect_error("/api/runs/abc", 400, "not a run id")
        self.expect_error("/api/runs/-1", 400, "not a run id")
        self.expect_error("/api/runs/1e3", 400, "not a run id")
        self.expect_error("/api/runs/99999999999", 400, "not a run id")
        self.expect_error("/api/runs/9999", 404, "no run 9999")
        self.expect_error("/api/replay", 400, "give run=ID")
        self.expect_error("/api/replay?run=0", 400, "exactly one of")
        self.expect_error("/api/replay?run=0&success=0&lineage=0", 400, "exactly one of")
        self.expect_error("/api/replay?run=x&success=0", 400, "not a run id")
        self.expect_error("/api/replay?run=0&success=-1", 400, "not a number")
        self.expect_error("/api/replay?run=9999&success=0", 404, "no run 9999")
        self.expect_error("/api/replay?run=0&success=99999", 404, "no success 99999")
        self.expect_error("/api/replay?run=0&lineage=99999", 404, "no lineage entry 99999")
        self.expect_error("/api/campaign?colour=red", 400, "unknown query parameter 'colour'")
        self.expect_error("/api/variants?variant=0", 400, "unknown query parameter 'variant'")
        self.expect_error("/api/replay?run=0&run=1&success=0", 400, "more than once")
        self.expect_error("/api/model/octopus", 404, "no model 'octopus'")
        self.expect_error("/api/nothing", 404, "no endpoint")

    def test_path_traversal_reaches_no_file(self):
        for path in ("/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/index.html/../../../../etc/passwd",
                     "/..%2f..%2f..%2fetc%2fpasswd", "/web/../../CMakeLists.txt", "//etc/passwd", "/app.js%00.html",
                     "/.%2e/.%2e/usr/share/javascript/three/three.min.js"):
            status, _, body = self.dash.request(path)
            self.assertIn(status, (400, 404), path)
            self.assertNotIn(b"root:", body, path)
            self.assertIn("error", json.loads(body), path)

    def test_huge_query_strings_and_writes_are_refused(self):
        self.expect_error("/api/campaign?x=" + "a" * 3000, 414, "at most 2048")
        status, _, body = self.dash.request("/api/campaign?x=" + "a" * 20000)
        self.assertEqual(status, 414)
        self.assertIn("error", json.loads(body))
        for method in ("POST", "PUT", "DELETE"):
            self.expect_error("/api/campaign", 405, "only reads", method=method)

    def test_a_foreign_host_header_is_refused(self):
        self.expect_error("/api/campaign", 403, "not this loopback dashboard", headers={"Host": "evil.example:80"})

    # ----- the token --------------------------------------------------------------------------------
    def test_a_token_is_checked_on_every_request(self):
        token_file = os.path.join(self.dir, "token")
        with open(token_file, "w") as f:
            f.write(TOKEN + "\n")
        dash = dp.Dashboard(self.db, "--token-file", token_file, log_dir=self.dir)
        try:
            for path in ("/", "/app.js", "/api/campaign", "/api/runs/0", "/api/replay?run=0&success=0"):
                status, _, body = dash.request(path)
                self.assertEqual(status, 401, path)
                self.assertIn("needs its token", json.loads(body)["error"])
            status, _, body = dash.request("/api/campaign", {"Authorization": "Bearer " + TOKEN[:-1] + "X"})
            self.assertEqual((status, json.loads(body)["error"]), (401, "wrong token"))
            self.assertEqual(dash.request("/api/campaign", {"Authorization": "Bearer " + TOKEN})[0], 200)
            status, headers, _ = dash.request("/?token=" + TOKEN)
            self.assertEqual(status, 200)
            self.assertIn("chainlab_token=" + TOKEN, headers["Set-Cookie"])
            self.assertIn("HttpOnly", headers["Set-Cookie"])
            self.assertEqual(dash.request("/api/runs", {"Cookie": "chainlab_token=" + TOKEN})[0], 200)
            self.assertEqual(dash.request("/api/runs", {"Cookie": "chainlab_token=nope"})[0], 401)
        finally:
            dash.close()

    def test_a_non_loopback_bind_without_a_token_refuses_to_start(self):
        out = subprocess.run([dp.chainlab(), "dashboard", "--db", self.db, "--bind", "0.0.0.0:0"],
                             capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 2, out.stderr)
        self.assertIn("--token-file", out.stderr)
        self.assertEqual(out.stdout, "")  # it never served

    def test_a_bad_token_file_refuses_to_start(self):
        short = os.path.join(self.dir, "short-token")
        with open(short, "w") as f:
            f.write("abc\n")
        for token_file, text in ((short, "16 to 4096"), (os.path.join(self.dir, "none"), "cannot read")):
            out = subprocess.run([dp.chainlab(), "dashboard", "--db", self.db, "--token-file", token_file],
                                 capture_output=True, text=True, timeout=30)
            self.assertEqual(out.returncode, 2, out.stderr)
            self.assertIn(text, out.stderr)

    # ----- databases refused at start, as chainlab report refuses them ------------------------------
    def test_missing_foreign_corrupt_and_newer_databases_are_refused(self):
        cases = {"missing": os.path.join(self.dir, "missing.db")}
        cases["text"] = os.path.join(self.dir, "text.db")
        with open(cases["text"], "w") as f:
            f.write("not a database at all, but long enough to have a header of sorts\n" * 20)
        cases["foreign"] = os.path.join(self.dir, "foreign.db")
        with sqlite3.connect(cases["foreign"]) as conn:
            conn.execute("CREATE TABLE t (x)")
        cases["newer"] = os.path.join(self.dir, "newer.db")
        shutil.copy(self.db, cases["newer"])
        with sqlite3.connect(cases["newer"]) as conn:
            conn.execute("UPDATE schema_version SET version = 99")
        cases["corrupt"] = os.path.join(self.dir, "corrupt.db")
        with open(self.db, "rb") as f:
            data = bytearray(f.read())
        data[100:len(data)] = b"\xa5" * (len(data) - 100)  # the header stays, every page is garbage
        with open(cases["corrupt"], "wb") as f:
            f.write(data)
        for name, path in cases.items():
            with self.subTest(name):
                out = subprocess.run([dp.chainlab(), "dashboard", "--db", path], capture_output=True, text=True,
                                     timeout=30)
                self.assertEqual(out.returncode, 2, f"{name}: {out.stderr}")
                self.assertIn(path, out.stderr)
                self.assertIn("chainlab dashboard: error:", out.stderr)
                report = subprocess.run([dp.chainlab(), "report", "--db", path, "--out",
                                         os.path.join(self.dir, "r-" + name)], capture_output=True, text=True,
                                        timeout=60)
                self.assertNotEqual(report.returncode, 0, f"{name}: chainlab report accepted it")

    # ----- last: nothing was written ------------------------------------------------------------
    def test_zz_the_database_file_is_unchanged(self):
        self.assertEqual(self.dash.request("/api/campaign")[0], 200)  # still serving
        self.assertEqual(dp.file_hash(self.db), self.hash_before)
        self.assertFalse(os.path.exists(self.db + "-wal") and os.path.getsize(self.db + "-wal") > 0)


if __name__ == "__main__":
    unittest.main()
