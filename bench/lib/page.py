"""What every bench/ script that writes a table of BENCHMARKS.md shares:
the commit and machine a table was measured at, its header line, and the
writing of the table between its markers.

A table's markers are `<!-- NAME start -->` and `<!-- NAME end -->`,
NAME the script's (`bench/field shipped`, `bench/bvh`, ...); the text
between them is the script's alone, and everything outside is prose.
"""
import os
import pathlib
import platform
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent


def commit():
    """The checkout's commit (with `+` where a tracked file other than
    BENCHMARKS.md, which the tables are written into, has changes)."""
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                         stdout=subprocess.PIPE).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                            ":!BENCHMARKS.md"], cwd=ROOT, text=True,
                           stdout=subprocess.PIPE).stdout.strip()
    return rev + ("+" if dirty else "")


def command(script):
    """The command line as run, `script` its name from the root."""
    return " ".join([script] + sys.argv[1:])


def header(script, what=""):
    """The line that opens a table: machine, cores, date, commit, command."""
    line = (f"machine {platform.node()}, {os.cpu_count()} cores, {time.strftime('%Y-%m-%d %H:%M')} UTC, "
            f"commit {commit()}; command `{command(script)}`.")
    return f"{what}; {line}" if what else line[0].upper() + line[1:]


def put_table(md, marker):
    """`md` into BENCHMARKS.md between the `marker` start and end lines
    (at the end, with its markers, where it has none yet)."""
    bench = ROOT / "BENCHMARKS.md"
    text = bench.read_text()
    start, end = f"<!-- {marker} start -->", f"<!-- {marker} end -->"
    if start in text and end in text:
        i, j = text.index(start) + len(start), text.index(end)
        text = text[:i] + "\n" + md.rstrip("\n") + "\n" + text[j:]
    else:
        text += f"\n{start}\n{md.rstrip()}\n{end}\n"
    bench.write_text(text)


def cargo(*args):
    """`cargo ARGS` in the root; its stdout and stderr together."""
    r = subprocess.run(["cargo", *args], cwd=ROOT, text=True, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT)
    if r.returncode != 0:
        sys.exit(f"cargo {' '.join(args)} failed:\n{r.stdout[-4000:]}")
    return r.stdout


def pathcuts(*args):
    """Runs the release `pathcuts` with `args` (exits with its stderr on
    failure); its wall seconds and stdout."""
    t0 = time.time()
    r = subprocess.run([str(ROOT / "target" / "release" / "pathcuts"), *map(str, args)], text=True,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if r.returncode != 0:
        sys.exit(f"pathcuts {' '.join(map(str, args))} failed:\n{r.stderr}")
    return time.time() - t0, r.stdout
