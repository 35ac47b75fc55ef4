#!/usr/bin/python3
"""A soak of one long session (docs/RELIABILITY.md#soak): `kdswap render --control unix:SOCKET`
with host + 2 render ranks renders FRAMES frames of an orbit while the transfer function changes
every 50 frames and the image size every 100 (64², 96², 128²), and the client drops its
connection and connects again every 100 frames. Every 50 frames each rank's resident memory
(VmRSS) and open file descriptors are read from /proc, and the bytes it holds on the heap from
its preloaded counter (tests/soak/heap_count.cpp). Passes when, after the warm-up (the first
1,000 frames: cycles of the sizes and tables, and the host's history of the last 1,000 frames'
timings full), no rank's heap grows by more than 150 bytes a
frame nor its VmRSS by more than 1 KiB a frame (fitted: scripts/soak_measure.py), no rank's
descriptors grow, and no steady frame is slower than 3x the median of frames of its size (the
frame right after a change, which rebuilds the table or the frame buffers, is reported apart).

    scripts/soak.py [--frames 2000] [--kdswap build/kdswap] [--volume marschner-lobb:48]
        [--warm-up 1000] [--no-check-times] [--verbose]
"""
import argparse
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

from soak_measure import (add_arguments, checked, heap_environment, is_change, sample, schedule,
                          session_pids, verdict)


class Client:
    def __init__(self, path):
        for _ in range(600):
            try:
                self.s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                self.s.connect(path)
                break
            except OSError:
                self.s.close()
                time.sleep(0.1)
        else:
            sys.exit("soak: the control socket never appeared")
        self.buffer = b""

    def ask(self, message):
        self.s.sendall((json.dumps(message) + "\n").encode())
        while b"\n" not in self.buffer:
            chunk = self.s.recv(65536)
            if not chunk:
                sys.exit("soak: the session closed the connection")
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return checked(message, json.loads(line))

    def close(self):
        self.s.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser, 1000, "frames before the memory and descriptors are compared (the "
                  "host's history of the last 1,000 frames' timings is full by then)")
    args = parser.parse_args()
    work = tempfile.mkdtemp(prefix="kdswap-soak-")
    sock = os.path.join(work, "control.sock")
    mpi = ["mpiexec", "--oversubscribe", "-n", "3"]
    if os.geteuid() == 0:
        mpi.append("--allow-run-as-root")
    session = subprocess.Popen(
        mpi + [args.kdswap, "render", "--volume", args.volume, "--size", "64x64", "--quiet",
               "--control", "unix:" + sock, "--out", os.path.join(work, "x.png")],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        env=heap_environment(args.kdswap, work))
    client = Client(sock)
    pids = session_pids("render", sock, 3)
    samples = []  # (frame, {pid: (rss, fds, heap)})
    times = {}    # size -> [seconds]
    start = time.time()
    for frame in range(args.frames):
        if frame % 100 == 0 and frame:
            client.close()  # a client that drops, and the next that connects
            client = Client(sock)
        for command in schedule(frame):
            client.ask(command)
        client.ask({"cmd": "camera", "azimuth": 3})
        reply = client.ask({"cmd": "render"})
        key = ("change" if is_change(frame) else "steady", reply["size"][0])
        times.setdefault(key, []).append((frame, reply["seconds"]))
        if is_change(frame) or frame == args.frames - 1:
            samples.append((frame, sample(pids, work)))
    client.ask({"cmd": "quit"})
    client.close()
    code = session.wait(timeout=60)
    elapsed = time.time() - start
    shutil.rmtree(work, ignore_errors=True)

    print(f"soak: {args.frames} frames of {args.volume} in {elapsed:.0f} s, host + 2 render "
          f"ranks, session exit {code}")
    # Warm-up: by default one cycle of the three sizes and both tables (300 frames).
    ok = verdict(pids, samples, times, args.warm_up, not args.no_check_times,
                 args.verbose) and code == 0
    print("soak: passed" if ok else "soak: FAILED")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
