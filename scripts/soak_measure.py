"""What the soaks share (scripts/soak.py, scripts/soak_viewer.py; docs/RELIABILITY.md#soak): the
session's kdswap processes, each one's resident memory and open descriptors read from /proc and
the bytes it holds on the heap (tests/soak/heap_count.cpp, preloaded), and the verdict: after
the warm-up no process's heap grows by more than LEAK_BYTES_PER_FRAME (the slope of a
least-squares fit, below) nor its VmRSS by more than RSS_BYTES_PER_FRAME, no process's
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
                        help="print every process's heap and RSS at every sample")


# The schedule repeats every 300 frames (3 sizes x 2 tables): memory is compared between samples
# at the same point of it, so that what a size or a table holds is not taken for growth.
PERIOD = 300

# The largest growth of the bytes a process holds on the heap, in bytes a frame: a leak of 300
# bytes a frame must fail (docs/RELIABILITY.md#soak measures the fit's noise and shows injected
# leaks failing). VmRSS is judged too, at 1 KiB a frame: it cannot show a small leak (glibc
# serves a leaked block from pages the heap already holds), but it sees memory that does not
# come from malloc (mapped segments, the JIT's code).
LEAK_BYTES_PER_FRAME = 150.0
RSS_BYTES_PER_FRAME = 1024.0

# The samples after the warm-up are fitted in this many consecutive parts, and the least growth
# of them is the process's: a leak grows memory in every part of a run, while a heap or a cache
# that grows once (a step of 0.5 MiB of VmRSS at frame ~2,450 in the render ranks, in every run
# here) lies in one part.
PARTS = 2


def growth_per_frame(points):
    """The growth of a series [(frame, bytes)] in bytes a frame: the slope of a least-squares
    line with one intercept for each point of the schedule's period (frame % PERIOD), so that
    only the change between samples at the same point counts. None without two points of the
    period sampled twice or more (no slope to fit)."""
    groups = {}
    for frame, value in points:
        groups.setdefault(frame % PERIOD, []).append((frame, float(value)))
    sxy = sxx = 0.0
    pairs = 0
    for group in groups.values():
        if len(group) < 2:
            continue
        mf = sum(f for f, _ in group) / len(group)
        mv = sum(v for _, v in group) / len(group)
        sxy += sum((f - mf) * (v - mv) for f, v in group)
        sxx += sum((f - mf) ** 2 for f, _ in group)
        pairs += len(group) - 1
    if pairs < 2 or sxx == 0.0:
        return None
    return sxy / sxx


def growth_by_part(points, parts=PARTS):
    """growth_per_frame of each of `parts` consecutive spans of equal length in frames of the
    series [(frame, bytes)]: a list with None where a part has too few samples."""
    if not points:
        return [None] * parts
    lo, hi = points[0][0], points[-1][0] + 1
    span = (hi - lo) / parts
    return [growth_per_frame([(f, v) for f, v in points if lo + i * span <= f < lo + (i + 1) * span])
            for i in range(parts)]


def rss_bytes(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return 1024 * int(line.split()[1])
    return 0


def fds(pid):
    return len(os.listdir(f"/proc/{pid}/fd"))


def heap_environment(kdswap, work):
    """The environment that preloads tests/soak/heap_count.cpp's library (built next to kdswap,
    in its build's tests/) into the session's processes, publishing into `work`. Exits when the
    library is missing: without it no small leak could fail the soak."""
    library = os.path.join(os.path.dirname(os.path.abspath(kdswap)), "tests",
                           "libkdswap_heap_count.so")
    if not os.path.exists(library):
        sys.exit(f"soak: {library} is missing (built with the tests: cmake --build build)")
    return dict(os.environ, LD_PRELOAD=library, KDSWAP_HEAP_COUNT_DIR=work)


def heap_bytes(pid, work):
    """The bytes process `pid` holds on the heap, as its preloaded counter publishes them."""
    with open(os.path.join(work, f"heap-{pid}"), "rb") as f:
        return int.from_bytes(f.read(8), "little", signed=True)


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


def sample(pids, work):
    """{pid: (VmRSS bytes, open descriptors, heap bytes)}."""
    return {p: (rss_bytes(p), fds(p), heap_bytes(p, work)) for p in pids}


def verdict(pids, samples, times, warm_from, check_times=True, verbose=False):
    """Prints each process's memory and descriptors after the warm-up (the samples at or after
    frame `warm_from`), and each kind of frame's median and slowest; True when all hold.
    Memory growth is growth_by_part over those samples, the least part at most
    LEAK_BYTES_PER_FRAME for the heap's bytes and RSS_BYTES_PER_FRAME for VmRSS; a fit over
    every sample of a part, not two ends, is what lets a small steady leak show through the
    noise. Descriptors: the last sample against the first, exactly.
    samples: [(frame, sample(pids, work))]; times: {(kind, size): [(frame, seconds)]}, the kind
    "steady" judged unless not `check_times` (the smoke tests: printed, not judged); `verbose`
    (and every failing process) prints each process's series at every sample."""
    warm = [s for s in samples if s[0] >= warm_from]
    first, last = warm[0][1] if warm else None, warm[-1][1] if warm else None
    ok = True
    for rank, p in enumerate(pids):
        rss = growth_by_part([(frame, values[p][0]) for frame, values in warm])
        heap = growth_by_part([(frame, values[p][2]) for frame, values in warm])
        if None in rss or None in heap:
            sys.exit(f"soak: too few samples after the warm-up ({warm_from} frames) to fit the "
                     f"memory's growth in {PARTS} parts of {2 * PERIOD} frames or more: run "
                     f"more frames")
        peak = max(s[1][p][0] for s in warm)
        fd_growth = last[p][1] - first[p][1]
        good = (min(heap) <= LEAK_BYTES_PER_FRAME and min(rss) <= RSS_BYTES_PER_FRAME and
                fd_growth <= 0)
        ok = ok and good

        def parts(slopes):
            return " / ".join(f"{g:+.0f}" for g in slopes)
        print(f"  process {rank} (pid {p}), frames {warm[0][0]}-{warm[-1][0]} in {PARTS} parts: "
              f"heap {first[p][2] / 2**20:.2f} -> {last[p][2] / 2**20:.2f} MiB, growth "
              f"{parts(heap)} bytes a frame (the least at most {LEAK_BYTES_PER_FRAME:.0f}); RSS "
              f"{first[p][0] / 2**20:.1f} -> {last[p][0] / 2**20:.1f} MiB (peak "
              f"{peak / 2**20:.1f}), growth {parts(rss)} (at most {RSS_BYTES_PER_FRAME:.0f}); "
              f"descriptors {first[p][1]} -> {last[p][1]}{'' if good else '  FAIL'}")
        if not good or verbose:  # the whole series, to tell a steady climb from a step
            print("    heap KiB, RSS MiB by frame: " + ", ".join(
                f"{frame} {values[p][2] / 1024:.1f} {values[p][0] / 2**20:.1f}"
                for frame, values in samples))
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
