"""Open a report in headless Chromium: every image loaded? console errors? a screenshot.

Speaks the DevTools protocol over ``--remote-debugging-pipe`` (file descriptors 3 and 4,
NUL-terminated JSON), so nothing is installed besides Debian's ``chromium`` and no port is
opened. The page is loaded from disk (``file://``) in a fresh profile with networking
features off; the check collects ``Runtime.exceptionThrown``, console ``error`` calls and
``Log.entryAdded`` errors (a missing image is "Failed to load resource"), then asks the
page which ``<img>`` elements have no decoded pixels, and captures the full page as PNG.

CLI (a screenshot for a human)::

    python -m bench.report.browser DIR/report.html --screenshot shot.png [--width 1300]
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import fcntl
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: Chromium's flags: headless, no sandbox (root in a container), no background traffic
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--remote-debugging-pipe",
)


@dataclass
class PageCheck:
    """What the browser saw: ``images`` (src, loaded) of every ``<img>``, ``errors``
    (console errors, exceptions, failed loads), the page size (CSS px) and the PNG."""

    images: list[tuple[str, bool]] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    size: tuple[int, int] = (0, 0)
    png: bytes = b""

    @property
    def broken_images(self) -> list[str]:
        return [src for src, ok in self.images if not ok]


def chromium() -> str | None:
    """Path of the ``chromium`` executable, or None."""
    return shutil.which("chromium")


class _Pipe:
    """A DevTools-protocol connection over the two pipes of one Chromium process."""

    def __init__(self, proc: subprocess.Popen[bytes], to_fd: int, from_fd: int) -> None:
        self.proc, self.to_fd, self.from_fd = proc, to_fd, from_fd
        self.next_id = 0
        self.buf = b""
        self.events: list[dict[str, Any]] = []

    def _read_message(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("chromium did not answer in time")
            ready, _, _ = select.select([self.from_fd], [], [], left)
            if ready:
                chunk = os.read(self.from_fd, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the DevTools pipe")
                self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def call(
        self, method: str, params: dict[str, Any] | None = None, session: str | None = None,
        timeout_s: float = 30.0,
    ) -> dict[str, Any]:  # fmt: skip
        """Send one command; events that arrive meanwhile are kept in ``events``."""
        self.next_id += 1
        msg: dict[str, Any] = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_fd, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error'].get('message')}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_event(self, method: str, timeout_s: float = 30.0) -> dict[str, Any]:
        """The first event named ``method`` (already received or next)."""
        deadline = time.monotonic() + timeout_s
        for e in self.events:
            if e.get("method") == method:
                return e
        while True:
            e = self._read_message(deadline)
            self.events.append(e)
            if e.get("method") == method:
                return e


def _errors(events: list[dict[str, Any]]) -> list[str]:
    out = []
    for e in events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.exceptionThrown":
            out.append("exception: " + str(p.get("exceptionDetails", {}).get("text")))
        elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            args = [str(a.get("value", a.get("description", ""))) for a in p.get("args", [])]
            out.append("console: " + " ".join(args))
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            entry = p["entry"]
            out.append(f"log: {entry.get('text')} {entry.get('url', '')}".strip())
    return out


_IMAGES_JS = (
    "Array.from(document.images).map(i => [i.getAttribute('src'),"
    " i.complete && i.naturalWidth > 0])"
)


def check_page(html: str | Path, width: int = 1300, timeout_s: float = 60.0) -> PageCheck:
    """Load ``html`` in headless Chromium and return what it saw (see module docstring).

    Raises:
        RuntimeError: no ``chromium`` on PATH, or the browser failed.
        TimeoutError: the page did not load within ``timeout_s``.
    """
    exe = chromium()
    if exe is None:
        raise RuntimeError("chromium is not installed (apt-get install chromium)")
    url = Path(html).absolute().as_uri()
    with tempfile.TemporaryDirectory(prefix="vigil-chromium-") as profile:
        to_r, to_w = os.pipe()  # we write commands → chromium reads fd 3
        from_r, from_w = os.pipe()  # chromium writes replies on fd 4 → we read
        # child ends moved above 4 first, so that the dup2 onto 3 and 4 cannot clobber them
        child_r, child_w = (
            fcntl.fcntl(to_r, fcntl.F_DUPFD, 10),
            fcntl.fcntl(from_w, fcntl.F_DUPFD, 10),
        )
        os.close(to_r)
        os.close(from_w)

        def fds() -> None:
            os.dup2(child_r, 3)
            os.dup2(child_w, 4)

        proc = subprocess.Popen(
            [exe, *FLAGS, f"--user-data-dir={profile}", f"--window-size={width},900"],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            pass_fds=(3, 4),
            preexec_fn=fds,
        )
        os.close(child_r)
        os.close(child_w)
        pipe = _Pipe(proc, to_w, from_r)
        try:
            return _run(pipe, url, width, timeout_s)
        finally:
            with contextlib.suppress(RuntimeError, TimeoutError, OSError):
                pipe.call("Browser.close", timeout_s=5)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            os.close(to_w)
            os.close(from_r)


def _run(pipe: _Pipe, url: str, width: int, timeout_s: float) -> PageCheck:
    target = pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
    sid = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    for domain in ("Page", "Runtime", "Log"):
        pipe.call(f"{domain}.enable", session=sid)
    pipe.call(
        "Emulation.setDeviceMetricsOverride",
        {"width": width, "height": 900, "deviceScaleFactor": 1, "mobile": False},
        session=sid,
    )
    pipe.events.clear()
    pipe.call("Page.navigate", {"url": url}, session=sid)
    pipe.wait_event("Page.loadEventFired", timeout_s)
    res = pipe.call("Runtime.evaluate", {"expression": _IMAGES_JS, "returnByValue": True},
                    session=sid)  # fmt: skip
    images = [(str(s), bool(ok)) for s, ok in res["result"]["value"]]
    size = pipe.call("Page.getLayoutMetrics", session=sid)["cssContentSize"]
    w, h = int(size["width"]), int(size["height"])
    shot = pipe.call(
        "Page.captureScreenshot",
        {"format": "png", "captureBeyondViewport": True,
         "clip": {"x": 0, "y": 0, "width": w, "height": h, "scale": 1}},
        session=sid,
        timeout_s=timeout_s,
    )  # fmt: skip
    return PageCheck(images, _errors(pipe.events), (w, h), base64.b64decode(shot["data"]))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("html", type=Path)
    ap.add_argument("--screenshot", type=Path, help="write the full-page PNG here")
    ap.add_argument("--width", type=int, default=1300)
    a = ap.parse_args(argv)
    chk = check_page(a.html, a.width)
    if a.screenshot:
        a.screenshot.write_bytes(chk.png)
    print(f"{len(chk.images)} images, {len(chk.broken_images)} broken, "
          f"{len(chk.errors)} errors, page {chk.size[0]}x{chk.size[1]} px")  # fmt: skip
    for e in chk.broken_images + chk.errors:
        print("  " + e)
    return 1 if chk.broken_images or chk.errors else 0


if __name__ == "__main__":
    sys.exit(main())
