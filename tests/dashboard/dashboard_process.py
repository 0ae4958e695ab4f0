"""Real chainlab processes for the dashboard's tests: campaigns run with `chainlab run`, a
`chainlab dashboard` on 127.0.0.1 with a free port, HTTP requests to it, and the report's tables.
Every process is started here, tracked by its PID and ended by it (also when a test fails); every
wait is bounded. Standard library only.
"""

import hashlib
import http.client
import json
import os
import re
import signal
import subprocess
import time

START_TIMEOUT_S = 20
HTTP_TIMEOUT_S = 30


def chainlab():
    binary = os.environ.get("CHAINLAB_BINARY")
    if not binary:
        import unittest
        raise unittest.SkipTest("CHAINLAB_BINARY is not set")
    return binary


def write_config(directory, name, toml):
    path = os.path.join(directory, name + ".toml")
    with open(path, "w") as f:
        f.write(toml)
    return path


def run_campaign(db, config, timeout=600):
    subprocess.run([chainlab(), "run", "--db", db, "--config", config, "-j", "2", "-q"], check=True,
                   timeout=timeout, stdout=subprocess.DEVNULL)


def start_campaign(db, config, log):
    """`chainlab run` in the background (a Popen, stdout and stderr to the file `log`)."""
    with open(log, "w") as out:  # the child keeps its own descriptor
        return subprocess.Popen([chainlab(), "run", "--db", db, "--config", config, "-j", "2"],
                                stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)


def stop(process, timeout=20):
    """Ends a process this test started, by its PID: SIGTERM, then SIGKILL."""
    if process is None or process.poll() is not None:
        return
    process.send_signal(signal.SIGTERM)
    try:
        process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait(timeout=timeout)


def file_hash(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


class Dashboard:
    """A `chainlab dashboard --db DB --bind 127.0.0.1:0 [extra]`, its port read from its first line."""

    def __init__(self, db, *extra, log_dir):
        self.log = os.path.join(log_dir, f"dashboard-{time.monotonic_ns()}.log")
        self.out = open(self.log, "w+")
        self.process = subprocess.Popen([chainlab(), "dashboard", "--db", db, "--bind", "127.0.0.1:0", *extra],
                                        stdout=self.out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        deadline = time.monotonic() + START_TIMEOUT_S
        self.port = None
        while self.port is None:
            self.out.seek(0)
            match = re.search(r"http://127\.0\.0\.1:(\d+)/", self.out.read())
            if match:
                self.port = int(match.group(1))
            elif self.process.poll() is not None or time.monotonic() > deadline:
                self.close()
                self.out.seek(0)
                raise RuntimeError(f"the dashboard did not start: {self.out.read()}")
            else:
                time.sleep(0.05)
        self.url = f"http://127.0.0.1:{self.port}/"

    def request(self, path, headers=None, method="GET"):
        """(status, headers, body bytes) of one request to the dashboard; the path is sent as given."""
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=HTTP_TIMEOUT_S)
        try:
            conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
            all_headers = {"Host": f"127.0.0.1:{self.port}"}
            all_headers.update(headers or {})
            for k, v in all_headers.items():
                conn.putheader(k, v)
            conn.endheaders()
            res = conn.getresponse()
            return res.status, dict(res.getheaders()), res.read()
        finally:
            conn.close()

    def json(self, path, headers=None):
        status, _, body = self.request(path, headers)
        return status, json.loads(body)

    def replay(self, query, timeout=180):
        """The finished replay of `query` (e.g. 'run=0&success=3'), polling while it is queued or running."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            status, body = self.json("/api/replay?" + query)
            if status != 202:
                return status, body
            time.sleep(0.3)
        raise AssertionError(f"replay {query} did not finish within {timeout} s")

    def close(self):
        stop(self.process)
        self.out.close()


def report_tables(db, out_dir):
    """{table id: [rows of cells]} of `chainlab report --db DB --out OUT_DIR`'s report.md."""
    subprocess.run([chainlab(), "report", "--db", db, "--out", out_dir], check=True, timeout=600,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(out_dir, "report.md")) as f:
        lines = f.read().splitlines()
    tables, current = {}, None
    for line in lines:
        match = re.match(r"<!-- table: (\S+) -->", line)
        if match:
            current = match.group(1)
            tables[current] = []
        elif current and line.startswith("|"):
            if not line.startswith("|---"):
                tables[current].append([c.strip() for c in line.strip("|").split("|")])
        elif current and not line.strip():
            current = None
    return tables


def fig4_cell_text(cell, best, last):
    """A Fig. 4 cell of the dashboard's JSON written as report.py writes it."""
    f = lambda v: "n/a" if v is None else f"{v:.4f}"  # noqa: E731
    text = f"{f(cell['mean'])} ± {f(cell['se'])}"
    if cell["n"] != best:
        text += f" (n={cell['n']})"
    if last and cell["not_done"]:
        text += f" ({cell['not_done']} not done)"
    return text


def fig4_rows(fig4, trial_numbers):
    """{regime: [rows]} of the dashboard's /api/fig4 written like the report's fig4-regime-G tables, in
    the API's order; trial_numbers: /api/campaign's (a trial's number by its position in the config)."""
    result = {}
    for r in fig4["regimes"]:
        rows = []
        for t in r["trials"]:
            best = len(t["best_runs"])
            rows.append([str(trial_numbers[t["trial"]]), f"{t['initial_distance']:.2f}", f"{best} of {t['runs']}",
                         " ".join(str(i) for i in t["best_runs"])] +
                        [fig4_cell_text(c, best, k == len(t["cells"]) - 1) for k, c in enumerate(t["cells"])])
        result[r["regime"]] = rows
    return result
