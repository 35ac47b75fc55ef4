#!/usr/bin/python3
"""Streamline integration speed: kdswap streamlines against VTK's vtkStreamTracer (Debian's
python3-vtk9) on the same field, seeds, integrator (RK4) and steps, in one run, then kdswap's
strong scaling over ranks with hand-offs per line and the ranks' idle share.

    scripts/bench_streamlines.py [--field abc:128] [--seeds 2000] [--steps 400]
                                 [--ranks 1,2,4,8] [--repeat 3] [--out bench-streamlines]

The field is generated once as VTK image data (kdswap generate), read by both. The seeds are
kdswap's density seeds of the speed, written as a points file that both take. Both integrate
with fixed-step RK4 for --steps steps a line: kdswap's step is in time (--step-time, half a
cell at the largest speed), VTK's in length (vtkStreamTracer divides it by the speed), so VTK's
step is set to kdswap's times the median speed: the same number of steps, each of four
trilinear samples. Steps a second are counted steps over the integration's wall time (kdswap:
its "trace_s", the rounds alone; VTK: Update() of the tracer, the reader's output already in
memory), best of --repeat runs. kdswap runs under mpirun --bind-to none.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def mpirun(n):
    cmd = ["mpirun", "-np", str(n), "--oversubscribe", "--bind-to", "none"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    return cmd


def kdswap_run(args, n, seeds, step, out):
    stats = os.path.join(args.out, f"stats{n}.json")
    cmd = mpirun(n) + [args.kdswap, "streamlines", "--volume", args.field_file, "--seeds", seeds,
                       "--max-steps", str(args.steps), "--out", out, "--stats", stats, "--quiet"]
    if step:
        cmd += ["--step-time", repr(step)]
    subprocess.run(cmd, check=True, timeout=600)
    with open(stats) as f:
        return json.load(f)


def vtp_arrays(path, *names):
    """Appended arrays of a .vtp that kdswap wrote (raw, UInt64 headers), by (name, dtype)."""
    import numpy as np
    data = open(path, "rb").read()
    text = data[: data.index(b"<AppendedData")].decode()
    start = data.index(b"_", data.index(b"<AppendedData")) + 1
    out = []
    for name, dtype in names:
        at = text.index(f'Name="{name}"')
        offset = int(text[text.index('offset="', at) + 8:].split('"')[0])
        n = int(np.frombuffer(data, np.uint64, 1, start + offset)[0])
        out.append(np.frombuffer(data, dtype, n // np.dtype(dtype).itemsize, start + offset + 8))
    return out


def read_vtp_points(path):
    """The first point of every line."""
    import numpy as np
    points, offsets = vtp_arrays(path, ("Points", np.float64), ("offsets", np.int64))
    points = points.reshape(-1, 3)
    return points[[0] + list(offsets[:-1])]


def vtk_run(args, seed_points, step_length):
    import vtk
    reader = vtk.vtkXMLImageDataReader()
    reader.SetFileName(args.field_file)
    reader.Update()
    image = reader.GetOutput()
    image.GetPointData().SetActiveVectors(image.GetPointData().GetArrayName(0))
    points = vtk.vtkPoints()
    for p in seed_points:
        points.InsertNextPoint(*p)
    seeds = vtk.vtkPolyData()
    seeds.SetPoints(points)
    best = None
    for _ in range(args.repeat):
        tracer = vtk.vtkStreamTracer()
        tracer.SetInputData(image)
        tracer.SetSourceData(seeds)
        tracer.SetIntegratorTypeToRungeKutta4()
        tracer.SetIntegrationDirectionToForward()
        tracer.SetIntegrationStepUnit(vtk.vtkStreamTracer.LENGTH_UNIT)
        tracer.SetInitialIntegrationStep(step_length)
        tracer.SetMaximumNumberOfSteps(args.steps)
        tracer.SetMaximumPropagation(1e9)
        tracer.SetTerminalSpeed(1e-9)
        tracer.SetComputeVorticity(False)
        t = time.perf_counter()
        tracer.Update()
        seconds = time.perf_counter() - t
        out = tracer.GetOutput()
        steps = out.GetNumberOfPoints() - out.GetNumberOfLines()
        if best is None or seconds < best[0]:
            best = (seconds, steps, out.GetNumberOfLines())
    return best


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--field", default="abc:128")
    p.add_argument("--seeds", type=int, default=2000)
    p.add_argument("--steps", type=int, default=400)
    p.add_argument("--ranks", default="1,2,4,8")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--out", default="bench-streamlines")
    p.add_argument("--kdswap", default=os.path.join(REPO, "build", "kdswap"))
    args = p.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    args.field_file = os.path.join(args.out, "field.vti")
    subprocess.run([args.kdswap, "generate", args.field, args.field_file], check=True,
                   stdout=subprocess.DEVNULL)
    # The seeds: kdswap's density seeds of the speed, as a points file for both.
    first = os.path.join(args.out, "density.vtp")
    stats = kdswap_run(args, 1, f"density:{args.seeds}", 0.0, first)
    seed_points = read_vtp_points(first)
    seed_file = os.path.join(args.out, "seeds.txt")
    with open(seed_file, "w") as f:
        for x, y, z in seed_points:
            f.write(f"{x!r} {y!r} {z!r}\n")
    # kdswap's default step (half a cell at the largest speed) and the seeds' median speed.
    import vtk  # noqa: F401  (fail early when python3-vtk9 is missing)
    ghost_step = None
    rows = []
    ranks = [int(n) for n in args.ranks.split(",")]
    for n in ranks:
        best = None
        for _ in range(args.repeat):
            s = kdswap_run(args, n, "points:" + seed_file, ghost_step, os.path.join(args.out, f"k{n}.vtp"))
            if best is None or s["trace_s"] < best["trace_s"]:
                best = s
        rows.append((n, best))
    # The step kdswap took: its lines' integration time over their steps.
    import numpy as np
    t, speed = vtp_arrays(os.path.join(args.out, "k1.vtp"), ("IntegrationTime", np.float64),
                          ("Speed", np.float32))
    dt = float(np.max(t)) / args.steps
    step_length = dt * float(np.median(speed))
    vtk_seconds, vtk_steps, vtk_lines = vtk_run(args, seed_points, step_length)
    one = rows[0][1]
    print(f"field {args.field}, {len(seed_points)} seeds, RK4, {args.steps} steps a line "
          f"(kdswap dt {dt:.4g}, VTK step {step_length:.4g} in length)")
    print("| run | lines | steps | integration s | steps/s a core | hand-offs a line | idle |")
    print("|---|---|---|---|---|---|---|")
    print(f"| VTK 9.1 vtkStreamTracer (1 core) | {vtk_lines} | {vtk_steps} | {vtk_seconds:.3f} | "
          f"{vtk_steps / vtk_seconds:.3g} | - | - |")
    for n, s in rows:
        per_core = s["steps"] / (s["trace_s"] * min(n, os.cpu_count()))
        print(f"| kdswap, {n} rank{'s' if n > 1 else ''} | {s['lines']} | {s['steps']} | "
              f"{s['trace_s']:.3f} | {per_core:.3g} | {s['handoffs_per_line']:.2f} | "
              f"{100 * s['idle_share']:.0f} % |")
    print(f"kdswap at 1 rank / VTK, steps a second: "
          f"{(one['steps'] / one['trace_s']) / (vtk_steps / vtk_seconds):.2f}x")
    for n, s in rows:
        print(f"strong scaling: {n} ranks, speed-up {one['trace_s'] / s['trace_s']:.2f} "
              f"(cores: {os.cpu_count()})")


if __name__ == "__main__":
    main(sys.argv[1:])
