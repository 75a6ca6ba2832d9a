"""Open an HTML file in headless Chromium and report what a reader would see.

Speaks the Chrome DevTools protocol over ``--remote-debugging-pipe`` (file descriptors 3 and 4,
NUL-terminated JSON messages), so it needs nothing beyond the ``chromium`` binary. It records
console messages, uncaught exceptions and every network request the page makes, and measures each
figure (``<img class="fb-figure">`` and ``<canvas class="fb-figure">``) in the page: its size
and how many of its pixels differ from its background. Chromium runs with a proxy to nowhere and
every host name unresolvable, so a request that tried to leave the file would fail as well as be
recorded. Used by tests/report/test_browser.py and to take screenshots of a report.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "chrome")

#: in-page measurement of every figure: size, and the fraction of pixels unlike the corner pixel
MEASURE_JS = r"""
(function () {
  function measure(el, w, h, drawFn) {
    var c = document.createElement("canvas");
    c.width = w; c.height = h;
    var ctx = c.getContext("2d");
    drawFn(ctx);
    var d = ctx.getImageData(0, 0, w, h).data, n = w * h, diff = 0;
    var r0 = d[0], g0 = d[1], b0 = d[2], a0 = d[3];
    for (var i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - r0) + Math.abs(d[i + 1] - g0) + Math.abs(d[i + 2] - b0) + Math.abs(d[i + 3] - a0) > 30) diff++;
    }
    return diff / n;
  }
  var out = [];
  Array.prototype.forEach.call(document.querySelectorAll(".fb-figure"), function (el) {
    var rec = {name: el.getAttribute("data-name"), tag: el.tagName.toLowerCase()};
    var box = el.getBoundingClientRect();
    rec.shown_w = box.width; rec.shown_h = box.height;
    if (rec.tag === "img") {
      rec.complete = el.complete; rec.w = el.naturalWidth; rec.h = el.naturalHeight;
      rec.src_scheme = (el.getAttribute("src") || "").split(":")[0];
      rec.ink = rec.w > 0 ? measure(el, rec.w, rec.h, function (ctx) { ctx.drawImage(el, 0, 0); }) : 0;
    } else if (rec.tag === "canvas") {
      rec.complete = true; rec.w = el.width; rec.h = el.height;
      rec.ink = measure(el, el.width, el.height, function (ctx) { ctx.drawImage(el, 0, 0); });
    }
    out.push(rec);
  });
  var labels = Array.prototype.map.call(document.querySelectorAll(".fb-anim-t"), function (e) { return e.textContent; });
  return JSON.stringify({figures: out, title: document.title, anim_labels: labels,
                         scripts_with_src: document.querySelectorAll("script[src]").length,
                         links: document.querySelectorAll("link[href]").length});
})()
"""


def find_chromium() -> str | None:
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


@dataclass
class PageReport:
    url: str
    loaded: bool
    console: list = field(default_factory=list)      # (level, text) of console messages and log entries
    exceptions: list = field(default_factory=list)   # uncaught exception descriptions
    requests: list = field(default_factory=list)     # every URL the page requested
    failed: list = field(default_factory=list)       # (url, error) of failed loads
    figures: list = field(default_factory=list)      # MEASURE_JS records
    page: dict = field(default_factory=dict)
    screenshot: bytes | None = None

    def errors(self) -> list:
        return [c for c in self.console if c[0] in ("error", "assert")] + list(self.exceptions)


class _Pipe:
    def __init__(self, binary: str, profile: str, extra_args=()):
        r_in, self._w = os.pipe()     # we write commands -> chromium reads fd 3
        self._r, w_out = os.pipe()    # chromium writes fd 4 -> we read
        args = [binary, "--headless", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--disable-dev-shm-usage",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--metrics-recording-only", "--mute-audio", "--hide-scrollbars",
                f"--user-data-dir={profile}", "--proxy-server=http://127.0.0.1:9",
                "--host-resolver-rules=MAP * ~NOTFOUND", *extra_args, "about:blank"]

        def fds():  # in the child: its ends of the pipes become fds 3 and 4 (moved above 10 first)
            import fcntl

            a, b = fcntl.fcntl(r_in, fcntl.F_DUPFD, 10), fcntl.fcntl(w_out, fcntl.F_DUPFD, 10)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen(args, preexec_fn=fds, pass_fds=(3, 4),
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        os.close(r_in)
        os.close(w_out)
        self._buf = b""
        self._id = 0
        self.events = []

    def send(self, method, params=None, session=None):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        return self._id

    def _read_one(self, deadline):
        import select

        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("chromium did not answer in time")
            ready, _, _ = select.select([self._r], [], [], left)
            if ready:
                chunk = os.read(self._r, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the DevTools pipe")
                self._buf += chunk
        raw, self._buf = self._buf.split(b"\0", 1)
        return json.loads(raw)

    def call(self, method, params=None, session=None, timeout=30.0):
        want = self.send(method, params, session)
        deadline = time.monotonic() + timeout
        while True:
            msg = self._read_one(deadline)
            if msg.get("id") == want:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_event(self, name, timeout):
        deadline = time.monotonic() + timeout
        for m in self.events:
            if m.get("method") == name:
                return m
        while True:
            msg = self._read_one(deadline)
            self.events.append(msg)
            if msg.get("method") == name:
                return msg

    def pump(self, seconds):
        """Collect events for ``seconds``."""
        deadline = time.monotonic() + seconds
        try:
            while True:
                self.events.append(self._read_one(deadline))
        except TimeoutError:
            pass

    def close(self):
        try:
            self.send("Browser.close")
            self.proc.wait(timeout=10)
        except Exception:
            self.proc.kill()
            self.proc.wait(timeout=10)
        finally:
            os.close(self._w)
            os.close(self._r)


def open_page(path: str | Path, *, binary: str | None = None, width: int = 1280, height: int = 900,
              settle_s: float = 1.0, screenshot: bool = False, timeout: float = 60.0) -> PageReport:
    """Load ``path`` in headless Chromium; record console, exceptions, requests and figures."""
    binary = binary or find_chromium()
    if binary is None:
        raise FileNotFoundError("no Chromium found (tried: " + ", ".join(CANDIDATES) + ")")
    url = Path(path).resolve().as_uri()
    with tempfile.TemporaryDirectory(prefix="fastbowl-chromium-") as profile:
        pipe = _Pipe(binary, profile)
        try:
            targets = pipe.call("Target.getTargets", timeout=timeout)["targetInfos"]
            page = next(t for t in targets if t["type"] == "page")
            sid = pipe.call("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True})["sessionId"]
            for domain in ("Page", "Runtime", "Log", "Network"):
                pipe.call(f"{domain}.enable", session=sid)
            pipe.call("Emulation.setDeviceMetricsOverride", {"width": width, "height": height,
                                                             "deviceScaleFactor": 1, "mobile": False}, session=sid)
            pipe.events.clear()
            pipe.call("Page.navigate", {"url": url}, session=sid)
            loaded = True
            try:
                pipe.wait_event("Page.loadEventFired", timeout)
            except TimeoutError:
                loaded = False
            pipe.pump(settle_s)
            res = pipe.call("Runtime.evaluate", {"expression": MEASURE_JS, "returnByValue": True}, session=sid)
            value = res.get("result", {}).get("value")
            info = json.loads(value) if isinstance(value, str) else {}
            shot = None
            if screenshot:
                metrics = pipe.call("Page.getLayoutMetrics", session=sid)
                size = metrics.get("cssContentSize") or metrics["contentSize"]
                shot = base64.b64decode(pipe.call("Page.captureScreenshot", {
                    "format": "png", "captureBeyondViewport": True,
                    "clip": {"x": 0, "y": 0, "width": size["width"], "height": size["height"], "scale": 1},
                }, session=sid, timeout=timeout)["data"])
            pipe.pump(0.2)
        finally:
            pipe.close()
    rep = PageReport(url=url, loaded=loaded, figures=info.get("figures", []),
                     page={k: v for k, v in info.items() if k != "figures"}, screenshot=shot)
    for m in pipe.events:
        meth, p = m.get("method"), m.get("params", {})
        if meth == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            rep.console.append((p.get("type"), text))
        elif meth == "Log.entryAdded":
            e = p.get("entry", {})
            rep.console.append((e.get("level"), e.get("text", "") + (f" ({e['url']})" if e.get("url") else "")))
        elif meth == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            rep.exceptions.append(d.get("exception", {}).get("description") or d.get("text"))
        elif meth == "Network.requestWillBeSent":
            rep.requests.append(p.get("request", {}).get("url"))
        elif meth == "Network.loadingFailed":
            rep.failed.append((p.get("requestId"), p.get("errorText")))
    return rep


def main(argv=None) -> int:
    """``python -m fastbowl.report.browser REPORT.html [--screenshot PNG]``: check a page as the
    browser test does and print what was found; optionally save a full-page screenshot."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m fastbowl.report.browser", description=main.__doc__)
    p.add_argument("html")
    p.add_argument("--screenshot", metavar="PNG")
    p.add_argument("--width", type=int, default=1280)
    args = p.parse_args(argv)
    rep = open_page(args.html, width=args.width, screenshot=bool(args.screenshot))
    outside = [u for u in rep.requests if u != rep.url and not u.startswith("data:")]
    blank = [f["name"] for f in rep.figures if not f.get("ink")]
    print(f"loaded: {rep.loaded}; figures: {len(rep.figures)} ({len(blank)} blank); "
          f"console errors: {len(rep.errors())}; requests leaving the file: {len(outside)}")
    for e in rep.errors():
        print(f"  error: {e}")
    for u in outside:
        print(f"  request: {u}")
    if args.screenshot:
        Path(args.screenshot).write_bytes(rep.screenshot)
        print(f"wrote {args.screenshot}")
    ok = rep.loaded and not rep.errors() and not outside and not blank
    return 0 if ok else 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
