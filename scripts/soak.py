#!/usr/bin/python3
"""A soak of one long session (docs/RELIABILITY.md#soak): `kdswap render --control unix:SOCKET`
with host + 2 render ranks renders FRAMES frames of an orbit while the transfer function changes
every 50 frames and the image size every 100 (64², 96², 128²), and the client drops its
connection and connects again every 100 frames. Every 50 frames each rank's resident memory
(VmRSS) and open file descriptors are read from /proc. Passes when, after the warm-up (the first
300 frames: a cycle of the sizes and tables), no rank's memory grows by more than 1 %, no rank's
descriptors grow, and no steady frame is slower than 3x the median of frames of its size (the
frame right after a change, which rebuilds the table or the frame buffers, is reported apart).

    scripts/soak.py [--frames 2000] [--kdswap build/kdswap] [--volume marschner-lobb:48]
"""
import argparse
import json
import os
import re
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def fds(pid):
    return len(os.listdir(f"/proc/{pid}/fd"))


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
        reply = json.loads(line)
        if not reply.get("ok"):
            sys.exit(f"soak: {message['cmd']} failed: {reply.get('error')}")
        return reply

    def close(self):
        self.s.close()


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=2000)
    parser.add_argument("--kdswap", default=os.path.join(here, "..", "build", "kdswap"))
    parser.add_argument("--volume", default="marschner-lobb:48")
    args = parser.parse_args()
    work = tempfile.mkdtemp(prefix="kdswap-soak-")
    sock = os.path.join(work, "control.sock")
    mpi = ["mpiexec", "--oversubscribe", "-n", "3"]
    if os.geteuid() == 0:
        mpi.append("--allow-run-as-root")
    session = subprocess.Popen(
        mpi + [args.kdswap, "render", "--volume", args.volume, "--size", "64x64", "--quiet",
               "--control", "unix:" + sock, "--out", os.path.join(work, "x.png")],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    client = Client(sock)
    pids = subprocess.run(["pgrep", "-f", f"[k]dswap render .*{re.escape(sock)}"],
                          capture_output=True, text=True).stdout.split()
    def comm(p):
        try:
            with open(f"/proc/{p}/comm") as f:
                return f.read().strip()
        except OSError:
            return ""
    pids = [p for p in pids if comm(p) == "kdswap"]  # not mpiexec
    if len(pids) != 3:
        sys.exit(f"soak: expected 3 kdswap processes, found {pids}")
    sizes = [64, 96, 128]
    tables = [[0, 0, 0.5, 0, 1, 0.8, 0.5, 0], [0, 0, 0.5, 0, 0.4, 0.1, 0.5, 0, 1, 0.9, 0.5, 0]]
    samples = []  # (frame, {pid: (rss, fds)})
    times = {}    # size -> [seconds]
    start = time.time()
    for frame in range(args.frames):
        if frame % 100 == 0 and frame:
            client.close()  # a client that drops, and the next that connects
            client = Client(sock)
        if frame % 100 == 0:
            n = sizes[(frame // 100) % len(sizes)]
            client.ask({"cmd": "set", "scene": {"image": {"size": [n, n]}}})
        if frame % 50 == 0:
            client.ask({"cmd": "volume", "volume": 1, "set": {"transfer_function": [
                {"RGBPoints": [0, 0.2, 0.3, 1, 1, 1, 0.9, 0.4],
                 "Points": tables[(frame // 50) % 2]}]}})
        client.ask({"cmd": "camera", "azimuth": 3})
        reply = client.ask({"cmd": "render"})
        # A frame right after a change rebuilds what changed (the pre-integration table, the
        # frame buffers): counted apart from the steady frames.
        key = ("change" if frame % 50 == 0 else "steady", reply["size"][0])
        times.setdefault(key, []).append(reply["seconds"])
        if frame % 50 == 0 or frame == args.frames - 1:
            samples.append((frame, {p: (rss_kib(p), fds(p)) for p in pids}))
    client.ask({"cmd": "quit"})
    client.close()
    code = session.wait(timeout=60)
    elapsed = time.time() - start
    shutil.rmtree(work, ignore_errors=True)

    # Warm-up: one cycle of the three sizes and both tables (300 frames), or a fifth.
    warm = [s for s in samples if s[0] >= max(300, args.frames // 5)]
    if len(warm) < 2:
        sys.exit("soak: too few frames after the warm-up (300): run more")
    first, last = warm[0][1], warm[-1][1]
    ok = code == 0
    print(f"soak: {args.frames} frames of {args.volume} in {elapsed:.0f} s, host + 2 render "
          f"ranks, session exit {code}")
    for rank, p in enumerate(pids):
        growth = 100.0 * (last[p][0] - first[p][0]) / first[p][0]
        peak = max(s[1][p][0] for s in warm)
        fd_growth = last[p][1] - first[p][1]
        good = growth <= 1.0 and fd_growth <= 0
        ok = ok and good
        print(f"  process {rank} (pid {p}): RSS {first[p][0] / 1024:.1f} -> "
              f"{last[p][0] / 1024:.1f} MiB after frame {warm[0][0]} ({growth:+.2f} %, peak "
              f"{peak / 1024:.1f}), descriptors {first[p][1]} -> {last[p][1]}"
              f"{'' if good else '  FAIL'}")
    for kind, n in sorted(times, key=lambda k: (k[0] != "steady", k[1])):
        t = times[(kind, n)]
        median, worst = statistics.median(t), max(t)
        good = kind != "steady" or worst <= 3.0 * median
        ok = ok and good
        print(f"  {n}x{n} {kind}: {len(t)} frames, median {1000 * median:.1f} ms, slowest "
              f"{1000 * worst:.1f} ms ({worst / median:.2f}x the median){'' if good else '  FAIL'}")
    print("soak: passed" if ok else "soak: FAILED")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
