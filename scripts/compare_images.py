#!/usr/bin/python3
"""Side-by-side check of two renderings of one scene (scripts/bench_vs_peers.sh: kdswap's first
frame against a peer's). Writes A | B | 4x|A - B| into one PNG and prints one line: the mean
RGB of each (brightness), the bounding box of what differs from the background in each (the
head's size and place: same view?), the mean absolute difference and the share of pixels that
differ by more than 8/255 in some channel.

    /usr/bin/python3 scripts/compare_images.py A.png B.png [--out A-vs-B.png] [--label NAME]
"""
import argparse, sys

import numpy as np
from PIL import Image

ap = argparse.ArgumentParser()
ap.add_argument("a")
ap.add_argument("b")
ap.add_argument("--out", default=None, help="the side-by-side PNG (default: none)")
ap.add_argument("--label", default="", help="printed first on the line")
args = ap.parse_args()


def load(path):
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.float64) / 255.0


a, b = load(args.a), load(args.b)
if a.shape != b.shape:
    sys.exit(f"compare_images.py: {args.a} is {a.shape[1]}x{a.shape[0]}, "
             f"{args.b} is {b.shape[1]}x{b.shape[0]}: expected the same size")


def footprint(img):
    # The background is the corner pixel's colour; a pixel is covered where it departs by more
    # than 4/255 in some channel.
    covered = np.abs(img - img[0, 0]).max(axis=2) > 4.0 / 255.0
    ys, xs = np.nonzero(covered)
    if len(xs) == 0:
        return "empty"
    return f"x {xs.min()}-{xs.max()} y {ys.min()}-{ys.max()}"


diff = np.abs(a - b)
mse = float((diff ** 2).mean())
psnr = 10.0 * np.log10(1.0 / mse) if mse > 0.0 else float("inf")
mean = lambda img: ",".join(f"{v:.3f}" for v in img.reshape(-1, 3).mean(axis=0))  # noqa: E731
print(f"{args.label}{' ' if args.label else ''}mean RGB {mean(a)} vs {mean(b)}; "
      f"covered {footprint(a)} vs {footprint(b)}; mean |diff| {diff.mean():.4f}, "
      f"{100.0 * (diff.max(axis=2) > 8.0 / 255.0).mean():.1f} % of pixels differ > 8/255, "
      f"PSNR {psnr:.1f} dB")
if args.out:
    side = np.concatenate([a, b, np.clip(4.0 * diff, 0.0, 1.0)], axis=1)
    Image.fromarray((side * 255.0 + 0.5).astype(np.uint8)).save(args.out)
