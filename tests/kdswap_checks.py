"""What the Python tests of kdswap share (tests/web/, tests/window/): named checks that print as
they go and fail the test at the end, the mpiexec command line, and `kdswap compare`'s PSNR."""
import argparse
import os
import re
import subprocess
import sys

failures = []


def skip(reason):
    """A test that cannot run here (a dependency missing): exit 77, which ctest counts as
    skipped; with KDSWAP_REQUIRE_ALL=1 (CI) a failure instead, exit 1."""
    if os.environ.get("KDSWAP_REQUIRE_ALL") == "1":
        print(f"FAIL  {reason} (KDSWAP_REQUIRE_ALL=1: a missing dependency is a failure)")
        sys.exit(1)
    print(f"skipped: {reason}")
    sys.exit(77)


def check(ok, what):
    """Prints `what` as passed or failed; a failure fails the test at finish()."""
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def finish(context=""):
    """Exits 1 with the failures listed (and `context`, e.g. the session's last lines) when any
    check failed."""
    if failures:
        print(f"{len(failures)} failed:\n  " + "\n  ".join(failures))
        if context:
            print(context)
        sys.exit(1)
    print("all passed")


def arguments():
    """--kdswap (the binary) and --out (a folder for the test's files, made empty)."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--kdswap", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name in os.listdir(args.out):
        path = os.path.join(args.out, name)
        if os.path.isfile(path):
            os.remove(path)
    return args


def mpiexec(n):
    """mpiexec for `n` processes on this machine (oversubscribed; as root where the test runs so)."""
    command = ["mpiexec", "--oversubscribe", "-n", str(n)]
    if os.geteuid() == 0:
        command.append("--allow-run-as-root")
    return command


def psnr(kdswap, a, b):
    """`kdswap compare a b`'s PSNR in dB (inf for equal images). When the comparison fails (a
    file missing or unreadable, no PSNR in its output) that is a failed check of its own, and
    the value is NaN, which passes no bound either way (>= 50 and < 30 are both false)."""
    r = subprocess.run([kdswap, "compare", a, b], capture_output=True, text=True)
    print("   ", (r.stdout + r.stderr).strip(), flush=True)
    m = re.search(r"PSNR (\S+) dB", r.stdout)
    if r.returncode != 0 or not m:
        check(False, f"kdswap compare {a} {b} gives a PSNR (exit {r.returncode})")
        return float("nan")
    return float(m.group(1))
