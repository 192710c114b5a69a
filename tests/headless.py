"""A page opened in a real headless Chromium, for the HTML report's tests.

The browser is the distribution's package (Debian: ``apt-get install
chromium``; ``.ci/run`` installs it). It is driven over the DevTools
protocol on a pipe (``--remote-debugging-pipe``: requests on fd 3, answers
on fd 4, each message JSON ended by a NUL byte), so a test reads what a
person reads (``document.body.innerText``: laid-out text, nothing hidden
counted) and takes a screenshot, from the one page load. The PNG is checked
with a decoder written here (zlib and the five PNG row filters): no
dependency. Without Chromium the tests skip, except where the environment
variable ``CI`` is set: there a missing browser is a failure, never a
silent skip.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import struct
import subprocess
import tempfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import pytest

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--remote-debugging-pipe")
NAMES = ("chromium", "chromium-browser", "google-chrome")


def find_chromium() -> str:
    """The Chromium to run; skip the test without one, fail under CI."""
    for name in NAMES:
        found = shutil.which(name)
        if found:
            return found
    if os.environ.get("CI"):
        pytest.fail("Chromium is not installed, and CI is set: the HTML report's browser tests must run in CI "
                    "(.ci/run installs it: apt-get install -y chromium)")
    pytest.skip("Chromium is not installed (apt-get install chromium); under CI this is a failure")


@dataclass
class Rendered:
    """What the browser made of a page: its laid-out text, facts the page's
    layout gives (read by script in the browser), and a screenshot."""

    text: str
    layout: dict
    png: bytes


_LAYOUT = """JSON.stringify({
  title: document.title,
  lang: document.documentElement.lang,
  width: document.documentElement.scrollWidth,
  height: document.documentElement.scrollHeight,
  svgs: Array.from(document.querySelectorAll('svg')).map(s => {
    const r = s.getBoundingClientRect(); return [r.width, r.height, s.getAttribute('aria-labelledby')]; }),
  tables: document.querySelectorAll('table').length,
  captions: document.querySelectorAll('table > caption').length,
  headings: Array.from(document.querySelectorAll('h1, h2, h3, h4')).map(h => h.tagName + ' ' + h.textContent.trim()),
  badges: Array.from(document.querySelectorAll('.badge')).map(b => [b.textContent,
    getComputedStyle(b).color, getComputedStyle(b).backgroundColor])
})"""


class _Pipe:
    def __init__(self, write_fd: int, read_fd: int, timeout: float) -> None:
        self.write_fd, self.read_fd, self.timeout = write_fd, read_fd, timeout
        self.buffer = b""
        self.next_id = 0

    def send(self, method: str, params: dict | None = None, session: str | None = None) -> int:
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.write_fd, json.dumps(message).encode() + b"\0")
        return self.next_id

    def receive(self) -> dict:
        while b"\0" not in self.buffer:
            ready, _, _ = select.select([self.read_fd], [], [], self.timeout)
            if not ready:
                raise TimeoutError(f"Chromium did not answer within {self.timeout} s")
            chunk = os.read(self.read_fd, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed its DevTools pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        ident = self.send(method, params, session)
        while True:
            message = self.receive()
            if message.get("id") == ident:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})

    def wait_event(self, method: str, session: str) -> dict:
        while True:
            message = self.receive()
            if message.get("method") == method and message.get("sessionId") == session:
                return message


def render(page: Path, *, width: int = 1200, height: int = 900, timeout: float = 120) -> Rendered:
    """Open ``page`` (a file) in headless Chromium: its text, its layout
    facts and a PNG screenshot of the first ``width`` x ``height`` pixels."""
    exe = find_chromium()
    to_browser_r, to_browser_w = os.pipe()
    from_browser_r, from_browser_w = os.pipe()
    with tempfile.TemporaryDirectory(prefix="circa-chromium-") as profile, \
            open(Path(profile).parent / (Path(profile).name + ".log"), "wb") as log:
        # the browser reads requests on fd 3 and writes answers on fd 4 (bash: dash takes one-digit fds only)
        shell = f'exec "$0" "$@" 3<&{to_browser_r} 4>&{from_browser_w}'
        process = subprocess.Popen([shutil.which("bash") or "/bin/bash", "-c", shell, exe, *FLAGS, f"--user-data-dir={profile}",
                                    f"--window-size={width},{height}", "about:blank"],
                                   pass_fds=(to_browser_r, from_browser_w), stdin=subprocess.DEVNULL,
                                   stdout=subprocess.DEVNULL, stderr=log)
        os.close(to_browser_r)
        os.close(from_browser_w)
        pipe = _Pipe(to_browser_w, from_browser_r, timeout)
        try:
            target = pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            pipe.call("Page.enable", session=session)
            pipe.call("Emulation.setDeviceMetricsOverride", {"width": width, "height": height,
                                                             "deviceScaleFactor": 1, "mobile": False}, session)
            pipe.send("Page.navigate", {"url": page.resolve().as_uri()}, session)
            pipe.wait_event("Page.loadEventFired", session)
            text = pipe.call("Runtime.evaluate", {"expression": "document.body.innerText", "returnByValue": True},
                             session)["result"]["value"]
            layout = json.loads(pipe.call("Runtime.evaluate", {"expression": _LAYOUT, "returnByValue": True},
                                          session)["result"]["value"])
            shot = pipe.call("Page.captureScreenshot", {"format": "png"}, session)["data"]
            try:
                pipe.send("Browser.close")
            except OSError:
                pass
        finally:
            os.close(to_browser_w)
            os.close(from_browser_r)
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
    return Rendered(text, layout, base64.b64decode(shot))


# -- PNG ------------------------------------------------------------------------

def decode_png(data: bytes) -> tuple[int, int, int, list[bytes]]:
    """Width, height, bytes per pixel (3: RGB, 4: RGBA) and the rows of
    pixels (8 bits per channel) of a PNG without interlacing: what Chromium
    writes."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG file")
    position, idat, header = 8, b"", None
    while position < len(data):
        length, kind = struct.unpack(">I4s", data[position:position + 8])
        body = data[position + 8:position + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        position += 12 + length
    if header is None:
        raise ValueError("PNG without IHDR")
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError(f"unexpected PNG layout: depth {depth}, colour type {colour}, interlace {interlace}")
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows: list[bytes] = []
    previous = bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1:start + 1 + stride])
        if kind == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif kind == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, previous))
        elif kind == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + previous[i]) >> 1)) & 255
        elif kind == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = previous[i]
                c = previous[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif kind != 0:
            raise ValueError(f"unknown PNG row filter {kind}")
        rows.append(bytes(line))
        previous = line
    return width, height, bpp, rows


def pixel_facts(rows: list[bytes], bpp: int) -> tuple[float, set[tuple[int, int, int]]]:
    """The fraction of pixels that are not white, and the colours seen
    (sampled every 4th pixel of every 4th row)."""
    inked = seen = 0
    colours: set[tuple[int, int, int]] = set()
    for row in rows[::4]:
        for i in range(0, len(row) - 2, 4 * bpp):
            pixel = (row[i], row[i + 1], row[i + 2])
            seen += 1
            colours.add(pixel)
            if pixel != (255, 255, 255):
                inked += 1
    return inked / max(seen, 1), colours
