#!/usr/bin/env python3
"""Render a Mitsuba 3 scene (e.g. one written by `pathcuts export --mitsuba`)
with the scene's integrator (ptracer for exported scenes) and write a linear
RGB EXR.

    bench/.venv/bin/python bench/mitsuba/render.py SCENE.xml --spp N --out out.exr [--seconds S]

--spp overrides the sensor's sample count. With --seconds, passes of --spp
samples (each with its own seed) are averaged while the next pass is
expected to end within S seconds (at least one pass; kernel compilation
happens in an untimed warm-up pass).
The variant is llvm_ad_rgb when it loads (it needs LLVM; see
DRJIT_LIBLLVM_PATH), else scalar_rgb; --variant forces one.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

# bench/mitsuba/setup.sh records Debian's LLVM 19 here; Dr.Jit reads the
# variable when it loads (the child probe inherits it).
_LLVM = pathlib.Path(__file__).resolve().parent.parent / ".venv" / "llvm-path"
if "DRJIT_LIBLLVM_PATH" not in os.environ and _LLVM.exists():
    os.environ["DRJIT_LIBLLVM_PATH"] = _LLVM.read_text().strip()


def llvm_works():
    """True when llvm_ad_rgb can compile and run a kernel: tried in a child
    process, because an unsuitable LLVM (Dr.Jit needs a recent one, e.g.
    LLVM 19; see DRJIT_LIBLLVM_PATH) aborts the whole process."""
    probe = (
        "import mitsuba as mi; mi.set_variant('llvm_ad_rgb'); import drjit as dr;"
        "s = mi.load_dict(mi.cornell_box()); dr.eval(mi.render(s, spp=1))"
    )
    try:
        r = subprocess.run([sys.executable, "-c", probe], capture_output=True, timeout=300)
    except subprocess.TimeoutExpired:
        return False
    return r.returncode == 0


def pick_variant(mi, forced):
    if forced:
        mi.set_variant(forced)
        return forced
    v = "llvm_ad_rgb" if llvm_works() else "scalar_rgb"
    if v == "scalar_rgb":
        print("llvm_ad_rgb does not run here: using scalar_rgb", file=sys.stderr)
    mi.set_variant(v)
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--spp", type=int, default=None, help="samples per pixel per pass")
    ap.add_argument("--out", required=True, help="output .exr")
    ap.add_argument("--seconds", type=float, default=None, help="keep adding passes for this long")
    ap.add_argument("--variant", default=None)
    ap.add_argument("--json", action="store_true", help="print {variant, passes, spp, seconds}")
    a = ap.parse_args()

    import mitsuba as mi
    import numpy as np

    variant = pick_variant(mi, a.variant)
    mi.set_log_level(mi.LogLevel.Warn)  # no progress bar
    scene = mi.load_file(a.scene)
    if a.seconds is not None:
        # A warm-up pass compiles the kernels (llvm_ad_rgb) outside the
        # budget, so that the timed passes measure rendering only.
        np.array(mi.render(scene, spp=1, seed=2**31 - 1))
    t0 = time.time()
    acc = None
    passes = 0
    while True:
        t_pass = time.time()
        img = mi.render(scene, spp=a.spp or 0, seed=passes)
        arr = np.array(img, dtype=np.float64)
        acc = arr if acc is None else acc + arr
        passes += 1
        now = time.time()
        # Stop before a pass would run past the budget.
        if a.seconds is None or now - t0 + (now - t_pass) > a.seconds:
            break
    seconds = time.time() - t0
    mean = (acc / passes).astype(np.float32)
    mi.util.write_bitmap(a.out, mean[:, :, :3])
    spp = (a.spp or scene.sensors()[0].sampler().sample_count()) * passes
    if a.json:
        print(json.dumps({"variant": variant, "passes": passes, "spp": spp, "seconds": seconds}))
    else:
        print(f"{variant}: {passes} pass(es), {spp} spp total, {seconds:.1f} s -> {a.out}")


if __name__ == "__main__":
    main()
