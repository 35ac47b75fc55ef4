#!/usr/bin/python3
"""Strong and weak scaling of `kdswap render`: runs it under mpirun with --stats for each
configuration, writes a CSV of per-phase medians and draws PNG plots.

    scripts/scaling.py [--ranks 1,2,4,8] [--volumes ch2,sphere:512] [--weak sphere:128]
                       [--streamlines abc:128 [--seeds 2000]]
                       [--sizes 512] [--frames 5] [--binding none|core] [--tcp]
                       [--netcluster [--rate 1gbit] [--delay D]]
                       [--out scaling-out] [--kdswap build/kdswap] [--smoke]

Runs (every run uses N render ranks plus the host, so mpirun -np N+1):
- strong: each volume of --volumes at every N of --ranks, every size of --sizes. `ch2` means
  scenes/ch2.json (the ch2 MRI, 181x217x181, mri transfer function); anything else is passed as
  --volume with the ct preset (`sphere:512`: a generated 512^3 radial field). Bricks are sampled at
  the data's resolution (--brick-res native) so every N renders the same voxels.
- weak: the problem grows with N so that each rank's share of the work stays the same. The
  renderer's work is its samples, (image pixels) x (samples along a ray), and a ray takes about
  one sample per voxel it crosses; so both grow: the volume of --weak (GEN:B, default sphere:128)
  is GEN:round(B*N^(1/3)) and the image side round(S*N^(1/3)) for each S of --sizes. At
  N = 1, 2, 4, 8 that is 128^3, 161^3, 203^3, 256^3 voxels (about B^3 a rank) and 512^2, 645^2,
  813^2, 1024^2 pixels; the samples grow as D*S^2, that is as N.

--netcluster runs every configuration across the namespace cluster of scripts/netcluster.sh
(root only): the script brings up as many nodes as the largest N (one render rank a node, each
node's link limited by --rate and, where the kernel has netem, delayed by --delay), places the
host on the first node with render rank N (mpirun --map-by node: rank i on node i mod nodes), so
that every round of the composite and the gather crosses the network, and takes the cluster
down at the end. The nodes are namespaces of this one machine: they share its cores, so the
compute does not scale with them (the report says so and uses E_cpu); what the runs measure is
the network's part. The CSV and the plots carry the network settings (nodes, rate, delay).

Per run, each phase's figure is the median over frames (the first --warmup frames dropped) of the
median over the ranks that take part; `total` is the host's wall time a frame; `cpu` is the
median over frames of the CPU seconds summed over all ranks (cpu_s.sum in the stats, each
process's CLOCK_PROCESS_CPUTIME_ID, llvmpipe's threads included).

Speed-up and efficiency, with T(N) the median total and w(N) the work of the run relative to the
N = 1 run of the same series:
- from wall time:  S(N) = w(N)*T(1)/T(N),   E(N) = S(N)/N.
  w(N) = 1 for strong scaling; for weak scaling the sample ratio (D(N)/D(1))*(pixels(N)/pixels(1))
  with D the volume's longest side, about N (so E(N) is about T(1)/T(N), the usual weak form).
- from CPU time:   E_cpu(N) = w(N)*C(1)/C(N),   S_cpu(N) = N*E_cpu(N),
  with C(N) the CPU seconds a frame summed over all ranks. E_cpu is the efficiency the run would
  have if every rank had its own cores, the load were balanced and waiting cost no CPU (kdswap's
  ranks yield while they wait): it charges the extra work of the parallel run (ghost voxels,
  more slices, compositing, messages) but not load imbalance, so it is an upper bound on the
  dedicated-machine efficiency. Wall-time efficiency is meaningless when ranks share cores, so
  when a run has more render ranks than this process may use cores (os.sched_getaffinity), the
  plots and the report use E_cpu, and say so; the CSV always holds both.

Outputs under --out: scaling.csv (one row per run), phases.png (time per phase against N, one
panel per series), speedup.png (speed-up and efficiency against N), report.txt (which
efficiency was used, and why), and each run's stats JSON under json/. Progress goes to stderr, one
line per run. A failed run stops the script with one line naming the run and exit status 1.
"""

import argparse
import csv
import json
import os
import re
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

PHASES = ["broadcast", "render", "composite", "gather", "write"]
COLUMNS = (["kind", "volume", "dims", "voxels", "ranks", "size", "frames", "total"] + PHASES +
           ["render_max", "cpu", "cpu_max", "speedup", "efficiency", "speedup_cpu",
            "efficiency_cpu", "transport", "nodes", "rate", "delay"])
REPO = Path(__file__).resolve().parent.parent


class RunFailed(Exception):
    pass


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ranks", default="1,2,4,8", help="render rank counts, comma-separated")
    p.add_argument("--volumes", default="ch2,sphere:512",
                   help="strong-scaling volumes: ch2 or a generator/file, comma-separated; "
                        "'none' skips strong scaling")
    p.add_argument("--weak", default="sphere:128",
                   help="weak-scaling generator GEN:B (GEN:round(B*N^(1/3)) at N ranks); "
                        "'none' skips weak scaling")
    p.add_argument("--sizes", default="512", help="image sizes (square), comma-separated")
    p.add_argument("--frames", type=int, default=5, help="frames a run (an orbit)")
    p.add_argument("--warmup", type=int, default=1, help="first frames left out of the medians")
    p.add_argument("--binding", choices=["none", "core"], default="none",
                   help="mpirun --bind-to")
    p.add_argument("--tcp", action="store_true",
                   help="force MPI's TCP transport (--mca pml ob1 --mca btl tcp,self) and "
                        "composite by messages (render --no-shared)")
    p.add_argument("--netcluster", action="store_true",
                   help="run across scripts/netcluster.sh's namespace nodes, one render rank a "
                        "node (root only)")
    p.add_argument("--rate", default="1gbit",
                   help="--netcluster: each node's link rate (tc tbf), e.g. 1gbit, 100mbit; "
                        "'none' for the veth pair's own")
    p.add_argument("--delay", default="none",
                   help="--netcluster: added latency (tc netem), e.g. 50us; 'none'")
    p.add_argument("--out", default="scaling-out", help="output folder")
    p.add_argument("--kdswap", default=str(REPO / "build" / "kdswap"), help="kdswap binary")
    p.add_argument("--mpirun", default="mpirun", help="mpirun command")
    p.add_argument("--timeout", type=float, default=900, help="seconds a run may take")
    p.add_argument("--streamlines", metavar="FIELD",
                   help="instead: strong scaling of `kdswap streamlines` over FIELD (a vector "
                        "generator such as abc:128) at each of --ranks ranks, density seeds")
    p.add_argument("--seeds", type=int, default=2000, help="--streamlines: density seeds")
    p.add_argument("--smoke", action="store_true",
                   help="a tiny configuration: sphere:32 strong and weak, 64x64, ranks 1 and 2, "
                        "2 frames")
    a = p.parse_args(argv)
    if a.smoke:
        a.ranks, a.volumes, a.weak, a.sizes, a.frames = "1,2", "sphere:32", "sphere:32", "64", 2
    try:
        a.ranks = [int(n) for n in a.ranks.split(",")]
        a.sizes = [int(s) for s in a.sizes.split(",")]
    except ValueError:
        p.error("--ranks and --sizes take comma-separated integers, e.g. 1,2,4,8")
    if not a.ranks or min(a.ranks) < 1 or 1 not in a.ranks:
        p.error("--ranks must be positive and include 1 (the baseline of speed-up)")
    if min(a.sizes) < 1:
        p.error("--sizes must be positive")
    if a.frames < 1 or a.warmup < 0:
        p.error("--frames must be at least 1 and --warmup at least 0")
    a.warmup = min(a.warmup, a.frames - 1)  # keep at least one frame
    if a.netcluster and a.tcp:
        p.error("--netcluster and --tcp: choose one (between nodes the cluster is TCP already)")
    if a.netcluster and os.geteuid() != 0:
        p.error("--netcluster needs root (network namespaces)")
    a.volumes = [v for v in a.volumes.split(",") if v and v != "none"]
    if a.weak != "none" and not re.fullmatch(r"[a-z-]+:\d+", a.weak):
        p.error("--weak expects GEN:B, e.g. sphere:128, or 'none'")
    return a


def weak_volume(spec, n):
    gen, base = spec.rsplit(":", 1)
    return f"{gen}:{round(int(base) * n ** (1.0 / 3.0))}"


def plan(a):
    """The runs, in order: (kind, volume, ranks, size)."""
    runs = []
    for vol in a.volumes:  # may be empty: weak scaling only
        for size in a.sizes:
            for n in a.ranks:
                runs.append(("strong", vol, n, size))
    if a.weak != "none":
        for size in a.sizes:
            for n in a.ranks:
                runs.append(("weak", weak_volume(a.weak, n), n, round(size * n ** (1.0 / 3.0))))
    return runs


NETCLUSTER = str(REPO / "scripts" / "netcluster.sh")


def nodes_for(n):
    """--netcluster: the nodes a run of n render ranks takes (one render rank a node)."""
    return max(n, 1)


def mpirun_prefix(a, processes, cores):
    if a.netcluster:
        # netcluster.sh adds the hostfile, the launcher and --allow-run-as-root; rank i goes to
        # node i mod nodes, so the host shares the first node with the last render rank.
        nodes = nodes_for(processes - 1)
        return [NETCLUSTER, "mpirun", "--nodes", str(nodes), "--oversubscribe", "--bind-to",
                "none", "--map-by", "node", "-np", str(processes)]
    cmd = [a.mpirun, "--oversubscribe"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    # Binding more processes than cores to cores needs overload-allowed.
    bind = a.binding if a.binding == "none" or processes <= cores else "core:overload-allowed"
    cmd += ["--bind-to", bind]
    if a.tcp:
        cmd += ["--mca", "pml", "ob1", "--mca", "btl", "tcp,self"]
    return cmd + ["-np", str(processes)]


def volume_args(vol):
    if vol == "ch2":
        return ["--scene", str(REPO / "scenes" / "ch2.json")]
    return ["--volume", vol, "--tf", str(REPO / "presets" / "ct.json")]


def run_one(a, kind, vol, n, size, cores, out):
    name = f"{kind}_{re.sub(r'[^A-Za-z0-9]+', '_', vol)}_n{n}_{size}"
    stats = out / "json" / f"{name}.json"
    cmd = mpirun_prefix(a, n + 1, cores) + [
        a.kdswap, "render", *volume_args(vol), "--brick-res", "native",
        "--size", f"{size}x{size}", "--frames", str(a.frames), "--orbit", "90",
        "--out", str(out / "frames" / "frame.png"), "--stats", str(stats), "--quiet"]
    if a.tcp:
        cmd.append("--no-shared")  # no shared window either: every byte over the TCP stack
    env = dict(os.environ, OMPI_MCA_rmaps_base_oversubscribe="1")
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=a.timeout, env=env)
    except subprocess.TimeoutExpired:
        raise RunFailed(f"{kind} {vol} n={n} {size}²: no result after {a.timeout:g} s "
                        f"({shlex.join(cmd)})")
    except OSError as e:
        raise RunFailed(f"{kind} {vol} n={n} {size}²: cannot start {cmd[0]}: {e.strerror}")
    if r.returncode != 0 or not stats.exists():
        # kdswap's own "kdswap[R] error:" line if there is one, else mpirun's first sentence.
        lines = [l.strip() for l in r.stdout.splitlines() if re.search(r"[A-Za-z]", l)]
        errors = [l for l in lines if re.match(r"kdswap\[\d+\] error:", l)]
        why = errors[0] if errors else lines[0] if lines else "no output"
        raise RunFailed(f"{kind} {vol} n={n} {size}²: exit {r.returncode}: {why} "
                        f"({shlex.join(cmd)})")
    return json.loads(stats.read_text())


def netcluster(*args):
    """Runs scripts/netcluster.sh ARGS; a failure is a RunFailed naming it."""
    r = subprocess.run([NETCLUSTER, *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    if r.returncode != 0:
        raise RunFailed(f"netcluster.sh {' '.join(args)}: {r.stdout.strip()}")
    return r.stdout.strip()


def transport_of(a):
    if a.netcluster:
        return "netcluster"
    return "tcp" if a.tcp else "default"


def summarise(a, kind, vol, n, size, stats):
    frames = stats["frames"][a.warmup:] or stats["frames"]
    med = lambda f: statistics.median(f(fr) for fr in frames)
    dims = stats.get("dims", [0, 0, 0])
    row = {"kind": kind, "volume": vol, "dims": "x".join(str(d) for d in dims),
           "voxels": dims[0] * dims[1] * dims[2], "ranks": n, "size": size,
           "frames": len(frames), "total": med(lambda f: f["total_s"])}
    for ph in PHASES:
        row[ph] = med(lambda f: f["phases"][ph]["median"])
    row["render_max"] = med(lambda f: f["phases"]["render"]["max"])
    row["cpu"] = med(lambda f: f["cpu_s"]["sum"])
    row["cpu_max"] = med(lambda f: f["cpu_s"]["max"])
    row["transport"] = transport_of(a)
    row["nodes"] = nodes_for(n) if a.netcluster else 1
    row["rate"] = a.rate if a.netcluster else "none"
    row["delay"] = a.delay if a.netcluster else "none"
    return row


def add_efficiency(rows):
    """Speed-up and efficiency against the N = 1 run of the same series (see the docstring)."""
    for r in rows:
        base = next(b for b in rows if b["ranks"] == 1 and series_key(b) == series_key(r))
        w = 1.0
        if r["kind"] == "weak":
            side = lambda row: max(int(d) for d in row["dims"].split("x"))
            w = (side(r) / side(base)) * (r["size"] / base["size"]) ** 2
        n = r["ranks"]
        r["speedup"] = w * base["total"] / r["total"]
        r["efficiency"] = r["speedup"] / n
        r["efficiency_cpu"] = w * base["cpu"] / r["cpu"] if r["cpu"] > 0 else float("nan")
        r["speedup_cpu"] = n * r["efficiency_cpu"]


def series_key(r):
    """(kind, volume, size) for strong runs; weak runs by generator and the size at N = 1."""
    if r["kind"] == "strong":
        return ("strong", r["volume"], r["size"])
    base_size = round(r["size"] / r["ranks"] ** (1.0 / 3.0))
    return ("weak", r["volume"].split(":")[0] + " (grows)", base_size)


def series(rows):
    """Rows grouped by series_key, each sorted by ranks."""
    groups = {}
    for r in rows:
        groups.setdefault(series_key(r), []).append(r)
    return {k: sorted(v, key=lambda r: r["ranks"]) for k, v in groups.items()}


def plot(rows, out, use_cpu, title_note):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    groups = series(rows)
    cols = min(3, len(groups))
    nrows = (len(groups) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(5 * cols, 3.8 * nrows), squeeze=False)
    for ax, ((kind, label, size), rs) in zip(axes.flat, groups.items()):
        ns = [r["ranks"] for r in rs]
        for key, style in [("total", "k-o")] + [(p, "-o") for p in PHASES] + [("cpu", "k:s")]:
            ax.plot(ns, [max(r[key], 1e-5) for r in rs], style, label=key, markersize=4)
        ax.set(yscale="log", xlabel="render ranks N", ylabel="seconds a frame",
               title=f"{kind}: {label}, {size}²" + (" (grows)" if kind == "weak" else ""))
        ax.set_xscale("log", base=2)
        ax.set_xticks(ns, [str(n) for n in ns])
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(groups):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"kdswap: time per phase (medians){title_note}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "phases.png", dpi=90)
    plt.close(fig)

    fig, (ax_s, ax_e) = plt.subplots(1, 2, figsize=(11, 4))
    all_n = sorted({r["ranks"] for r in rows})
    ax_s.plot(all_n, all_n, "k--", label="ideal", linewidth=0.8)
    ax_e.axhline(1.0, color="k", linestyle="--", linewidth=0.8)
    for (kind, label, size), rs in groups.items():
        ns = [r["ranks"] for r in rs]
        s_key, e_key = ("speedup_cpu", "efficiency_cpu") if use_cpu else ("speedup", "efficiency")
        line, = ax_s.plot(ns, [r[s_key] for r in rs], "-o", label=f"{kind} {label} {size}²")
        ax_e.plot(ns, [r[e_key] for r in rs], "-o", color=line.get_color())
        if use_cpu:  # the wall-time figures, faint, for reference
            ax_e.plot(ns, [r["efficiency"] for r in rs], ":", color=line.get_color(), alpha=0.5)
    basis = "CPU time (dotted: wall time)" if use_cpu else "wall time"
    ax_s.set(xlabel="render ranks N", ylabel="speed-up", title=f"speed-up from {basis}")
    ax_e.set(xlabel="render ranks N", ylabel="efficiency", title=f"efficiency from {basis}",
             ylim=(0, 1.2))
    for ax in (ax_s, ax_e):
        ax.set_xscale("log", base=2)
        ax.set_xticks(all_n, [str(n) for n in all_n])
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, alpha=0.3)
    ax_s.legend(fontsize=7)
    if title_note:
        fig.suptitle(title_note.strip(" —\n").replace("\n", "; "), fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "speedup.png", dpi=90)
    plt.close(fig)


def streamline_scaling(a, out):
    """Strong scaling of the integration: every rank integrates (mpirun -np N), the same
    density seeds and RK4 steps at each N; the figure is the rounds' wall time (trace_s)."""
    rows = []
    for n in a.ranks:
        stats = out / "json" / f"streamlines_n{n}.json"
        cmd = mpirun_prefix(a, n, len(os.sched_getaffinity(0))) + [
            a.kdswap, "streamlines", "--volume", a.streamlines, "--seeds",
            f"density:{a.seeds}", "--max-steps", "400", "--quiet", "--stats", str(stats),
            "--out", str(out / f"streamlines_n{n}.vtp")]
        subprocess.run(cmd, check=True, timeout=a.timeout)
        rows.append((n, json.loads(stats.read_text())))
    t1 = rows[0][1]["trace_s"]
    report = [f"kdswap streamlines scaling: {a.streamlines}, density:{a.seeds}, RK4, 400 steps "
              f"a line, binding {a.binding}",
              "| N | lines | steps | trace s | speed-up | E | hand-offs a line | idle |",
              "|---|---|---|---|---|---|---|---|"]
    for n, s in rows:
        speedup = t1 / s["trace_s"]
        report.append(f"| {n} | {s['lines']} | {s['steps']} | {s['trace_s']:.3f} | "
                      f"{speedup:.2f} | {speedup / n:.2f} | {s['handoffs_per_line']:.2f} | "
                      f"{100 * s['idle_share']:.0f} % |")
    (out / "streamlines.txt").write_text("\n".join(report) + "\n")
    print("\n".join(report))
    return 0


def main(argv):
    a = parse_args(argv)
    out = Path(a.out)
    if a.streamlines:
        (out / "json").mkdir(parents=True, exist_ok=True)
        return streamline_scaling(a, out)
    (out / "json").mkdir(parents=True, exist_ok=True)
    (out / "frames").mkdir(exist_ok=True)
    if not os.access(a.kdswap, os.X_OK):
        print(f"scaling.py: --kdswap {a.kdswap}: not an executable (build it: cmake --build "
              f"build --target kdswap)", file=sys.stderr)
        return 1
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    runs = plan(a)
    rows = []
    start = time.monotonic()
    try:
        if a.netcluster:
            up = ["up", str(nodes_for(max(a.ranks)))]
            up += [] if a.rate == "none" else ["--rate", a.rate]
            up += [] if a.delay == "none" else ["--delay", a.delay]
            print(netcluster(*up), file=sys.stderr, flush=True)
        for i, (kind, vol, n, size) in enumerate(runs):
            print(f"[{i + 1}/{len(runs)}] {kind} {vol} n={n} {size}² … "
                  f"({i} done, {len(runs) - i} to go, {time.monotonic() - start:.0f} s so far)",
                  file=sys.stderr, flush=True)
            stats = run_one(a, kind, vol, n, size, cores, out)
            rows.append(summarise(a, kind, vol, n, size, stats))
    except RunFailed as e:
        print(f"scaling.py: run failed: {e}", file=sys.stderr)
        return 1
    finally:
        if a.netcluster:
            subprocess.run([NETCLUSTER, "down"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    add_efficiency(rows)

    with open(out / "scaling.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})

    max_n = max(a.ranks)
    use_cpu = max_n > cores
    if use_cpu:
        why = (f"efficiency from per-rank CPU time (E_cpu = w*C(1)/C(N)): up to {max_n} render "
               f"ranks share {cores} usable cores, so wall time measures the sharing")
    else:
        why = (f"efficiency from wall time (E = w*T(1)/(N*T(N))): {cores} usable cores for at "
               f"most {max_n} render ranks")
    note = " — ranks share cores; efficiency from CPU time" if use_cpu else ""
    if a.netcluster:
        note += (f"\nnetcluster: 1 render rank a node, link rate {a.rate}, delay {a.delay}; "
                 f"the nodes share this machine's {cores} cores")
    plot(rows, out, use_cpu, note)
    transport = ("tcp (--mca btl tcp,self, render --no-shared)" if a.tcp
                 else f"netcluster (one render rank a node over TCP, link rate {a.rate}, delay "
                      f"{a.delay}; the host on node 1)" if a.netcluster
                 else "Open MPI default (shared memory; compositing in a shared window)")
    report = [f"kdswap scaling: {len(rows)} runs, {a.frames} frames each ({a.warmup} warm-up), "
              f"binding {a.binding}, transport {transport}", why, f"csv: {out / 'scaling.csv'}",
              f"plots: {out / 'phases.png'} {out / 'speedup.png'}", "",
              "| kind | volume | N | nodes | image | total s | render | composite | gather | "
              "cpu s | E | E_cpu |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        report.append(f"| {r['kind']} | {r['volume']} | {r['ranks']} | {r['nodes']} | "
                      f"{r['size']}² | {r['total']:.3f} | {r['render']:.3f} | "
                      f"{r['composite']:.4f} | {r['gather']:.4f} | {r['cpu']:.3f} | "
                      f"{r['efficiency']:.2f} | {r['efficiency_cpu']:.2f} |")
    (out / "report.txt").write_text("\n".join(report) + "\n")
    print("\n".join(report))
    print(f"done: {len(rows)} runs in {time.monotonic() - start:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
