"""`--metrics HOST:PORT` (docs/metrics.md) scraped for real: a `chainlab master` of a campaign and a
`chainlab worker` on 127.0.0.1, GET /metrics parsed with Debian's python3-prometheus-client (its
text-format parser, as Prometheus reads it), the values checked against SQL on the same database;
GET /healthz; the token off loopback; and `chainlab run --metrics`. Every process is started here,
tracked by its PID and ended by it (also when a test fails); every wait is bounded.
"""

import http.client
import os
import re
import signal
import sqlite3
import subprocess
import tempfile
import time
import unittest

from prometheus_client.parser import text_string_to_metric_families

START_TIMEOUT_S = 60
SETTLE_TIMEOUT_S = 60
SMALL_CONFIG = os.environ.get("CHAINLAB_SMALL_CONFIG", "")


def chainlab():
    binary = os.environ.get("CHAINLAB_BINARY")
    if not binary:
        raise unittest.SkipTest("CHAINLAB_BINARY is not set")
    return binary


def long_config(directory, factor):
    """The small campaign of the tests with `factor` times its budget per run."""
    with open(SMALL_CONFIG) as f:
        text = f.read()
    text, n = re.subn(r"per_run = (\d+)", lambda m: f"per_run = {int(m.group(1)) * factor}", text)
    assert n == 1, "no per_run in " + SMALL_CONFIG
    path = os.path.join(directory, "long.toml")
    with open(path, "w") as f:
        f.write(text)
    return path, int(re.search(r"per_run = (\d+)", text).group(1))


class Process:
    """A chainlab process of this test, its output in a file."""

    def __init__(self, args, log):
        self.log = log
        with open(log, "w") as out:
            self.popen = subprocess.Popen([chainlab(), *args], stdout=out, stderr=subprocess.STDOUT,
                                          stdin=subprocess.DEVNULL)

    def text(self):
        with open(self.log) as f:
            return f.read()

    def wait_for(self, pattern, timeout=START_TIMEOUT_S):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            match = re.search(pattern, self.text())
            if match:
                return match
            if self.popen.poll() is not None:
                break
            time.sleep(0.05)
        raise AssertionError(f"no {pattern!r} in {self.log}:\n{self.text()[-3000:]}")

    def stop(self, timeout=30):
        """SIGTERM by PID, then SIGKILL; the exit code."""
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGTERM)
            try:
                self.popen.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(timeout=timeout)
        return self.popen.returncode


def get(port, path, headers=None, host="127.0.0.1"):
    connection = http.client.HTTPConnection(host, port, timeout=10)
    try:
        connection.request("GET", path, headers=headers or {})
        response = connection.getresponse()
        return response.status, response.getheader("Content-Type", ""), response.read().decode()
    finally:
        connection.close()


def scrape(port, headers=None):
    """{(name, labels as a sorted tuple): value} of every sample, and the families' types."""
    status, content_type, body = get(port, "/metrics", headers)
    assert status == 200, f"/metrics answered {status}: {body}"
    assert content_type.startswith("text/plain; version=0.0.4"), content_type
    samples, types = {}, {}
    for family in text_string_to_metric_families(body):
        types[family.name] = family.type
        for sample in family.samples:
            samples[(sample.name, tuple(sorted(sample.labels.items())))] = sample.value
    return samples, types


def sql(db, query):
    connection = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=10)
    try:
        return connection.execute(query).fetchone()[0]
    finally:
        connection.close()


class MetricsScrapeTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory(prefix="chainlab-metrics-")
        self.processes = []

    def tearDown(self):
        for p in reversed(self.processes):
            p.stop()
        self.dir.cleanup()

    def path(self, name):
        return os.path.join(self.dir.name, name)

    def start(self, args, name):
        p = Process(args, self.path(name + ".log"))
        self.processes.append(p)
        return p

    def test_a_running_campaigns_scrape_reads_the_numbers_sql_gives(self):
        config, per_run = long_config(self.dir.name, 20)
        db = self.path("c.db")
        master = self.start(["master", "--db", db, "--create", "--config", config, "--bind", "tcp://127.0.0.1:*",
                             "--heartbeat-ms", "200", "-q",
                             "--metrics", "127.0.0.1:0"], "master")
        port = int(master.wait_for(r"metrics: http://127\.0\.0\.1:(\d+)/metrics").group(1))
        endpoint = master.wait_for(r"listening on (tcp://127\.0\.0\.1:\d+)").group(1)
        worker = self.start(["worker", "--connect", endpoint, "-j", "2", "--heartbeat-ms", "200"], "worker")

        # While it runs: two evaluators of this machine, their slots, health, the families' types.
        deadline = time.monotonic() + START_TIMEOUT_S
        status, _, body = get(port, "/healthz")  # between the bind and the loop's first report, or after it
        self.assertIn(status, (200, 503), body)
        while True:
            self.assertLess(time.monotonic(), deadline, f"no 2 workers evaluating after {START_TIMEOUT_S} s")
            if get(port, "/metrics")[0] == 503:  # the loop has not reported yet
                time.sleep(0.1)
                continue
            samples, types = scrape(port)
            if samples.get(("chainlab_workers", (("machine", "local"),))) == 2 and \
                    samples[("chainlab_evaluations_total", ())] > 0:
                break
            self.assertLess(time.monotonic(), deadline, f"no 2 workers evaluating after {START_TIMEOUT_S} s: {samples}")
            time.sleep(0.2)
        self.assertEqual(samples[("chainlab_worker_slots", (("machine", "local"),))], 2)
        self.assertEqual(sql(db, "SELECT count(*) FROM workers"), 2)
        self.assertEqual(sql(db, "SELECT sum(capacity) FROM workers"), 2)
        self.assertEqual(types["chainlab_evaluations"], "counter")
        self.assertEqual(types["chainlab_store_commit_seconds"], "summary")
        self.assertEqual(types["chainlab_runs"], "gauge")
        self.assertEqual(sum(v for (name, _), v in samples.items() if name == "chainlab_runs"), 8)
        self.assertEqual(samples[("chainlab_healthy", ())], 1)
        status, _, body = get(port, "/healthz")
        self.assertEqual(status, 200, body)
        self.assertTrue(body.startswith("ok: the loop turns and the store commits"), body)
        self.assertGreater(samples[("chainlab_store_commit_seconds_count", ())], 0)
        self.assertGreater(samples[("chainlab_evaluations_per_second", ())], 0)

        # The workers stop: the master goes on, its numbers settle, and every one of them equals SQL's.
        self.assertEqual(worker.stop(), 0, worker.text()[-2000:])
        done = sql(db, "SELECT count(*) FROM runs WHERE status = 'done'")
        self.assertLess(done, 8, "the campaign completed before the workers stopped: nothing left to compare live")
        deadline = time.monotonic() + SETTLE_TIMEOUT_S
        while True:
            samples, _ = scrape(port)
            expected = {
                ("chainlab_evaluations_total", ()): sql(db, "SELECT sum(evaluations) FROM runs"),
                ("chainlab_results_confirmed_total", ()): sql(db, "SELECT total(results_verified) FROM workers"),
                ("chainlab_results_self_confirmed_total", ()):
                    sql(db, "SELECT total(results_self_confirmed) FROM workers"),
                ("chainlab_results_disputed_total", ()): sql(db, "SELECT total(disagreements) FROM workers"),
                ("chainlab_workers_cut_off", ()): sql(db, "SELECT count(*) FROM workers WHERE status = 'cut_off'"),
                ("chainlab_budget_spent", (("unit", "steps"),)):
                    sql(db, f"SELECT total(min(steps_spent, {per_run})) FROM runs"),
                ("chainlab_budget_total", (("unit", "steps"),)): 8 * per_run,
            }
            for state in ("initial", "child", "reevaluate", "done"):
                expected[("chainlab_runs", (("state", state),))] = \
                    sql(db, f"SELECT count(*) FROM runs WHERE status = '{state}'")
            got = {key: samples.get(key) for key in expected}
            no_workers = not any(name == "chainlab_workers" for name, _ in samples)
            if got == {k: float(v) for k, v in expected.items()} and no_workers:
                break
            self.assertLess(time.monotonic(), deadline, f"scrape {got} (workers gone: {no_workers}) != SQL {expected}")
            time.sleep(0.5)
        self.assertGreater(samples[("chainlab_results_self_confirmed_total", ())], 0,
                           "one machine's campaign self-confirms what reaches the lineage")
        self.assertEqual(samples[("chainlab_evaluations_in_flight", ())], 0)
        info = [labels for (name, labels) in samples if name == "chainlab_campaign_info"]
        self.assertEqual(dict(info[0])["campaign"], "small")
        # Only GET and HEAD; a page elsewhere cannot reach it by DNS rebinding; unknown paths are 404.
        self.assertEqual(get(port, "/nowhere")[0], 404)
        connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        connection.request("POST", "/metrics", body="x")
        self.assertEqual(connection.getresponse().status, 405)
        connection.close()
        self.assertEqual(get(port, "/metrics", {"Host": "evil.example.org"})[0], 403)

        self.assertEqual(master.stop(), 130, master.text()[-2000:])
        with self.assertRaises(OSError):
            get(port, "/healthz")

    def test_off_loopback_only_with_a_token(self):
        db = self.path("c.db")
        refused = subprocess.run([chainlab(), "master", "--db", db, "--create", "--config", SMALL_CONFIG,
                                  "--bind", "tcp://127.0.0.1:*", "-q", "--metrics", "0.0.0.0:0"],
                                 capture_output=True, text=True, timeout=60)
        self.assertEqual(refused.returncode, 2, refused.stderr)
        self.assertIn("--metrics 0.0.0.0 is reachable from other machines: give --metrics-token-file", refused.stderr)
        self.assertFalse(os.path.exists(db), "a refused --metrics left a database behind")
        token = "metrics-token-0123456789abcdef"
        with open(self.path("token"), "w") as f:
            f.write(token + "\n")
        master = self.start(["master", "--db", db, "--create", "--config", SMALL_CONFIG, "--bind",
                             "tcp://127.0.0.1:*", "-q", "--metrics", "0.0.0.0:0", "--metrics-token-file",
                             self.path("token")], "master")
        port = int(master.wait_for(r"metrics: http://0\.0\.0\.0:(\d+)/metrics").group(1))
        master.wait_for(r"listening on tcp://")
        self.assertEqual(get(port, "/metrics")[0], 401)
        self.assertEqual(get(port, "/metrics", {"Authorization": "Bearer wrong-token-0123456789"})[0], 401)
        deadline = time.monotonic() + START_TIMEOUT_S
        while get(port, "/healthz", {"Authorization": "Bearer " + token})[0] != 200:
            self.assertLess(time.monotonic(), deadline, "/healthz never answered 200")
            time.sleep(0.2)
        samples, _ = scrape(port, {"Authorization": "Bearer " + token})
        self.assertEqual(samples[("chainlab_runs", (("state", "initial"),))], 8)

    def test_run_serves_metrics_until_its_campaign_is_complete(self):
        db = self.path("r.db")
        run = self.start(["run", "--db", db, "--config", SMALL_CONFIG, "-j", "2", "-q", "--metrics",
                          "127.0.0.1:0"], "run")
        port = int(run.wait_for(r"metrics: http://127\.0\.0\.1:(\d+)/metrics").group(1))
        seen = 0
        deadline = time.monotonic() + 300
        while run.popen.poll() is None and time.monotonic() < deadline:
            try:
                samples, _ = scrape(port)
                seen = max(seen, int(samples[("chainlab_evaluations_total", ())]))
            except (OSError, AssertionError):
                pass  # before the loop's first report, or after its end
            time.sleep(0.2)
        self.assertEqual(run.popen.wait(timeout=60), 0, run.text()[-2000:])
        self.assertGreater(seen, 0, "no scrape while the campaign ran")
        self.assertLessEqual(seen, sql(db, "SELECT sum(evaluations) FROM runs"))


if __name__ == "__main__":
    unittest.main()
