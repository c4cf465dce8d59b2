#!/usr/bin/env bash
# Creates the Python environment bench/.venv with Mitsuba 3 (from PyPI) for
# bench/mitsuba/render.py. The venv holds a .gitignore of its own ('*').
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
venv="$here/.venv"
python3 -m venv "$venv"
echo '*' > "$venv/.gitignore"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install --quiet mitsuba numpy
"$venv/bin/python" -c "import mitsuba as mi; mi.set_variant('scalar_rgb'); print('mitsuba', mi.__version__, 'scalar_rgb ok')"
