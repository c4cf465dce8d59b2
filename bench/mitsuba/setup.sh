#!/usr/bin/env bash
# Creates the Python environment bench/.venv with Mitsuba 3 (from PyPI) for
# bench/mitsuba/render.py, and installs Debian's libllvm19 where it can, so
# that the faster llvm_ad_rgb variant runs (Dr.Jit needs a recent LLVM; the
# system's LLVM 15 aborts it). The venv holds a .gitignore of its own ('*').
# render.py reads the LLVM path from bench/.venv/llvm-path.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  echo '*' > "$venv/.gitignore"
  "$venv/bin/pip" install --quiet --upgrade pip
fi
"$venv/bin/pip" install --quiet mitsuba numpy matplotlib
llvm=$(ls /usr/lib/x86_64-linux-gnu/libLLVM.so.19* /usr/lib/llvm-19/lib/libLLVM.so.19* 2>/dev/null | head -1 || true)
if [ -z "$llvm" ] && command -v apt-get > /dev/null && [ "$(id -u)" = 0 ]; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libllvm19 > /dev/null 2>&1 || true
  llvm=$(ls /usr/lib/x86_64-linux-gnu/libLLVM.so.19* /usr/lib/llvm-19/lib/libLLVM.so.19* 2>/dev/null | head -1 || true)
fi
if [ -n "$llvm" ]; then
  echo "$llvm" > "$venv/llvm-path"
  echo "LLVM 19: $llvm"
else
  rm -f "$venv/llvm-path"
  echo "no LLVM 19: Mitsuba will use scalar_rgb"
fi
"$venv/bin/python" -c "import mitsuba as mi; mi.set_variant('scalar_rgb'); print('mitsuba', mi.__version__, 'scalar_rgb ok')"
