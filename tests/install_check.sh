#!/usr/bin/env bash
# The installed program: `cmake --install` of the build tree BUILD into a fresh prefix; the
# installed qsphere must find its data under the prefix (not the source tree), run a scene from
# there, and the installed Python module must import. Usage: install_check.sh BUILD PYTHON
set -euo pipefail
build="$1" python="$2"
prefix="$(mktemp -d)"
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
data="$prefix/share/qsphere/data"
env -u QSPHERE_DATA "$prefix/bin/qsphere" --help | grep -qF "Data (scenes, particles, the paper's tables): $data" ||
  { echo "installed qsphere does not report $data" >&2; env -u QSPHERE_DATA "$prefix/bin/qsphere" --help | tail -3 >&2; exit 1; }
env -u QSPHERE_DATA "$prefix/bin/qsphere" --quiet impact "$data/scenes/paper.toml" --count 50 -o "$prefix/run" 2>/dev/null
test -s "$prefix/run/summary.json"
if [ -n "$python" ]; then
  PYTHONPATH="$prefix/lib/python3/dist-packages" "$python" -c 'import qsphere, sys; sys.exit(0 if qsphere.Particle else 1)'
fi
echo "installed into $prefix: program, data and module work"
