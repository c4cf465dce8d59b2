"""Mitsuba 3's own lookups of bitmap and checkerboard textures, for
tests/mitsuba_textures.rs: each texture (as the XML that both read) is
evaluated by Mitsuba at seeded UVs, and the values written to
tests/mitsuba_refs/textures/textures.json beside the images it made.

    bench/.venv/bin/python bench/mitsuba/textures.py
"""
import json
import os

import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")
here = os.path.dirname(os.path.abspath(__file__))
out = os.path.join(here, "..", "..", "tests", "mitsuba_refs", "textures")
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(20261223)

# A 5x3 8-bit image (sRGB-encoded unless raw) and a 4x2 linear EXR.
png = rng.integers(0, 256, size=(3, 5, 3), dtype=np.uint8)
mi.Bitmap(png, pixel_format=mi.Bitmap.PixelFormat.RGB).write(os.path.join(out, "t.png"))
exr = rng.uniform(0.0, 1.0, size=(2, 4, 3)).astype(np.float32)
mi.Bitmap(exr, pixel_format=mi.Bitmap.PixelFormat.RGB).write(os.path.join(out, "t.exr"))


def bitmap(file, filter_type, wrap, raw, to_uv=""):
    return (
        f'<texture type="bitmap" name="reflectance"><string name="filename" value="{file}"/>'
        f'<string name="filter_type" value="{filter_type}"/><string name="wrap_mode" value="{wrap}"/>'
        f'<boolean name="raw" value="{str(raw).lower()}"/>{to_uv}</texture>'
    )


cases = [
    bitmap("t.png", "bilinear", "repeat", False),
    bitmap("t.png", "nearest", "clamp", True),
    bitmap("t.png", "bilinear", "mirror", False,
           '<transform name="to_uv"><scale x="2" y="3"/><translate x="0.1" y="0.2"/></transform>'),
    bitmap("t.png", "bilinear", "clamp", False,
           '<transform name="to_uv"><matrix value="0.5 1.5 0 0.25 -1 0.75 0 0.5 0 0 1 0 0 0 0 1"/></transform>'),
    bitmap("t.exr", "bilinear", "repeat", False),
    bitmap("t.exr", "nearest", "mirror", False),
    '<texture type="checkerboard" name="reflectance"><rgb name="color0" value="0.9, 0.1, 0.3"/>'
    '<rgb name="color1" value="0.05, 0.6, 0.2"/><transform name="to_uv"><scale x="4" y="3"/></transform></texture>',
]
uv = rng.uniform(-1.5, 2.5, size=(48, 2))
records = []
cwd = os.getcwd()
os.chdir(out)
for xml in cases:
    tex = mi.load_string(xml.replace("<texture ", '<texture version="3.0.0" ', 1))
    si = mi.SurfaceInteraction3f()
    vals = []
    for u, v in uv:
        si.uv = mi.Point2f(float(u), float(v))
        vals.append([float(x) for x in tex.eval(si)])
    records.append({"xml": xml, "uv": uv.tolist(), "rgb": vals})
os.chdir(cwd)
with open(os.path.join(out, "textures.json"), "w") as f:
    json.dump({"mitsuba": mi.__version__, "cases": records}, f, indent=0)
print("wrote", len(records), "cases to", out)

# Where Mitsuba's shapes put their UVs: seeded rays at each shape, with the
# UV of the hit. An OBJ with vt (flipped as read) and a PLY with u, v.
with open(os.path.join(out, "uv.obj"), "w") as f:
    f.write("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
            "vt 0.1 0.2\nvt 0.9 0.1\nvt 0.8 0.7\nvt 0.2 0.95\n"
            "f 1/1 2/2 3/3 4/4\n")
with open(os.path.join(out, "uv.ply"), "w") as f:
    f.write("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nproperty float u\nproperty float v\nelement face 2\n"
            "property list uchar int vertex_indices\nend_header\n"
            "-1 -1 0 0.1 0.2\n1 -1 0 0.9 0.1\n1 1 0 0.8 0.7\n-1 1 0 0.2 0.95\n3 0 1 2\n3 0 2 3\n")
shapes = [
    '<shape type="rectangle"/>',
    '<shape type="cube"/>',
    '<shape type="disk"/>',
    '<shape type="sphere"/>',
    '<shape type="obj"><string name="filename" value="uv.obj"/></shape>',
    '<shape type="ply"><string name="filename" value="uv.ply"/></shape>',
]
probes = []
os.chdir(out)
for xml in shapes:
    scene = mi.load_string(f'<scene version="3.0.0">{xml}</scene>')
    rays = []
    while len(rays) < 40:
        o = rng.normal(size=3)
        o = 4.0 * o / np.linalg.norm(o)
        if "cube" not in xml and "sphere" not in xml:
            o[2] = abs(o[2]) + 1.0
        t = rng.uniform(-0.9, 0.9, size=3)
        if "cube" not in xml and "sphere" not in xml:
            t[2] = 0.0
        d = (t - o) / np.linalg.norm(t - o)
        si = scene.ray_intersect(mi.Ray3f(mi.Point3f(*o), mi.Vector3f(*d)))
        if not si.is_valid():
            continue
        rays.append({"o": o.tolist(), "d": d.tolist(), "uv": [float(x) for x in si.uv]})
    probes.append({"xml": xml, "rays": rays})
os.chdir(cwd)
with open(os.path.join(out, "shapes.json"), "w") as f:
    json.dump({"mitsuba": mi.__version__, "shapes": probes}, f, indent=0)
print("wrote", len(probes), "shapes")
