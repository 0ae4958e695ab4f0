"""Headless Chromium (Debian's `chromium`) driven through its DevTools protocol, for the dashboard's
browser tests and screenshots. Debian's python3-websocket carries the protocol; nothing else.

    with Browser() as b:
        b.open("http://127.0.0.1:8080/#runs")
        b.wait_for("document.querySelectorAll('#runs tbody tr').length > 0")
        b.screenshot("runs.png")

Chromium runs in a process group of its own with a fresh profile, sends no traffic of its own
(--disable-background-networking, no component updates or sync) and is ended by its process group
id when the Browser closes, also when a test fails. Every wait is bounded.
"""

import base64
import json
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time

import websocket  # Debian's python3-websocket

CHROMIUM = os.environ.get("CHAINLAB_CHROMIUM", "/usr/bin/chromium")
START_TIMEOUT_S = 30
COMMAND_TIMEOUT_S = 60
FLAGS = [
    "--headless", "--disable-gpu", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
    "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update",
    "--disable-sync", "--disable-extensions", "--disable-default-apps", "--mute-audio", "--hide-scrollbars",
    "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0",
]


class BrowserError(Exception):
    pass


class Browser:
    def __init__(self, width=1400, height=1000):
        if not os.access(CHROMIUM, os.X_OK):
            raise BrowserError(f"{CHROMIUM} is missing: install Debian's chromium (deploy/install-deps.sh)")
        self.profile = tempfile.mkdtemp(prefix="chainlab-chromium-")
        args = [CHROMIUM] + FLAGS + [f"--user-data-dir={self.profile}", f"--window-size={width},{height}"]
        if os.geteuid() == 0:
            args.append("--no-sandbox")  # Chromium refuses to run as root with its sandbox
        args.append("about:blank")
        self.log = open(os.path.join(self.profile, "chromium.log"), "w+")
        self.process = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=self.log, stderr=subprocess.STDOUT,
                                        start_new_session=True)
        self.ws = None
        self.next_id = 0
        try:
            self._connect(width, height)
        except Exception:
            self.close()
            raise

    def _connect(self, width, height):
        deadline = time.monotonic() + START_TIMEOUT_S
        url = None
        while url is None:
            self.log.seek(0)
            match = re.search(r"DevTools listening on (ws://\S+)", self.log.read())
            if match:
                url = match.group(1)
            elif self.process.poll() is not None:
                raise BrowserError(f"chromium exited with status {self.process.returncode}: {self._log_tail()}")
            elif time.monotonic() > deadline:
                raise BrowserError(f"chromium did not start within {START_TIMEOUT_S} s: {self._log_tail()}")
            else:
                time.sleep(0.1)
        browser = websocket.create_connection(url, timeout=COMMAND_TIMEOUT_S, suppress_origin=True)
        self.ws = browser
        target = self.command("Target.createTarget", url="about:blank")["targetId"]
        session = self.command("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.session = session
        self.command("Page.enable")
        self.command("Runtime.enable")
        self.command("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                     mobile=False)

    def _log_tail(self):
        self.log.seek(0)
        return self.log.read()[-2000:]

    def command(self, method, **params):
        """Sends one DevTools command (to the page once attached) and returns its result."""
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params}
        if getattr(self, "session", None) and not method.startswith("Target."):
            message["sessionId"] = self.session
        self.ws.send(json.dumps(message))
        deadline = time.monotonic() + COMMAND_TIMEOUT_S
        while time.monotonic() < deadline:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                return reply.get("result", {})
        raise BrowserError(f"{method}: no answer within {COMMAND_TIMEOUT_S} s")

    def open(self, url):
        self.command("Page.navigate", url=url)

    def evaluate(self, expression):
        """The value of a JavaScript expression in the page (promises awaited)."""
        result = self.command("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise BrowserError(f"{expression}: {result['exceptionDetails'].get('text')} "
                               f"{result['exceptionDetails'].get('exception', {}).get('description', '')}")
        return result["result"].get("value")

    def wait_for(self, expression, timeout=30, interval=0.2):
        """Waits until `expression` is truthy in the page; returns its value. BrowserError on timeout."""
        deadline = time.monotonic() + timeout
        last = None
        while time.monotonic() < deadline:
            try:
                value = self.evaluate(expression)
                if value:
                    return value
                last = value
            except BrowserError as e:
                last = str(e)
            time.sleep(interval)
        raise BrowserError(f"not true within {timeout} s: {expression} (last: {last!r})")

    def screenshot(self, path):
        data = self.command("Page.captureScreenshot", format="png")["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))
        return path

    def close(self):
        if self.ws is not None:
            try:
                self.ws.close()
            except OSError:
                pass
            self.ws = None
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGTERM)  # our own child's group: Chromium and its helpers
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout=10)
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
