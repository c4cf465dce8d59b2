#!/usr/bin/env python3
"""How pathcuts' render time grows with the work ("linear in work"):
against the image size (pixels) on the shipped slab, and against the
triangle count (the slab generated at about 1k, 4k, 16k and 64k triangles)
at a fixed image size. Prints Markdown tables and, when bench/.venv has
matplotlib (bench/mitsuba/setup.sh), plots both to bench/out/scaling.png.

    python3 bench/scaling.py [--size 128] [--spp 1] [--tuples photons]

Each render is the default render (direct light and the scene's chains,
camera specular depth 8) with --stats; the time is the render's own (BVH
and photon tuples included), and the table splits off the setup.
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
PATHCUTS = ROOT / "target" / "release" / "pathcuts"
VENV_PY = ROOT / "bench" / ".venv" / "bin" / "python"


def render(scene, size, spp, tuples, out):
    stats = out / "stats.json"
    subprocess.run([PATHCUTS, "render", scene, "--size", f"{size}x{size}", "--spp", str(spp),
                    "--tuples", tuples, "--stats", stats, "--exr", out / "img.exr"],
                   check=True, cwd=ROOT, stderr=subprocess.DEVNULL)
    return json.loads(stats.read_text())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--spp", type=int, default=1)
    ap.add_argument("--tuples", default="photons")
    a = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "-q"], check=True, cwd=ROOT)
    res = {"pixels": [], "triangles": []}
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp)
        for size in (64, 128, 256, 512):
            s = render("scenes/slab.toml", size, a.spp, a.tuples, out)
            res["pixels"].append({"pixels": size * size, "seconds": s["seconds"],
                                  "setup": s["setup_seconds"]})
        # About 1k, 4k, 16k and 64k triangles (2 r^2 on the top plus the sides).
        for r in (21, 43, 88, 177):
            d = out / f"slab{r}"
            g = subprocess.run([PATHCUTS, "generate", "slab", "--resolution", str(r), "--out", d],
                               check=True, cwd=ROOT, capture_output=True, text=True)
            tris = int(g.stderr.rsplit("(", 1)[1].split()[0])  # "wrote ... (N triangles)"
            s = render(d / "slab.toml", a.size, a.spp, a.tuples, out)
            res["triangles"].append({"resolution": r, "triangles": tris, "seconds": s["seconds"],
                                     "setup": s["setup_seconds"],
                                     "tuples": s["tuples_admitted"], "accepted": s["accepted"]})
    print(f"`python3 bench/scaling.py --size {a.size} --spp {a.spp} --tuples {a.tuples}`\n")
    print("| slab pixels | seconds | setup s | us / pixel (after setup) |\n|---|---|---|---|")
    for p in res["pixels"]:
        print(f"| {p['pixels']:,} | {p['seconds']:.2f} | {p['setup']:.2f} | "
              f"{1e6 * (p['seconds'] - p['setup']) / p['pixels']:.1f} |")
    print(f"\n| slab triangles ({a.size}x{a.size}) | seconds | setup s | per-pixel s | tuples | accepted |\n|---|---|---|---|---|---|")
    for t in res["triangles"]:
        print(f"| {t['triangles']:,} | {t['seconds']:.2f} | {t['setup']:.2f} | "
              f"{t['seconds'] - t['setup']:.2f} | {t['tuples']:,} | {t['accepted']:,} |")
    (ROOT / "bench" / "out").mkdir(exist_ok=True)
    data = ROOT / "bench" / "out" / "scaling.json"
    data.write_text(json.dumps(res))
    if VENV_PY.exists():
        script = r'''
import json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
r = json.load(open(sys.argv[1]))
fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6))
x = [p["pixels"] for p in r["pixels"]]; y = [p["seconds"] - p["setup"] for p in r["pixels"]]
a.loglog(x, y, "o-", label="slab, per-pixel work"); a.loglog(x, [y[0] * v / x[0] for v in x], "k:", label="linear")
a.set_xlabel("pixels"); a.set_ylabel("seconds (after setup)"); a.legend(); a.grid(True, which="both", alpha=.3)
x = [t["triangles"] for t in r["triangles"]]; y = [t["seconds"] for t in r["triangles"]]
b.loglog(x, y, "o-", label="slab, whole render"); b.loglog(x, [y[0] * v / x[0] for v in x], "k:", label="linear")
b.set_xlabel("triangles"); b.set_ylabel("seconds"); b.legend(); b.grid(True, which="both", alpha=.3)
fig.tight_layout(); fig.savefig(sys.argv[2], dpi=110)
'''
        subprocess.run([VENV_PY, "-c", script, data, ROOT / "bench" / "out" / "scaling.png"], check=True)
        print("\nplot: bench/out/scaling.png", file=sys.stderr)


if __name__ == "__main__":
    main()
