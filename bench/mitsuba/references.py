#!/usr/bin/env python3
"""Render a Mitsuba 3 reference as two independent halves (even and odd
pass seeds), each for --seconds, and write their mean as a linear EXR with
a JSON record of its noise:

    bench/.venv/bin/python bench/mitsuba/references.py SCENE.xml --seconds S --spp N --out ref.exr --json ref.json

The noise is the expected relMSE of the mean against the truth, in the
measure of `pathcuts compare` (per pixel and channel (a - b)^2 / (b^2 +
0.01), averaged): a quarter of the halves' relMSE against each other
(their difference has twice the variance of either, the mean half of it),
with the standard error of that estimate from the spread of its terms.
"""
import argparse
import json
import time

import render as base  # bench/mitsuba/render.py: LLVM path and variant choice


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--spp", type=int, default=256, help="samples per pixel per pass")
    ap.add_argument("--seconds", type=float, required=True, help="time per half")
    ap.add_argument("--out", required=True)
    ap.add_argument("--json", required=True)
    a = ap.parse_args()

    import mitsuba as mi
    import numpy as np

    variant = base.pick_variant(mi, None)
    mi.set_log_level(mi.LogLevel.Warn)
    scene = mi.load_file(a.scene)
    np.array(mi.render(scene, spp=1, seed=2**31 - 1))  # compile outside the clock
    halves = []
    for parity in (0, 1):
        t0 = time.time()
        acc, passes = None, 0
        while True:
            t_pass = time.time()
            img = np.array(mi.render(scene, spp=a.spp, seed=2 * passes + parity), dtype=np.float64)[:, :, :3]
            acc = img if acc is None else acc + img
            passes += 1
            now = time.time()
            if now - t0 + (now - t_pass) > a.seconds:
                break
        halves.append((acc / passes, passes))
    (ha, pa), (hb, pb) = halves
    terms = (ha - hb) ** 2 / (hb * hb + 0.01)
    n = terms.size
    noise = 0.25 * terms.mean()
    noise_error = 0.25 * terms.std(ddof=1) / np.sqrt(n)
    mean = (ha * pa + hb * pb) / (pa + pb)
    mi.util.write_bitmap(a.out, mean.astype(np.float32))
    record = {
        "variant": variant,
        "mitsuba": mi.__version__,
        "spp": a.spp * (pa + pb),
        "seconds_per_half": a.seconds,
        "noise": noise,
        "noise_error": noise_error,
    }
    with open(a.json, "w") as f:
        json.dump(record, f, indent=2)
        f.write("\n")
    print(json.dumps(record))


if __name__ == "__main__":
    main()
