#!/usr/bin/python3
"""A soak of one viewer session with browsers that come and go (docs/RELIABILITY.md#soak).
`kdswap serve` with host + 2 render ranks; a WebSocket client of the standard library (the
driver) controls it and renders FRAMES full frames of an orbit, the transfer function changed
every 50 frames and the image size every 100 (64², 96², 128²), as scripts/soak.py does. In each
cycle of 100 frames:

  - at frame 10 a headless chromium (Debian's, through chromium-driver and python3-selenium)
    opens the page and watches until it shows a frame;
  - at frame 30 a client connects, sends half a message and resets its connection;
  - at frame 80 the browser leaves: in turn by closing the page, and by being killed (SIGKILL to
    every process of it: no WebSocket close, the kernel closes its connections);
  - every third cycle (--handover-every) the browser takes control at frame 60 instead: the
    driver leaves, the page gets control and orbits by mouse drags until each drag's full frame
    shows, the driver comes back and watches, the browser leaves (closed or killed), and the
    driver controls again.

Each rank's resident memory (VmRSS), open descriptors and bytes on the heap (its preloaded
counter, tests/soak/heap_count.cpp) are read at every hundredth frame, when no browser is
connected (the last left 20 frames before), and at the end. Passes when, after the warm-up (the first 500 frames: every size,
table and event once, the first handover included, whose previews are the first JPEG frames),
no rank's heap grows by more than 150 bytes a frame nor its VmRSS by more than 1 KiB a frame
(fitted: scripts/soak_measure.py), no rank's descriptors grow, no
steady frame is slower than 3x the median of its size (the frame after a change of size or
table, and those begun within 1 s after a browser came or went, are reported apart), every
page showed at least 10 frames after its first, control passed both ways, no browser process
is left, and the session ends with every rank's exit code 0.

    scripts/soak_viewer.py [--frames 2000] [--kdswap build/kdswap] [--volume marschner-lobb:48]
        [--warm-up 500] [--handover-every 3] [--no-check-times] [--verbose]
        [--host-wrap COMMAND]
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from soak_measure import (add_arguments, checked, heap_environment, is_change, sample, schedule,
                          session_pids, verdict)
from websocket_client import Client, serve_url

try:
    from selenium import webdriver
    from selenium.common.exceptions import TimeoutException, WebDriverException
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
except ImportError:
    webdriver = None  # main() says so and skips (or fails, with KDSWAP_REQUIRE_ALL=1)


def skip(reason):
    """Exit 77 (ctest: skipped), or 1 with KDSWAP_REQUIRE_ALL=1 (CI: a missing dependency is a
    failure)."""
    required = os.environ.get("KDSWAP_REQUIRE_ALL") == "1"
    print(f"soak: {'FAIL: ' if required else 'skipped: '}{reason}")
    sys.exit(1 if required else 77)


class Browser:
    """One headless chromium on the page, with a profile folder of its own under `work`."""

    def __init__(self, url, profile):
        options = Options()
        for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=800,600", "--user-data-dir=" + profile):
            options.add_argument(flag)
        options.binary_location = "/usr/bin/chromium"
        self.driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
        self.driver.get(url)
        self.wait(lambda d: self.value("frames") >= 1, "showed a frame")
        self.joined = self.value("frames")

    def value(self, name):
        return self.driver.execute_script(f"return window.kdswap.{name}")

    def wait(self, condition, what, timeout=60):
        try:
            WebDriverWait(self.driver, timeout).until(condition)
        except TimeoutException:
            sys.exit(f"soak: the page never {what} ({timeout} s)")

    def orbit(self, drags):
        """Drags across the image `drags` times, each until its full frame shows."""
        view = self.driver.find_element(By.ID, "frame")
        for _ in range(drags):
            shown = self.value("fullFrames")
            ActionChains(self.driver).move_to_element(view).click_and_hold() \
                .move_by_offset(20, 0).move_by_offset(20, 5).release().perform()
            self.wait(lambda d: self.value("fullFrames") > shown, "showed a drag's full frame")

    def leave(self, kill):
        """Closes the page, or kills every process of the browser first (a page that vanishes).
        Returns how many frames the page showed after its first."""
        seen = self.value("frames") - self.joined
        if kill:
            tree, parents = [], [self.driver.service.process.pid]
            while parents:  # chromedriver's descendants: the browser and its children
                children = subprocess.run(["pgrep", "-P", ",".join(map(str, parents))],
                                          capture_output=True, text=True).stdout.split()
                parents = [int(c) for c in children]
                tree += parents
            for pid in tree:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        try:
            self.driver.quit()
        except WebDriverException:
            self.driver.service.stop()  # the killed browser cannot answer: end chromedriver
        return seen


class Driver:
    """The session's controlling client: commands, their replies, full frames."""

    def __init__(self, port, token):
        self.client = Client(port, token)
        self.controls = self.client.next_json(lambda m: m.get("type") == "hello")["controls"]

    def ask(self, message):
        self.client.send(json.dumps(message))
        return checked(message, self.client.next_json(lambda m: "ok" in m))

    def render(self):
        """Renders the current parameters: the full frame's header."""
        self.ask({"cmd": "render"})
        return self.client.next_frame(lambda header: not header["lod"])[0]

    def await_control(self):
        self.client.next_json(lambda m: m.get("type") == "hello" and m["controls"])
        self.controls = True


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, 500, "frames before the memory and descriptors are compared "
                  "(default: one of every event, the first handover included)")
    parser.add_argument("--handover-every", type=int, default=3,
                        help="in every Kth cycle of 100 frames the browser takes control (3: "
                             "the schedule then repeats every 300 frames, as the memory "
                             "verdict's fit assumes)")
    parser.add_argument("--host-wrap", default="",
                        help="a command that runs the host process, e.g. \"heaptrack -o FILE\"")
    args = parser.parse_args()
    if webdriver is None:
        skip("needs python3-selenium (apt-get install python3-selenium chromium chromium-driver)")
    if not (os.path.exists("/usr/bin/chromium") and os.path.exists("/usr/bin/chromedriver")):
        skip("needs Debian's chromium and chromium-driver")
    work = tempfile.mkdtemp(prefix="kdswap-soak-viewer-")
    mpi = ["mpiexec", "--oversubscribe"]
    if os.geteuid() == 0:
        mpi.append("--allow-run-as-root")
    serve = [args.kdswap, "serve", "--port", "0", "--quiet", "--volume", args.volume,
             "--size", "64x64", "--out", os.path.join(work, "x.png")]
    # The host alone under --host-wrap (e.g. "heaptrack -o /tmp/host"), the render ranks bare.
    host = args.host_wrap.split() + serve
    session = subprocess.Popen(mpi + ["-n", "1"] + host + [":", "-n", "2"] + serve,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               env=heap_environment(args.kdswap, work))
    url, port, token, lines = serve_url(session, "soak")

    driver = Driver(port, token)
    if not driver.controls:
        sys.exit("soak: the first client does not control the session")
    pids = session_pids("serve", work, 3)
    samples, times = [], {}
    browser = None
    came_or_went = 0.0  # when a browser last opened or left
    watched = []  # frames each page showed after its first
    counts = {"browsers": 0, "closed": 0, "killed": 0, "handovers": 0, "resets": 0}
    start = time.time()
    for frame in range(args.frames):
        cycle, at = divmod(frame, 100)
        if at == 0 or frame == args.frames - 1:
            samples.append((frame, sample(pids, work)))
        if at == 10:
            browser = Browser(url, os.path.join(work, f"profile-{cycle}"))
            came_or_went = time.time()
            counts["browsers"] += 1
        if at == 30:
            reset = Client(port, token)
            reset.s.sendall(Client.frame(json.dumps({"cmd": "get"}))[:5])
            reset.drop()
            counts["resets"] += 1
        kill = cycle % 2 == 1
        if browser and at == 60 and cycle % args.handover_every == args.handover_every - 1:
            driver.client.close()  # the controller leaves; the watching page takes over
            browser.wait(lambda d: browser.value("controls"), "took control")
            browser.orbit(5)
            driver = Driver(port, token)
            if driver.controls:
                sys.exit("soak: the driver came back controlling while the page controls")
            watched.append(browser.leave(kill))
            browser = None
            came_or_went = time.time()
            driver.await_control()
            counts["handovers"] += 1
            counts["killed" if kill else "closed"] += 1
        if browser and at == 80:
            watched.append(browser.leave(kill))
            browser = None
            came_or_went = time.time()
            counts["killed" if kill else "closed"] += 1
        for command in schedule(frame):
            driver.ask(command)
        begun = time.time()
        driver.ask({"cmd": "camera", "azimuth": 3})
        header = driver.render()
        # In the second after a browser came or went chromium's start or exit takes the 2 cores
        # from the ranks: counted apart from the steady frames, as a change's frame is.
        kind = "change" if is_change(frame) else \
            "browser came or went" if begun - came_or_went < 1.0 else "steady"
        key = (kind, header["size"][0])
        times.setdefault(key, []).append((frame, header["seconds"]))
    if browser:
        watched.append(browser.leave(False))
        counts["closed"] += 1
    samples.append((args.frames, sample(pids, work)))
    driver.ask({"cmd": "quit"})
    driver.client.close()
    try:
        code = session.wait(timeout=60)
    except subprocess.TimeoutExpired:
        session.kill()
        code = None
    elapsed = time.time() - start
    left = subprocess.run(["pgrep", "-f", "chromium.*" + re.escape(work)],
                          capture_output=True, text=True).stdout.split()
    shutil.rmtree(work, ignore_errors=True)

    print(f"soak: {args.frames} frames of {args.volume} in {elapsed:.0f} s, host + 2 render "
          f"ranks, session exit {code}; {counts['browsers']} browsers ({counts['closed']} "
          f"closed, {counts['killed']} killed, {counts['handovers']} took control and gave it "
          f"back), {counts['resets']} connections reset mid-message, {len(left)} browser "
          f"processes left; each page showed {min(watched, default=0)}-"
          f"{max(watched, default=0)} frames after its first")
    ok = verdict(pids, samples, times, args.warm_up, not args.no_check_times,
                 args.verbose)
    ok = ok and code == 0 and not left and counts["handovers"] >= 1
    ok = ok and min(watched, default=0) >= 10
    if code != 0:
        print("".join(lines[-20:]))
    print("soak: passed" if ok else "soak: FAILED")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
