#!/usr/bin/python3
"""The dashboard's door (docs/dashboard.md, "The door: slow and greedy clients") against a real
`chainlab dashboard` process: clients that send half a request and wait must starve no one.

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/dashboard \
      -p test_dashboard_door.py -v

Every connection goes to 127.0.0.1 from an address of 127/8 (Linux lets a socket bind any of them):
the slow clients from 127.0.0.1 or from 127.0.1.x, the well-behaved client from 127.0.0.2. Each test
starts its own dashboard on one small real database and stops it by its PID; every wait is bounded
(the whole file takes well under a minute, against a server without the door too).
"""

import errno
import http.client
import json
import os
import selectors
import shutil
import socket
import sys
import tempfile
import threading
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dashboard_process as dp  # noqa: E402

CAMPAIGN = """
[campaign]
name = "dashboard-door"
seed = 11
regimes = ["quadruped"]
initial_distances = [0.0]
runs_per_trial = 2
[budget]
unit = "steps"
per_run = 2000
"""
# The door's limits as docs/dashboard.md states them (their one definition: dashboard/door.h).
HEAD_DEADLINE_S = 2.5  # kRequestHeadDeadline: a request head not complete by then is dropped
PER_ADDRESS = 8  # kConnectionsPerAddress: open connections one address may hold
MARGIN_S = 1.5  # for this shared, loaded machine (the door looks at its deadlines at least every 0.1 s)
AT_ONCE_S = 1.0  # "closed at once": within this time of connecting

SLOW = 300  # half-request connections
GOOD = 50  # well-behaved requests while they are held
GOOD_SPACING_S = 0.1
GOOD_TIMEOUT_S = 3.0  # a request not answered within this is not answered
QUICK_S = 1.0  # "quickly": the slowest of the good answers


class SlowClients:
    """`count` connections to 127.0.0.1:`port`, the i-th from sources[i % len(sources)], each sending
    half a request (a request line and a Host header, not the empty line that ends the head) and
    then waiting. With `reopen`, a connection the server closes is opened again (from the same
    source) until `seconds` have passed. One thread, non-blocking sockets (selectors); it stops
    `seconds` after start() and closes every socket it opened."""

    def __init__(self, port, sources, count, seconds, reopen):
        self.port, self.sources, self.count, self.seconds, self.reopen = port, sources, count, seconds, reopen
        self.half = f"GET /api/campaign HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n".encode()
        self.records = []  # per connection: {"source", "sent": time or None, "closed": time or None}
        self.sent = 0
        self.all_sent = threading.Event()  # once `count` connections have sent their half request
        self.thread = threading.Thread(target=self.run, daemon=True)

    def start(self):
        self.end = time.monotonic() + self.seconds
        self.thread.start()
        return self

    def join(self):
        self.thread.join(timeout=self.seconds + 10)
        assert not self.thread.is_alive(), "the slow clients did not stop"

    def open(self, sel, source):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.setblocking(False)
        s.bind((source, 0))
        record = {"source": source, "sent": None, "closed": None}
        self.records.append(record)
        if s.connect_ex(("127.0.0.1", self.port)) not in (0, errno.EINPROGRESS):
            record["closed"] = time.monotonic()  # refused at once
            s.close()
            return
        sel.register(s, selectors.EVENT_WRITE, record)

    def run(self):
        sel = selectors.DefaultSelector()
        end = self.end
        try:
            for i in range(self.count):
                self.open(sel, self.sources[i % len(self.sources)])
            while time.monotonic() < end:
                for key, events in sel.select(timeout=0.05):
                    s, record = key.fileobj, key.data
                    if events & selectors.EVENT_WRITE:  # connected (or failed to)
                        if s.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR) == 0:
                            try:
                                s.send(self.half)
                                record["sent"] = time.monotonic()
                                sel.modify(s, selectors.EVENT_READ, record)
                                self.sent += 1
                                if self.sent >= self.count:
                                    self.all_sent.set()
                                continue
                            except OSError:
                                pass
                    else:  # readable: the server answered or closed
                        try:
                            if s.recv(4096):
                                continue  # an answer (e.g. 431): wait for the close
                        except (BlockingIOError, InterruptedError):
                            continue
                        except OSError:
                            pass
                    record["closed"] = time.monotonic()
                    sel.unregister(s)
                    s.close()
                    if self.reopen and time.monotonic() < end:
                        self.open(sel, record["source"])
        finally:
            for key in list(sel.get_map().values()):
                key.fileobj.close()
            sel.close()
            self.all_sent.set()


def good_requests(port, paths, spacing, timeout, until):
    """Each of `paths` in turn from 127.0.0.2, `spacing` s apart, none asked after time `until`:
    [(path, status or error text, body, seconds)]."""
    results = []
    for path in paths:
        started = time.monotonic()
        if started > until:
            results.append((path, "not asked: out of time", b"", 0.0))
            continue
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout, source_address=("127.0.0.2", 0))
        try:
            conn.request("GET", path, headers={"Host": f"127.0.0.1:{port}"})
            res = conn.getresponse()
            results.append((path, res.status, res.read(), time.monotonic() - started))
        except OSError as e:
            results.append((path, f"{type(e).__name__}: {e}", b"", time.monotonic() - started))
        finally:
            conn.close()
        time.sleep(max(0.0, spacing - (time.monotonic() - started)))
    return results


class DashboardDoor(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="chainlab-dashboard-door-")
        cls.addClassCleanup(shutil.rmtree, cls.dir, True)
        cls.db = os.path.join(cls.dir, "c.db")
        dp.run_campaign(cls.db, dp.write_config(cls.dir, "c", CAMPAIGN), timeout=120)

    def setUp(self):
        self.dash = dp.Dashboard(self.db, log_dir=self.dir)
        self.addCleanup(self.dash.close)

    def check_good_answers(self, results):
        """Every good request answered 200, quickly, with the campaign's JSON."""
        self.assertEqual([r[:2] for r in results if r[1] != 200][:5], [], "good requests not answered")
        for path, _, body, seconds in results:
            data = json.loads(body)
            if path == "/api/campaign":
                self.assertEqual((data["name"], data["total_runs"]), ("dashboard-door", 2))
            else:
                self.assertEqual([r["run_id"] for r in data], [0, 1])
        self.assertLess(max(r[3] for r in results), QUICK_S)

    def hold_and_ask(self, sources, seconds, reopen):
        """SLOW half-request connections from `sources` held while GOOD requests are asked; prints
        what happened to both."""
        slow = SlowClients(self.dash.port, sources, SLOW, seconds, reopen).start()
        self.addCleanup(slow.join)
        self.assertTrue(slow.all_sent.wait(timeout=seconds), "the slow clients did not all connect")
        paths = ["/api/campaign" if i % 2 == 0 else "/api/runs" for i in range(GOOD)]
        results = good_requests(self.dash.port, paths, GOOD_SPACING_S, GOOD_TIMEOUT_S, until=slow.end)
        slow.join()
        answered = sum(r[1] == 200 for r in results)
        print(f"\n  good: {answered} of {len(results)} answered 200, the slowest in "
              f"{max(r[3] for r in results):.3f} s", file=sys.stderr)
        return slow, results

    def slow_summary(self, slow):
        """(connections that sent their half request, closed by the server within AT_ONCE_S, closed
        later, open at the end though sent longer than the deadline and margin before it)."""
        sent = [r for r in slow.records if r["sent"] is not None]
        at_once = [r for r in sent if r["closed"] is not None and r["closed"] - r["sent"] < AT_ONCE_S]
        later = [r for r in sent if r["closed"] is not None and r["closed"] - r["sent"] >= AT_ONCE_S]
        overdue = [r for r in sent if r["closed"] is None and slow.end - r["sent"] > HEAD_DEADLINE_S + MARGIN_S]
        longest = max((r["closed"] - r["sent"] for r in later), default=0.0)
        print(f"  slow: {len(sent)} sent half a request; closed by the server: {len(at_once)} within {AT_ONCE_S} s, "
              f"{len(later)} later (the longest held {longest:.2f} s); {len(overdue)} still open past "
              f"{HEAD_DEADLINE_S + MARGIN_S} s", file=sys.stderr)
        return sent, at_once, later, overdue, longest

    def test_300_half_requests_from_one_address_get_its_cap_and_starve_no_one(self):
        slow, results = self.hold_and_ask(["127.0.0.1"], seconds=HEAD_DEADLINE_S + MARGIN_S + 3, reopen=False)
        sent, at_once, later, overdue, longest = self.slow_summary(slow)
        self.check_good_answers(results)
        self.assertEqual(len(sent), SLOW)
        # Beyond the address's cap: closed at once. The PER_ADDRESS within it: held, then dropped.
        self.assertEqual(len(at_once), SLOW - PER_ADDRESS)
        self.assertEqual(len(later), PER_ADDRESS)
        self.assertEqual(overdue, [])
        self.assertLess(longest, HEAD_DEADLINE_S + MARGIN_S)

    def test_300_half_requests_from_many_addresses_are_dropped_at_their_deadline_and_starve_no_one(self):
        # 38 addresses, none beyond its cap: all 300 are held until their deadline, and opened again.
        sources = [f"127.0.1.{i}" for i in range(1, 1 + (SLOW + PER_ADDRESS - 1) // PER_ADDRESS)]
        slow, results = self.hold_and_ask(sources, seconds=GOOD * GOOD_SPACING_S + HEAD_DEADLINE_S + MARGIN_S,
                                          reopen=True)
        sent, at_once, later, overdue, longest = self.slow_summary(slow)
        self.check_good_answers(results)
        self.assertEqual(at_once, [])  # within the cap: held until the deadline
        self.assertGreaterEqual(len(later), SLOW)  # each of the first 300, at least
        self.assertEqual(overdue, [])
        self.assertLess(longest, HEAD_DEADLINE_S + MARGIN_S)

    def refused_answer(self, request):
        """Writes `request` in one go (blocking until the server took it all), then reads the answer
        to the end: (the answer's bytes, the error that ended reading or sending, if any)."""
        answer = b""
        with socket.create_connection(("127.0.0.1", self.dash.port), timeout=GOOD_TIMEOUT_S,
                                      source_address=("127.0.0.3", 0)) as s:
            try:
                s.sendall(request)
                while chunk := s.recv(65536):
                    answer += chunk
            except OSError as e:  # ECONNRESET: the server closed with the request unread
                return answer, e
        return answer, None

    def test_an_overlong_request_line_is_answered_414_not_reset(self):
        for size in (100_000, 1_000_000):
            answer, error = self.refused_answer(b"GET /" + b"a" * size)
            self.assertIsNone(error, f"{size} bytes: {error!r}")
            self.assertTrue(answer.startswith(b"HTTP/1.1 414 URI Too Long\r\n"), answer[:100])
            body = json.loads(answer.split(b"\r\n\r\n", 1)[1])
            self.assertEqual(body["status"], 414)

    def test_overlong_headers_are_answered_431_not_reset(self):
        for size in (100_000, 1_000_000):
            head = f"GET /api/runs HTTP/1.1\r\nHost: 127.0.0.1:{self.dash.port}\r\nX-Big: ".encode()
            answer, error = self.refused_answer(head + b"b" * size)
            self.assertIsNone(error, f"{size} bytes: {error!r}")
            self.assertTrue(answer.startswith(b"HTTP/1.1 431 Request Header Fields Too Large\r\n"), answer[:100])
        # The refused connections are closed and their places given back: good requests still pass.
        self.check_good_answers(good_requests(self.dash.port, ["/api/campaign"] * 3, 0.05, GOOD_TIMEOUT_S,
                                              until=time.monotonic() + 5))

    def test_an_answer_closes_its_connection(self):
        # A second request on the same connection would not pass the door's deadline: none is read.
        with socket.create_connection(("127.0.0.1", self.dash.port), timeout=GOOD_TIMEOUT_S,
                                      source_address=("127.0.0.2", 0)) as s:
            request = f"GET /api/runs HTTP/1.1\r\nHost: 127.0.0.1:{self.dash.port}\r\n\r\n".encode()
            s.sendall(request + request)
            answer, closed = b"", False
            try:
                while chunk := s.recv(65536):
                    answer += chunk
                closed = True
            except TimeoutError:
                pass
        self.assertTrue(answer.startswith(b"HTTP/1.1 200"), answer[:100])
        self.assertIn(b"\r\nConnection: close\r\n", answer)
        self.assertEqual(answer.count(b"HTTP/1.1 "), 1, "a second request was answered on the same connection")
        self.assertTrue(closed, f"the connection was still open {GOOD_TIMEOUT_S} s after the answer")

if __name__ == "__main__":
    unittest.main()
