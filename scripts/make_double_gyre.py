#!/usr/bin/python3
"""Writes the time-varying double gyre (Shadden, Lekien and Marsden 2005) as a 4D NIfTI-1 file
of float32: the flow speed |u| on [0,2]x[0,1] in x and y, extruded in z with the oscillation's
phase advancing along z, at STEPS time steps over one period. The gyres' separatrix sweeps
back and forth, which temporal enhancement picks out (scenes/double-gyre.json).

    scripts/make_double_gyre.py [OUT.nii] [--dims X,Y,Z] [--steps T]
"""
import argparse
import math
import struct

import numpy as np

A, EPS, OMEGA = 0.1, 0.25, 2.0 * math.pi / 10.0


def speed(x, y, t):
    # psi = A sin(pi f(x, t)) sin(pi y), f = eps sin(wt) x^2 + (1 - 2 eps sin(wt)) x
    a = EPS * np.sin(OMEGA * t)
    b = 1.0 - 2.0 * a
    f = a * x * x + b * x
    dfdx = 2.0 * a * x + b
    u = -math.pi * A * np.sin(math.pi * f) * np.cos(math.pi * y)
    v = math.pi * A * np.cos(math.pi * f) * np.sin(math.pi * y) * dfdx
    return np.sqrt(u * u + v * v)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", nargs="?", default="build/data/double-gyre.nii")
    p.add_argument("--dims", default="128,64,32")
    p.add_argument("--steps", type=int, default=20)
    args = p.parse_args()
    nx, ny, nz = (int(v) for v in args.dims.split(","))
    spacing = 2.0 / (nx - 1)
    x = np.arange(nx) * spacing
    y = np.arange(ny) * spacing
    z = np.arange(nz) * spacing
    X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
    period = 2.0 * math.pi / OMEGA
    data = np.empty((args.steps, nz, ny, nx), dtype="<f4")
    for s in range(args.steps):
        t = period * s / args.steps
        # Each z slice is the flow a little later in the period: the field varies in 3D.
        data[s] = speed(X, Y, t + 4.0 * Z).transpose(2, 1, 0)
    # NIfTI-1: 348-byte header, 4 bytes of extension flags, then the voxels (x fastest).
    h = bytearray(352)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 4, nx, ny, nz, args.steps, 1, 1, 1)
    struct.pack_into("<hh", h, 70, 16, 32)  # datatype float32, bitpix
    struct.pack_into("<8f", h, 76, 1.0, spacing, spacing, spacing, 1.0, 1.0, 1.0, 1.0)
    struct.pack_into("<f", h, 108, 352.0)  # vox_offset
    struct.pack_into("<ff", h, 112, 1.0, 0.0)  # scl_slope, scl_inter
    struct.pack_into("<B", h, 123, 2 | 8)  # mm, seconds
    struct.pack_into("<hh", h, 252, 0, 1)  # qform 0, sform 1
    for r, row in enumerate(([spacing, 0, 0, 0], [0, spacing, 0, 0], [0, 0, spacing, 0])):
        struct.pack_into("<4f", h, 280 + 16 * r, *row)
    h[344:348] = b"n+1\0"
    with open(args.out, "wb") as f:
        f.write(bytes(h))
        f.write(data.tobytes())
    print(f"make_double_gyre.py: wrote {args.out}: {nx}x{ny}x{nz}, {args.steps} steps")


if __name__ == "__main__":
    main()
