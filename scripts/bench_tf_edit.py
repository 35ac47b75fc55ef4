#!/usr/bin/python3
"""A transfer-function edit's frame over the control protocol (docs/PERFORMANCE.md, "Transfer-
function edits"): a session of `kdswap render --control stdin` (default host + 2 render ranks,
--bind-to none, ch2 with the mri preset at 64², pre-integrated, the default), alternating an
opacity point moved (as a drag moves it) and a render, with a plain render; prints the median
reply time of each, from the command's write to its reply line.

    scripts/bench_tf_edit.py [--kdswap build/kdswap] [--np 3] [--size 64x64] [--edits 15]
                             [-- more render flags, e.g. --classification post]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--kdswap", default="build/kdswap")
    ap.add_argument("--np", type=int, default=3)
    ap.add_argument("--size", default="64x64")
    ap.add_argument("--edits", type=int, default=15)
    ap.add_argument("flags", nargs="*", help="more flags of kdswap render")
    args = ap.parse_args()
    env = dict(os.environ, OMPI_MCA_rmaps_base_oversubscribe="1")
    if os.geteuid() == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    session = subprocess.Popen(
        ["mpirun", "-np", str(args.np), "--bind-to", "none", args.kdswap, "render", "--volume",
         "/usr/share/mricron/templates/ch2.nii.gz", "--tf", "mri", "--size", args.size,
         "--control", "stdin", "--quiet", "--out", "/tmp/bench_tf_edit.png", *args.flags],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)

    def send(command):
        start = time.perf_counter()
        session.stdin.write(json.dumps(command) + "\n")
        session.stdin.flush()
        while True:
            line = session.stdout.readline()
            if not line:
                sys.exit("bench_tf_edit: the session ended")
            if line.startswith("{"):
                reply = json.loads(line)
                if not reply.get("ok", False):
                    sys.exit(f"bench_tf_edit: {line.strip()}")
                return time.perf_counter() - start

    send({"cmd": "render"})  # the first frame: programs, bricks, tables
    edit, plain = [], []
    for k in range(args.edits):
        x = 60 + 2 * k  # the point where the opacity ramp starts, moved as a drag moves it
        tf = {"RGBPoints": [0, 0, 0, 0, 254, 1, 1, 1],
              "Points": [0, 0, 0.5, 0, x, 0, 0.5, 0, 254, 0.8, 0.5, 0]}
        t = send({"cmd": "volume", "volume": 1, "set": {"transfer_function": tf}})
        edit.append(t + send({"cmd": "render"}))
        plain.append(send({"cmd": "render"}))
    send({"cmd": "quit"})
    session.wait()
    print(f"{args.size}, {args.np} ranks: an edit and its frame {statistics.median(edit) * 1e3:.0f} "
          f"ms, a frame alone {statistics.median(plain) * 1e3:.0f} ms (medians of {args.edits})")


if __name__ == "__main__":
    main()
