#!/usr/bin/python3
"""The viewer's latency, measured in the browser (docs/PERFORMANCE.md#viewer): `kdswap serve`
on a scene (default scenes/ch2.json at 512², host + 4 render ranks, --bind-to none), Debian's
headless chromium driven by selenium. Each round drags for `--seconds` with pointer events at
60 Hz (as a mouse sends them), then rests; the page records, per displayed frame, the time from
the first input event it shows to its display, and the time from the last input to the full
frame. Prints the medians and 95th percentiles of level-of-detail frames while orbiting, the
frames per second while dragging, and the refine time, against one full frame at rest.

    scripts/bench_viewer.py [--rounds 3] [--seconds 6] [--np 5] [--size 512x512]
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.support.ui import WebDriverWait


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))] if values else float("nan")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kdswap", default=os.path.join(here, "..", "build", "kdswap"))
    parser.add_argument("--scene", default=os.path.join(here, "..", "scenes", "ch2.json"))
    parser.add_argument("--size", default="512x512")
    parser.add_argument("--np", type=int, default=5)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=6.0)
    args = parser.parse_args()
    mpi = ["mpiexec", "--oversubscribe", "--bind-to", "none", "-n", str(args.np)]
    if os.geteuid() == 0:
        mpi.append("--allow-run-as-root")
    serve = subprocess.Popen(
        mpi + [args.kdswap, "serve", "--port", "0", "--exit-when-idle", "--quiet", "--scene",
               args.scene, "--size", args.size, "--out", "/tmp/kdswap-bench-viewer.png"],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    url = None
    for line in serve.stdout:
        if re.match(r"^http://.*token=", line.strip()):
            url = line.strip()
            break
    if not url:
        sys.exit("bench_viewer: kdswap serve printed no URL")
    options = Options()
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--window-size=1200,800"):
        options.add_argument(flag)
    options.binary_location = "/usr/bin/chromium"
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    lod, full, refine, fps, seconds, lod_host, sizes = [], [], [], [], [], [], {}
    try:
        driver.get(url)
        WebDriverWait(driver, 300).until(lambda d: d.execute_script("return window.kdswap.fullFrames") >= 1)
        time.sleep(1.0)
        # One full frame at rest, for scale: a render command's frame time.
        for r in range(args.rounds):
            driver.execute_script("window.kdswap.latencies = []; window.kdswap.refines = [];")
            before = driver.execute_script("return window.kdswap.frames")
            # A drag: pointer events at 60 Hz, a few pixels each, for the round's seconds.
            driver.execute_script(
                """
                const view = document.getElementById('view'), r = view.getBoundingClientRect();
                const x0 = r.left + r.width / 2, y0 = r.top + r.height / 2;
                const ev = (type, x, y) => view.dispatchEvent(new PointerEvent(type,
                    {pointerId: 7, clientX: x, clientY: y, bubbles: true, buttons: 1}));
                ev('pointerdown', x0, y0);
                let k = 0;
                window.benchDrag = setInterval(() => { k++;
                    ev('pointermove', x0 + 3 * k, y0 + Math.sin(k / 20) * 40); }, 16);
                """)
            time.sleep(args.seconds)
            driver.execute_script("clearInterval(window.benchDrag);"
                                  "document.getElementById('view').dispatchEvent(new PointerEvent("
                                  "'pointerup', {pointerId: 7, bubbles: true}));")
            dragged = driver.execute_script("return window.kdswap.frames") - before
            # At rest: the full frame follows (one full frame's time after kRefine).
            full_before = driver.execute_script("return window.kdswap.fullFrames")
            WebDriverWait(driver, 60).until(
                lambda d: d.execute_script("return window.kdswap.fullFrames") > full_before)
            time.sleep(0.5)
            seconds.append(driver.execute_script("return window.kdswap.lastFrame.seconds"))
            lat = driver.execute_script("return window.kdswap.latencies")
            lod += [x["ms"] for x in lat if x["lod"]]
            lod_host += [1000 * x["host"] for x in lat if x["lod"]]
            for x in lat:
                if x["lod"]:
                    sizes[f"{x['size'][0]}x{x['size'][1]}"] = sizes.get(f"{x['size'][0]}x{x['size'][1]}", 0) + 1
            full += [x["ms"] for x in lat if not x["lod"]]
            refine += driver.execute_script("return window.kdswap.refines")
            fps.append(dragged / args.seconds)
            print(f"round {r}: {dragged} frames in {args.seconds:.0f} s of dragging", flush=True)
    finally:
        driver.quit()
    serve.wait(timeout=60)
    print(f"scene {os.path.basename(args.scene)} at {args.size}, {args.np} processes "
          f"(host + {args.np - 1} render ranks), --bind-to none")
    print(f"input to displayed frame, level of detail while orbiting: median {statistics.median(lod):.0f} ms, "
          f"95th percentile {percentile(lod, 0.95):.0f} ms ({len(lod)} frames)")
    print(f"  the previews' host frame time: median {statistics.median(lod_host):.0f} ms; "
          f"preview sizes: " + ", ".join(f"{k} ({v})" for k, v in sorted(sizes.items())))
    if full:
        print(f"input to displayed frame, full frames during the drag: median {statistics.median(full):.0f} ms ({len(full)})")
    print(f"frames per second while dragging: median {statistics.median(fps):.1f}")
    print(f"last input to the full frame: median {statistics.median(refine):.0f} ms "
          f"(the drag let go, then one full frame: the full frames' host time, median "
          f"{1000 * statistics.median(seconds):.0f} ms)")


if __name__ == "__main__":
    main()
