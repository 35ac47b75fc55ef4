#!/usr/bin/python3
"""Smoke test of scripts/scaling.py: runs its --smoke configuration against a built kdswap and
checks the CSV (one row per planned run, the documented columns, sane numbers), the plots (PNG
files, not empty) and the report; then checks that a failing run stops the script with one
`scaling.py: run failed` line and a non-zero status.

    /usr/bin/python3 tests/scripts/test_scaling_smoke.py --kdswap build/kdswap --out DIR
                                                   [--netcluster]

With --netcluster the runs go across scripts/netcluster.sh's nodes (one render rank a node):
the CSV must carry the network settings, and every frame of the 2-rank runs must have composited
by messages only (no round in place: its ranks were on different nodes).

Exits 77 (ctest's skip code here) when this python lacks numpy or matplotlib, or, with
--netcluster, without root or network namespaces; with KDSWAP_REQUIRE_ALL=1 (CI) that is a
failure. The runs and columns expected are written here, not taken from scaling.py, so that a
plan or a header that changes there fails here.
"""

import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
SCRIPT = REPO / "scripts" / "scaling.py"


# --smoke: sphere:32 for strong scaling and sphere:32 as weak scaling's base (GEN:round(32*N^(1/3))
# at N ranks, the image side round(64*N^(1/3))), 64x64, render ranks 1 and 2, 2 frames a run of
# which the first is the warm-up.
SMOKE_RUNS = [("strong", "sphere:32", 1, 64), ("strong", "sphere:32", 2, 64),
              ("weak", "sphere:32", 1, 64), ("weak", "sphere:40", 2, 81)]
PHASES = ["broadcast", "render", "composite", "gather", "write"]
COLUMNS = (["kind", "volume", "dims", "voxels", "ranks", "size", "frames", "total"] + PHASES +
           ["render_max", "cpu", "cpu_max", "speedup", "efficiency", "speedup_cpu",
            "efficiency_cpu", "transport", "nodes", "rate", "delay"])


def fail(msg):
    print(f"test_scaling_smoke: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def skip(reason):
    if os.environ.get("KDSWAP_REQUIRE_ALL") == "1":
        fail(f"{reason} (KDSWAP_REQUIRE_ALL=1: a missing dependency is a failure)")
    print(f"test_scaling_smoke: skipped: {reason}")
    return 77


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--kdswap", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--netcluster", action="store_true")
    a = p.parse_args()
    extra = []
    if a.netcluster:
        if os.geteuid() != 0 or subprocess.run(["unshare", "--net", "true"],
                                               stderr=subprocess.DEVNULL).returncode != 0:
            return skip("--netcluster needs root and network namespaces")
        extra = ["--netcluster", "--rate", "1gbit"]
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError as e:
        return skip(f"{sys.executable} lacks {e.name} "
                    f"(scripts/setup.sh installs python3-numpy and python3-matplotlib)")

    out = Path(a.out)
    r = subprocess.run([sys.executable, str(SCRIPT), "--smoke", "--kdswap", a.kdswap,
                        "--out", str(out), *extra], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=300)
    if r.returncode != 0:
        fail(f"scaling.py --smoke exited {r.returncode}: {r.stderr.strip()}")
    runs = SMOKE_RUNS
    for i, (kind, vol, n, size) in enumerate(runs):
        line = f"[{i + 1}/{len(runs)}] {kind} {vol} n={n} {size}²"
        if line not in r.stderr:
            fail(f"no progress line '{line}' in stderr:\n{r.stderr}")

    csv_path = out / "scaling.csv"
    if not csv_path.is_file():
        fail(f"{csv_path} missing")
    with open(csv_path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames
        rows = list(reader)
    if header != COLUMNS:
        fail(f"CSV columns {header}, expected {COLUMNS}")
    got = [(row["kind"], row["volume"], int(row["ranks"]), int(row["size"])) for row in rows]
    if got != runs:
        fail(f"CSV rows {got}, expected {runs}")
    for row in rows:
        if row["frames"] != "1":
            fail(f"--smoke renders 2 frames a run and leaves the first out of the medians (its "
                 f"warm-up): the row must count 1, it says {row['frames']}: {row}")
        for key in ["total", "render", "cpu", "speedup", "efficiency", "efficiency_cpu"]:
            v = float(row[key])
            if not (math.isfinite(v) and v > 0):
                fail(f"{key} = {row[key]} in row {row}")
        for key in PHASES:
            if not float(row[key]) >= 0:
                fail(f"{key} = {row[key]} in row {row}")
        if float(row["render_max"]) < float(row["render"]):
            fail(f"render_max below the render median in row {row}")
        n = int(row["ranks"])
        if n == 1 and not (float(row["efficiency"]) == 1 and float(row["efficiency_cpu"]) == 1):
            fail(f"the N = 1 baseline must have efficiency 1: {row}")
        if abs(float(row["speedup"]) - n * float(row["efficiency"])) > 1e-4 * n:
            fail(f"speedup != N * efficiency in row {row}")
        dims = [int(d) for d in row["dims"].split("x")]
        if dims[0] * dims[1] * dims[2] != int(row["voxels"]):
            fail(f"voxels disagree with dims in row {row}")
        want = (("netcluster", str(n), "1gbit", "none") if a.netcluster
                else ("default", "1", "none", "none"))
        got_net = (row["transport"], row["nodes"], row["rate"], row["delay"])
        if got_net != want:
            fail(f"network settings {got_net}, expected {want}, in row {row}")
        if a.netcluster and n == 2:
            # Both render ranks on nodes of their own: every round of every frame by messages.
            name = f"{row['kind']}_{re.sub(r'[^A-Za-z0-9]+', '_', row['volume'])}_n2_{row['size']}"
            stats = json.loads((out / "json" / f"{name}.json").read_text())
            for frame in stats["frames"]:
                rounds = frame["rounds"]
                if rounds["in_place"] != 0 or rounds["messages"] < 1:
                    fail(f"{name}: frame {frame.get('frame')} rounds {rounds}: expected messages "
                         f"only (the ranks on different nodes)")

    for png in ["phases.png", "speedup.png"]:
        path = out / png
        if not path.is_file() or path.stat().st_size < 1000:
            fail(f"{path} missing or too small")
        if path.read_bytes()[:8] != b"\x89PNG\r\n\x1a\n":
            fail(f"{path} is not a PNG")
    report = (out / "report.txt").read_text()
    if "efficiency from" not in report:
        fail(f"report.txt does not say which efficiency it used:\n{report}")
    if a.netcluster:
        if "netcluster (one render rank a node over TCP, link rate 1gbit" not in report:
            fail(f"report.txt does not give the network settings:\n{report}")
        if subprocess.run(["ip", "netns", "list"], stdout=subprocess.PIPE,
                          text=True).stdout.count("kdn"):
            fail("scaling.py --netcluster left its nodes up")
        print(f"test_scaling_smoke: ok ({len(rows)} rows across the namespace nodes)")
        return 0

    # A failing run: one clear line, non-zero exit.
    r = subprocess.run([sys.executable, str(SCRIPT), "--smoke", "--kdswap", "/bin/false",
                        "--out", str(out / "failing")], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=120)
    last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
    if r.returncode == 0 or not last.startswith("scaling.py: run failed: strong sphere:32 n=1"):
        fail(f"a failing run gave exit {r.returncode} and last line '{last}'")
    print(f"test_scaling_smoke: ok ({len(rows)} rows, plots and report checked)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
