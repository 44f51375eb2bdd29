"""A screenshot of a live web page in headless Chromium, through the DevTools protocol.

Chromium's own ``--screenshot`` shoots at the load event (before a page fed over a WebSocket
has drawn anything) or, with a virtual time budget, never finishes on a page that keeps
receiving. So the browser is started with a DevTools port, the page is polled until a
JavaScript condition (``ready``: for meshcat, the robot's objects are in the scene) holds,
given ``settle`` more seconds to draw, and ``Page.captureScreenshot`` takes the picture.

Headless Chromium as root on a server needs no sandbox, no GPU (WebGL through SwiftShader), no
network of its own and a fresh profile: CHROMIUM_FLAGS.
"""

import base64
import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request

from websockets.sync.client import connect

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync", "--no-first-run", "--enable-unsafe-swiftshader")


def chromium_path():
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _page_socket(port, timeout):
    deadline = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:
                pages = [p for p in json.load(r) if p.get("type") == "page"]
            if pages:
                return pages[0]["webSocketDebuggerUrl"]
        except OSError:
            pass
        if time.monotonic() > deadline:
            raise TimeoutError(f"no DevTools page on port {port}")
        time.sleep(0.3)


def screenshot(url, path, size=(640, 480), ready="true", settle=2.0, timeout=180.0):
    """Load ``url``, wait until the JavaScript expression ``ready`` is true and ``settle`` s
    more [wall], write a PNG of ``size`` (w, h) to ``path``. TimeoutError if never ready."""
    chromium = chromium_path()
    if not chromium:
        raise FileNotFoundError("chromium is not installed (apt-get install chromium)")
    profile = tempfile.mkdtemp(prefix="h7_chromium_")
    port = _free_port()
    proc = subprocess.Popen(
        [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
         f"--window-size={size[0]},{size[1]}", f"--remote-debugging-port={port}", url],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        with connect(_page_socket(port, timeout), max_size=None, open_timeout=timeout) as ws:
            next_id = iter(range(1, 1000))

            def call(method, **params):
                mid = next(next_id)
                ws.send(json.dumps({"id": mid, "method": method, "params": params}))
                while True:
                    reply = json.loads(ws.recv(timeout=timeout))
                    if reply.get("id") == mid:
                        if "error" in reply:
                            raise RuntimeError(f"{method}: {reply['error']}")
                        return reply.get("result", {})

            call("Emulation.setDeviceMetricsOverride", width=size[0], height=size[1],
                 deviceScaleFactor=1, mobile=False)
            deadline = time.monotonic() + timeout
            while True:
                result = call("Runtime.evaluate", expression=f"Boolean({ready})",
                              returnByValue=True).get("result", {})
                if result.get("value") is True:
                    break
                if time.monotonic() > deadline:
                    raise TimeoutError(f"{url}: {ready!r} never became true")
                time.sleep(0.5)
            time.sleep(settle)
            data = call("Page.captureScreenshot", format="png")["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        shutil.rmtree(profile, ignore_errors=True)
    return os.path.abspath(path)
