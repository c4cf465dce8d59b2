#!/usr/bin/env python3
"""The bias of a render against a Mitsuba reference, as BENCHMARKS.md
reports it for the pool seen from above:

    bench/.venv/bin/python bench/mitsuba/bias.py render.exr reference.exr

over the lit pixels (reference above 1e-3, channel mean), over those short
of the brightest 0.5% (the light's own reflections), with a standard error
from the spread of the per-block bias over 8 x 8 blocks, and over the
darkest third. The third is selected on the 7 x 7 box mean of both images:
selected on a noisy reference alone, its darkest pixels are those whose
noise fell low, and the bias there reads high (regression to the mean).
"""
import sys

import mitsuba as mi
import numpy as np


def blur(x, r=3):
    p = np.pad(x, r, mode="edge")
    out = np.zeros_like(x)
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            out += p[r + dy:r + dy + x.shape[0], r + dx:r + dx + x.shape[1]]
    return out / (2 * r + 1) ** 2


def biases(a, b):
    """The biases (%) of the channel-mean image `a` against `b`: over the
    lit pixels, without the brightest 0.5% (and its standard error), and
    over the darkest third."""
    lit = b > 1e-3

    def bias(mask):
        return 100 * (a[mask].sum() / b[mask].sum() - 1)

    unlit_highlights = lit & (b < np.quantile(b[lit], 0.995))
    h, w = a.shape
    n = 8
    blocks = []
    for i in range(n):
        for j in range(n):
            m = np.zeros_like(lit)
            m[i * h // n:(i + 1) * h // n, j * w // n:(j + 1) * w // n] = True
            m &= unlit_highlights
            if m.sum() > 20:
                blocks.append(bias(m))
    se = np.std(blocks) / np.sqrt(len(blocks))
    sel = (blur(a) + blur(b)) / 2
    dark = lit & (sel < np.quantile(sel[lit], 1 / 3))
    return {"lit": bias(lit), "unlit_highlights": bias(unlit_highlights), "se": se,
            "darkest_third": bias(dark)}


def main():
    mi.set_variant("scalar_rgb")
    a = np.array(mi.Bitmap(sys.argv[1]))[:, :, :3].mean(2)
    b = np.array(mi.Bitmap(sys.argv[2]))[:, :, :3].mean(2)
    r = biases(a, b)
    print(f"bias over the lit pixels {r['lit']:+.2f}%")
    print(f"without the brightest 0.5% {r['unlit_highlights']:+.2f}% (SE {r['se']:.2f}%)")
    print(f"darkest third {r['darkest_third']:+.2f}%")


if __name__ == "__main__":
    main()
