"""Headless Chromium driven through its DevTools protocol, for tests of the pages nwn writes.

No driver package is needed: Chromium started with ``--remote-debugging-pipe`` reads protocol
commands from file descriptor 3 and writes answers and events to descriptor 4, one JSON
message per NUL-terminated chunk. :class:`Browser` opens one page, records every console
message, script error, log entry and network request, and offers the few actions the tests
need: evaluate, type into a field, click an element where a user would (a real mouse event at
its centre).

Tests skip with the reason when no Chromium is installed (``apt-get install chromium``).
"""

from __future__ import annotations

import json
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

__all__ = ["BROWSERS", "Browser", "browser_executable"]

BROWSERS = ("chromium", "chromium-browser", "google-chrome")


def browser_executable() -> str:
    """The installed Chromium, or skip the test with the reason."""
    for name in BROWSERS:
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("no headless browser: install Chromium (apt-get install chromium) to run the page tests")


#: Runs in the child: put the two pipe ends on descriptors 3 and 4 (via copies above 9, so that
#: neither move overwrites the other) and become the browser.
_LAUNCH = ("import fcntl, os, sys\n"
           "high = [fcntl.fcntl(int(fd), fcntl.F_DUPFD, 10) for fd in sys.argv[1:3]]\n"
           "os.dup2(high[0], 3); os.dup2(high[1], 4)\n"
           "os.execv(sys.argv[3], sys.argv[3:])\n")


class BrowserError(AssertionError):
    """The browser did not answer, or answered a command with an error."""


class Browser:
    """One headless Chromium with one page; use as a context manager.

    ``console`` collects console messages, uncaught exceptions and log entries (CSP violations
    arrive as log entries); ``requests`` every URL the page asked for.
    """

    def __init__(self, profile: Path, width: int = 1400, height: int = 900, timeout: float = 60.0):
        self.timeout = timeout
        self.console: list[str] = []
        self.requests: list[str] = []
        self._events: queue.Queue = queue.Queue()
        self._answers: dict[int, dict] = {}
        self._lock = threading.Condition()
        self._next = 0
        to_child, self._commands = os.pipe()
        self._replies, from_child = os.pipe()
        exe = browser_executable()
        args = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
                "--remote-debugging-pipe", f"--user-data-dir={profile}", f"--window-size={width},{height}",
                "about:blank"]
        self.process = subprocess.Popen([sys.executable, "-c", _LAUNCH, str(to_child), str(from_child), exe, *args],
                                        pass_fds=(to_child, from_child), stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL)
        os.close(to_child)
        os.close(from_child)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Network", "Page"):
            self.call(f"{domain}.enable", session=True)

    # -- protocol

    def _read(self) -> None:
        buffer = b""
        while True:
            try:
                chunk = os.read(self._replies, 1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                with self._lock:
                    self._answers[-1] = {"error": {"message": "the browser closed the pipe"}}
                    self._lock.notify_all()
                return
            buffer += chunk
            while b"\0" in buffer:
                raw, buffer = buffer.split(b"\0", 1)
                message = json.loads(raw)
                if "id" in message:
                    with self._lock:
                        self._answers[message["id"]] = message
                        self._lock.notify_all()
                else:
                    self._record(message)

    def _record(self, message: dict) -> None:
        method, params = message.get("method"), message.get("params", {})
        if method == "Runtime.consoleAPICalled":
            texts = [str(a.get("value", a.get("description", ""))) for a in params.get("args", [])]
            self.console.append(f"console.{params.get('type')}: {' '.join(texts)}")
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            self.console.append(f"exception: {details.get('exception', {}).get('description') or details.get('text')}")
        elif method == "Log.entryAdded":
            entry = params.get("entry", {})
            self.console.append(f"log.{entry.get('level')} ({entry.get('source')}): {entry.get('text')}")
        elif method == "Network.requestWillBeSent":
            self.requests.append(params.get("request", {}).get("url", ""))
        self._events.put(message)

    def call(self, method: str, params: dict | None = None, session: bool = False) -> dict:
        """Send one command and wait for its answer (``session``: to the page, else to the browser)."""
        with self._lock:
            self._next += 1
            ident = self._next
        message: dict[str, Any] = {"id": ident, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = self.session
        os.write(self._commands, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        with self._lock:
            while ident not in self._answers and -1 not in self._answers:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise BrowserError(f"no answer to {method} within {self.timeout:g} s")
                self._lock.wait(left)
            answer = self._answers.pop(ident, None) or self._answers[-1]
        if "error" in answer:
            raise BrowserError(f"{method}: {answer['error'].get('message')}")
        return answer.get("result", {})

    # -- the page

    def open(self, page: Path, ready: str = "document.documentElement.dataset.nwnRendered === '1'") -> float:
        """Load ``page`` and wait until the ``ready`` expression is true; returns the seconds it took."""
        start = time.monotonic()
        self.call("Page.navigate", {"url": page.resolve().as_uri()}, session=True)
        self.wait_for(ready)
        return time.monotonic() - start

    def wait_for(self, expression: str, timeout: float | None = None) -> None:
        deadline = time.monotonic() + (timeout or self.timeout)
        while not self._true(expression):
            if time.monotonic() > deadline:
                raise BrowserError(f"still false after {timeout or self.timeout:g} s: {expression}; "
                                   f"console: {self.console}")
            time.sleep(0.05)

    def _true(self, expression: str) -> bool:
        try:
            return bool(self.evaluate(f"!!({expression})"))
        except BrowserError:  # the page is still being replaced by the navigation
            return False

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (JSON-serialisable results)."""
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": True}, session=True)
        if "exceptionDetails" in result:
            raise BrowserError(f"{expression}: {result['exceptionDetails'].get('text')}")
        return result.get("result", {}).get("value")

    def type_into(self, selector: str, text: str) -> None:
        """Focus a field and type ``text`` as keyboard input (fires the input event)."""
        self.evaluate(f"document.querySelector({json.dumps(selector)}).focus()")
        self.call("Input.insertText", {"text": text}, session=True)

    def click(self, selector: str) -> None:
        """A real mouse click at the centre of the element's box (it must be in view)."""
        box = self.evaluate(f"(() => {{ const e = document.querySelector({json.dumps(selector)}); if (!e) return null;"
                            " const r = e.getBoundingClientRect(); return [r.left + r.width / 2, r.top + r.height / 2,"
                            " r.width, r.height]; })()")
        if box is None:
            raise BrowserError(f"no element {selector}")
        x, y = box[0], box[1]
        for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
            button = "none" if kind == "mouseMoved" else "left"
            self.call("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": button, "clickCount": 1},
                      session=True)

    def close(self) -> None:
        try:
            self.call("Browser.close")
        except BrowserError:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        for fd in (self._commands, self._replies):
            try:
                os.close(fd)
            except OSError:
                pass

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
