#!/usr/bin/env python3
"""Screenshot of the live view page once it shows tracks (Debian's chromium + chromedriver, WebDriver over HTTP).

    live_view_screenshot.py URL OUT.png [--timeout S] [--min-tracks N]

Opens URL in headless Chromium, waits (real time, up to --timeout) until the page's track counter
(#tracks) reaches --min-tracks, waits one more second for the next draw, and writes the PNG.
Exit 0 when the page showed the tracks, 1 when it did not in time (a screenshot is written anyway),
2 for a usage or browser error. Only the standard library is used.
"""
import argparse
import base64
import json
import socket
import subprocess
import sys
import time
import urllib.request


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def call(base, method, path, body=None):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(base + path, data=data, method=method, headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=30) as r:
        return json.loads(r.read().decode())["value"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("url")
    ap.add_argument("out")
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--min-tracks", type=int, default=1)
    ap.add_argument("--size", default="1200,800")
    a = ap.parse_args()
    port = free_port()
    driver = subprocess.Popen(["chromedriver", f"--port={port}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(100):  # chromedriver up
            try:
                urllib.request.urlopen(base + "/status", timeout=1)
                break
            except OSError:
                time.sleep(0.1)
        caps = {"capabilities": {"alwaysMatch": {"browserName": "chrome", "goog:chromeOptions": {
            "binary": "/usr/bin/chromium",
            "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     f"--window-size={a.size}"]}}}}
        session = call(base, "POST", "/session", caps)["sessionId"]
        s = f"/session/{session}"
        shown = False
        try:
            call(base, "POST", s + "/url", {"url": a.url})
            deadline = time.time() + a.timeout
            while time.time() < deadline:
                n = call(base, "POST", s + "/execute/sync",
                         {"script": "const e = document.getElementById('tracks'); return e ? +e.textContent : -1;",
                          "args": []})
                if n >= a.min_tracks:
                    shown = True
                    break
                time.sleep(0.2)
            time.sleep(1.0)
            png = base64.b64decode(call(base, "GET", s + "/screenshot"))
            with open(a.out, "wb") as f:
                f.write(png)
        finally:
            call(base, "DELETE", s)
        print(f"live view: {'tracks shown' if shown else 'no tracks within %.0f s' % a.timeout} -> {a.out}")
        return 0 if shown else 1
    except (OSError, KeyError, ValueError) as e:
        print(f"live_view_screenshot: {e}", file=sys.stderr)
        return 2
    finally:
        driver.terminate()
        driver.wait(timeout=10)


if __name__ == "__main__":
    sys.exit(main())
