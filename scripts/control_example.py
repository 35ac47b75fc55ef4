#!/usr/bin/env python3
"""Drives a kdswap session through the control protocol (docs/control-protocol.md): a 12-frame
orbit, then a sweep of the transfer function's opacity ramp over the data range, each frame
saved as a PNG. Runs `mpirun ... kdswap render --control stdin` itself; only the standard
library is needed.

    scripts/control_example.py [--out DIR] [--np 3] [--volume marschner-lobb:64]
"""
import argparse
import json
import os
import subprocess
import sys


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="control-example")
    parser.add_argument("--np", type=int, default=3)
    parser.add_argument("--volume", default="marschner-lobb:64")
    parser.add_argument("--kdswap", default=os.path.join(here, "..", "build", "kdswap"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    mpirun = ["mpirun", "--oversubscribe", "-np", str(args.np)]
    if os.geteuid() == 0:
        mpirun.append("--allow-run-as-root")
    session = subprocess.Popen(
        mpirun + [args.kdswap, "render", "--volume", args.volume, "--size", "256x256",
                  "--shading", "phong", "--quiet", "--control", "stdin",
                  "--out", os.path.join(args.out, "x.png")],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    counter = [0]

    def send(**command):
        counter[0] += 1
        command["id"] = counter[0]
        session.stdin.write(json.dumps(command) + "\n")
        session.stdin.flush()
        reply = json.loads(session.stdout.readline())
        if not reply.get("ok"):
            sys.exit("kdswap: " + reply.get("error", "no reply"))
        return reply

    state = send(cmd="get")
    lo, hi = state["volumes"][0]["range"]
    for k in range(12):
        reply = send(cmd="save", file="orbit_%02d.png" % k)
        print("orbit %2d: %.3f s -> %s" % (k, reply["seconds"], reply["path"]))
        send(cmd="camera", azimuth=30)
    for k in range(8):
        # An opacity ramp that starts higher each step: the inner shells peel away.
        start = lo + (hi - lo) * k / 10.0
        tf = [{"RGBPoints": [lo, 0.2, 0.3, 1.0, hi, 1.0, 0.9, 0.4],
               "Points": [lo, 0.0, 0.5, 0.0, start, 0.0, 0.5, 0.0, hi, 0.8, 0.5, 0.0]}]
        send(cmd="volume", volume=1, set={"transfer_function": tf})
        reply = send(cmd="save", file="sweep_%02d.png" % k)
        print("sweep %2d: ramp from %.3f: %.3f s -> %s" % (k, start, reply["seconds"], reply["path"]))
    send(cmd="quit")
    sys.exit(session.wait())


if __name__ == "__main__":
    main()
