#!/usr/bin/env python3
"""Makes the Mitsuba 3 reference of an environment-lit scene that
tests/mitsuba_references.rs compares the default render against
(tests/mitsuba_refs/env/): a diffuse floor and box under a 64 x 32
latitude-longitude map (a sky gradient varying in azimuth, and a sun of a
few texels), rotated and scaled; 64 x 48 pixels, Mitsuba's `path`
integrator (max_depth 8), as the mean of two halves with its noise.

    bench/.venv/bin/python bench/mitsuba/environment.py [--seconds S]

It checks the envmap's conventions: its coordinates, where its texels
sit, its rotation and scale, and the direct and indirect light under it.
"""
import argparse
import pathlib
import subprocess
import sys

import mitsuba as mi
import numpy as np

SCENE = """<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="8"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="50"/>
    <transform name="to_world"><lookat origin="2.5, 1.6, 3" target="0, 0.4, 0" up="0, 1, 0"/></transform>
    <sampler type="independent"><integer name="sample_count" value="64"/></sampler>
    <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/><rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
  </shape>
  <shape type="cube">
    <transform name="to_world"><scale value="0.4"/><rotate y="1" angle="25"/><translate y="0.4"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.5, 0.3"/></bsdf>
  </shape>
  <emitter type="envmap">
    <string name="filename" value="sky.exr"/>
    <float name="scale" value="0.8"/>
    <transform name="to_world"><rotate y="1" angle="70"/></transform>
  </emitter>
</scene>
"""


def sky(w=64, h=32):
    img = np.zeros((h, w, 3), np.float32)
    for y in range(h):
        t = (y + 0.5) / h
        for x in range(w):
            base = np.array([0.3 + 0.5 * (1 - t), 0.4 + 0.4 * (1 - t), 0.9 * (1 - t) + 0.1])
            img[y, x] = base * (1 + 0.5 * np.sin(2 * np.pi * (x + 0.5) / w))
            d = (x - 20) ** 2 + (y - 8) ** 2
            if d <= 2:
                img[y, x] += np.array([300, 280, 250]) * (1 if d == 0 else 0.4)
    return img


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=60)
    args = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parents[2]
    out = root / "tests" / "mitsuba_refs" / "env"
    out.mkdir(parents=True, exist_ok=True)
    mi.set_variant("scalar_rgb")
    mi.Bitmap(sky()).write(str(out / "sky.exr"))
    (out / "scene.xml").write_text(SCENE)
    here = pathlib.Path(__file__).resolve().parent
    subprocess.run([sys.executable, str(here / "references.py"), str(out / "scene.xml"),
                    "--seconds", str(args.seconds), "--out", str(out / "reference.exr"),
                    "--json", str(out / "reference.json")], check=True, cwd=here)


if __name__ == "__main__":
    main()
