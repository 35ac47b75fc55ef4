"""What the soaks share (scripts/soak.py, scripts/soak_viewer.py; docs/RELIABILITY.md#soak): the
session's kdswap processes, each one's resident memory and open descriptors read from /proc, and
the verdict: after the warm-up no process's memory grows by more than 1 %, no process's
descriptors grow, and no steady frame is slower than 3x the median of the frames of its size."""
import os
import re
import statistics
import subprocess
import sys


# The schedule both soaks drive: the image size changes every 100 frames, the transfer function
# every 50 (two tables in turn).
SIZES = (64, 96, 128)
TABLES = ([0, 0, 0.5, 0, 1, 0.8, 0.5, 0], [0, 0, 0.5, 0, 0.4, 0.1, 0.5, 0, 1, 0.9, 0.5, 0])


def size_at(frame):
    return SIZES[(frame // 100) % len(SIZES)]


def is_change(frame):
    """Whether the schedule changes something before frame `frame`: such a frame rebuilds what
    changed (the pre-integration table, the frame buffers), and its time is reported apart from
    the steady frames'."""
    return frame % 50 == 0


def schedule(frame):
    """The control commands the schedule sends before frame `frame`'s camera step: the image
    size every 100 frames, the transfer function of volume 1 every 50."""
    commands = []
    if frame % 100 == 0:
        n = size_at(frame)
        commands.append({"cmd": "set", "scene": {"image": {"size": [n, n]}}})
    if frame % 50 == 0:
        commands.append({"cmd": "volume", "volume": 1, "set": {"transfer_function": [
            {"RGBPoints": [0, 0.2, 0.3, 1, 1, 1, 0.9, 0.4], "Points": TABLES[(frame // 50) % 2]}]}})
    return commands


def checked(message, reply):
    """`reply` when the session accepted `message`; otherwise exits naming the command."""
    if not reply.get("ok"):
        sys.exit(f"soak: {message['cmd']} failed: {reply.get('error')}")
    return reply


def add_arguments(parser, warm_up, warm_up_help):
    """The soaks' common flags: --frames, --kdswap, --volume, --warm-up, --no-check-times,
    --verbose."""
    here = os.path.dirname(os.path.abspath(__file__))
    parser.add_argument("--frames", type=int, default=2000)
    parser.add_argument("--kdswap", default=os.path.join(here, "..", "build", "kdswap"))
    parser.add_argument("--volume", default="marschner-lobb:48")
    parser.add_argument("--warm-up", type=int, default=warm_up, help=warm_up_help)
    parser.add_argument("--no-check-times", action="store_true",
                        help="print the frame times without judging them (the smoke test)")
    parser.add_argument("--verbose", action="store_true",
                        help="print every process's RSS at every sample")


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def fds(pid):
    return len(os.listdir(f"/proc/{pid}/fd"))


def session_pids(command, marker, count):
    """The pids of the `count` kdswap processes (not mpiexec) of `kdswap COMMAND ... MARKER ...`."""
    listed = subprocess.run(["pgrep", "-f", f"[k]dswap {command} .*{re.escape(marker)}"],
                            capture_output=True, text=True).stdout.split()

    def comm(p):
        try:
            with open(f"/proc/{p}/comm") as f:
                return f.read().strip()
        except OSError:
            return ""
    pids = [p for p in listed if comm(p) == "kdswap"]
    if len(pids) != count:
        sys.exit(f"soak: expected {count} kdswap processes, found {pids}")
    return pids


def sample(pids):
    """{pid: (VmRSS KiB, open descriptors)}."""
    return {p: (rss_kib(p), fds(p)) for p in pids}


def verdict(pids, samples, times, warm_from, check_times=True, verbose=False):
    """Prints each process's memory and descriptors after the warm-up (the samples at or after
    frame `warm_from`), and each kind of frame's median and slowest; True when all hold.
    Memory growth is the mean of the last quarter of those samples against the mean of the
    first quarter (2 samples at least each): VmRSS moves by a few tenths of a MiB from sample to
    sample as glibc's arenas keep or return freed pages, and one sample at either end must not
    decide. Descriptors: the last sample against the first, exactly.
    samples: [(frame, sample(pids))]; times: {(kind, size): [(frame, seconds)]}, the kind
    "steady" judged unless not `check_times` (the smoke tests: printed, not judged); `verbose`
    (and every failing process) prints each process's RSS at every sample."""
    warm = [s for s in samples if s[0] >= warm_from]
    if len(warm) < 4:
        sys.exit(f"soak: too few samples after the warm-up ({warm_from} frames): run more")
    q = max(2, len(warm) // 4)
    first, last = warm[0][1], warm[-1][1]
    ok = True
    for rank, p in enumerate(pids):
        early = statistics.mean(s[1][p][0] for s in warm[:q])
        late = statistics.mean(s[1][p][0] for s in warm[-q:])
        growth = 100.0 * (late - early) / early
        peak = max(s[1][p][0] for s in warm)
        fd_growth = last[p][1] - first[p][1]
        good = growth <= 1.0 and fd_growth <= 0
        ok = ok and good
        print(f"  process {rank} (pid {p}): RSS {early / 1024:.1f} -> {late / 1024:.1f} MiB "
              f"(means of the first and last {q} samples after frame {warm[0][0]}: "
              f"{growth:+.2f} %; peak {peak / 1024:.1f}), descriptors {first[p][1]} -> "
              f"{last[p][1]}{'' if good else '  FAIL'}")
        if not good or verbose:  # the whole series, to tell a steady climb from a step
            print("    RSS MiB by frame: " + ", ".join(
                f"{frame} {values[p][0] / 1024:.1f}" for frame, values in samples))
    for kind, n in sorted(times, key=lambda k: (k[0] != "steady", k[1])):
        t = times[(kind, n)]
        median = statistics.median(s for _, s in t)
        at, worst = max(t, key=lambda x: x[1])
        good = not check_times or kind != "steady" or worst <= 3.0 * median
        ok = ok and good
        print(f"  {n}x{n} {kind}: {len(t)} frames, median {1000 * median:.1f} ms, slowest "
              f"{1000 * worst:.1f} ms at frame {at} ({worst / median:.2f}x the median)"
              f"{'' if good else '  FAIL'}")
    return ok
