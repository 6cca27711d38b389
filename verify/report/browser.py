"""Open the report in headless Chromium: every image loads, the console stays clean, and
screenshots are written.

The browser is driven through the Chrome DevTools protocol over a pipe
(``--remote-debugging-pipe``: JSON messages separated by NUL bytes on file descriptors 3 and
4), with the standard library only. The page is loaded from disk (``file://``), as a reader
opens it; then the images' ``naturalWidth`` is read in the page, console errors, uncaught
exceptions and failed loads are collected from the ``Runtime`` and ``Log`` domains, and the
whole page is captured as PNGs of at most :data:`MAX_HEIGHT` px each (Chromium's capture
stops near 16384 px): ``report.png`` from the top, then ``report-2.png``, ... for the rest.
"""

from __future__ import annotations

import base64
import contextlib
import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from verify.output import check_target, write_file

#: Flags of a headless run that touches neither the network nor a profile.
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--remote-debugging-pipe",
)
#: Width of the page [CSS px], and the height of each screenshot tile at most.
WIDTH = 1280
MAX_HEIGHT = 16000


class BrowserError(RuntimeError):
    """Chromium is missing, crashed or did not answer in time."""


@dataclass
class BrowserCheck:
    """What the browser saw: each image's source and whether it loaded, the errors."""

    images: dict[str, bool] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)
    #: The tiles of the page, from the top (:func:`tile_paths`).
    screenshots: list[Path] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return bool(self.images) and all(self.images.values()) and not self.errors

    def describe(self) -> str:
        broken = [src for src, loaded in self.images.items() if not loaded]
        parts = [f"{len(self.images) - len(broken)} of {len(self.images)} images loaded"]
        if broken:
            parts.append(f"broken: {', '.join(broken)}")
        parts.append(
            f"{len(self.errors)} console errors" + (f": {self.errors}" if self.errors else "")
        )
        return "; ".join(parts)


def tile_paths(screenshot: Path, height: int) -> list[Path]:
    """The files of a page ``height`` px high: ``screenshot``, then ``<stem>-2<suffix>``, ..."""
    count = max(1, -(-height // MAX_HEIGHT))
    return [screenshot] + [
        screenshot.with_name(f"{screenshot.stem}-{i}{screenshot.suffix}")
        for i in range(2, count + 1)
    ]


def find_chromium() -> str | None:
    """The Chromium executable on ``PATH`` (Debian's ``chromium``), or ``None``."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class _Pipe:
    """The DevTools protocol over the pair of pipes of ``--remote-debugging-pipe``."""

    def __init__(self, write_fd: int, read_fd: int, timeout: float) -> None:
        self.write_fd, self.read_fd = write_fd, read_fd
        self.deadline = time.monotonic() + timeout
        self.buffer = b""
        self.next_id = 0
        self.events: list[dict] = []

    def send(self, method: str, params: dict | None = None, session: str | None = None) -> int:
        self.next_id += 1
        message: dict[str, Any] = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.write_fd, json.dumps(message).encode() + b"\0")
        return self.next_id

    def _read(self) -> dict:
        while b"\0" not in self.buffer:
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise BrowserError("Chromium did not answer in time")
            ready, _, _ = select.select([self.read_fd], [], [], left)
            if ready:
                chunk = os.read(self.read_fd, 1 << 20)
                if not chunk:
                    raise BrowserError("Chromium closed the DevTools pipe")
                self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        """Send a command and return its result; events read meanwhile are kept."""
        ident = self.send(method, params, session)
        while True:
            message = self._read()
            if message.get("id") == ident:
                if "error" in message:
                    raise BrowserError(f"{method}: {message['error']}")
                return message.get("result", {})
            self.events.append(message)

    def wait_for(self, method: str) -> dict:
        """The first event ``method`` (already received or to come)."""
        for i, event in enumerate(self.events):
            if event.get("method") == method:
                return self.events.pop(i)
        while True:
            message = self._read()
            if message.get("method") == method:
                return message
            self.events.append(message)


def _errors(events: list[dict]) -> list[str]:
    found = []
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            found.append(f"exception: {details.get('text', '')} {details.get('exception', {})}")
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            args = " ".join(str(a.get("value", a.get("description", ""))) for a in params["args"])
            found.append(f"console.{params['type']}: {args}")
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            entry = params["entry"]
            found.append(f"{entry.get('source')}: {entry.get('text')} {entry.get('url', '')}")
    return found


IMAGES_SCRIPT = (
    "JSON.stringify(Array.from(document.images).map("
    "i => [i.getAttribute('src'), i.complete && i.naturalWidth > 0]))"
)


def check_in_browser(
    html: Path, screenshot: Path, chromium: str | None = None, timeout: float = 60.0
) -> BrowserCheck:
    """Load ``html`` in headless Chromium, check it and write the page to ``screenshot``."""
    executable = chromium or find_chromium()
    if executable is None:
        raise BrowserError("no chromium on PATH (the Makefile's set-up installs it)")
    to_browser_r, to_browser_w = os.pipe()
    from_browser_r, from_browser_w = os.pipe()
    with tempfile.TemporaryDirectory(prefix="report-browser-") as profile:
        argv = [executable, *FLAGS, f"--user-data-dir={profile}", f"--window-size={WIDTH},1000"]

        def protocol_fds() -> None:
            # The protocol reads commands on fd 3 and writes answers on fd 4. The pipe ends
            # go above 9 first, so that moving one onto 3 or 4 cannot clobber the other.
            commands = fcntl.fcntl(to_browser_r, fcntl.F_DUPFD, 10)
            answers = fcntl.fcntl(from_browser_w, fcntl.F_DUPFD, 10)
            os.dup2(commands, 3)
            os.dup2(answers, 4)

        # close_fds=False: every other descriptor of this process is close-on-exec (PEP 446),
        # and fds 3 and 4, made by dup2, must survive the exec.
        process = subprocess.Popen(
            argv,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            close_fds=False,
            preexec_fn=protocol_fds,
        )
        os.close(to_browser_r)
        os.close(from_browser_w)
        pipe = _Pipe(to_browser_w, from_browser_r, timeout)
        try:
            return _inspect(pipe, Path(html), Path(screenshot))
        finally:
            with contextlib.suppress(OSError):
                pipe.send("Browser.close")
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
            os.close(to_browser_w)
            os.close(from_browser_r)


def _inspect(pipe: _Pipe, html: Path, screenshot: Path) -> BrowserCheck:
    target = pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    for domain in ("Page", "Runtime", "Log"):
        pipe.call(f"{domain}.enable", session=session)
    pipe.call("Page.navigate", {"url": html.resolve().as_uri()}, session=session)
    pipe.wait_for("Page.loadEventFired")
    images = pipe.call(
        "Runtime.evaluate", {"expression": IMAGES_SCRIPT, "returnByValue": True}, session=session
    )["result"]["value"]
    size = pipe.call("Page.getLayoutMetrics", session=session)["cssContentSize"]
    height = int(size["height"]) + 1
    tiles = tile_paths(screenshot, height)
    for path in tiles:  # refused before any is written (tiles of an earlier page are gone:
        check_target(path)  # the report removed the files its last run listed)
    for index, path in enumerate(tiles):
        top = index * MAX_HEIGHT
        tile = min(MAX_HEIGHT, height - top)
        clip = {"x": 0, "y": top, "width": WIDTH, "height": tile, "scale": 1}
        shot = pipe.call(
            "Page.captureScreenshot",
            {"format": "png", "captureBeyondViewport": True, "clip": clip},
            session=session,
        )
        write_file(path, base64.b64decode(shot["data"]))
    return BrowserCheck(
        images={src: bool(loaded) for src, loaded in json.loads(images)},
        errors=_errors(pipe.events),
        screenshots=tiles,
    )
