#!/usr/bin/env bash
# `cmake --install` of an already-built tree into a temporary prefix, then, from
# the installed tree only: a small CMake project (tests/install/consumer) found
# with find_package(isusim) and linked to isusim::core, built and run; the
# installed command line; the installed Python package imported with PYTHONPATH.
#   bash tests/install/test_install.sh BUILD_DIR [PYTHON]   (PYTHON: test the Python package with it)
set -euo pipefail
build="$(realpath "$1")"
python="${2:-}"
here="$(cd "$(dirname "$0")" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"

cmake --install "$build" --prefix "$prefix" >"$tmp/install.log"
for f in lib/libisusim_core.so include/isusim/config/config.h include/isusim/quasistatic/cycle.h \
         lib/cmake/isusim/isusimConfig.cmake lib/cmake/isusim/isusimTargets.cmake bin/isusim \
         share/doc/isusim/LICENSE lib/isusim/isusim-fmu.so; do
  [ -e "$prefix/$f" ] || { echo "install: $f missing from the installed tree" >&2; exit 1; }
done

# The consumer sees only the prefix (and the system): not the source or build tree.
cmake -S "$here/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
      >"$tmp/configure.log" || { cat "$tmp/configure.log" >&2; exit 1; }
cmake --build "$tmp/consumer" >"$tmp/build.log" || { cat "$tmp/build.log" >&2; exit 1; }
src_root="$(cd "$here/../.." && pwd)"
if grep -q -- "$src_root/include" "$tmp/consumer/CMakeFiles/consumer.dir/flags.make"; then
  echo "install: the consumer was compiled against the source tree" >&2; exit 1
fi
libs="$(ldd "$tmp/consumer/consumer")"
grep -qF "$prefix/lib/libisusim_core.so" <<<"$libs" ||
  { echo "install: the consumer does not use the installed libisusim_core.so" >&2; echo "$libs" >&2; exit 1; }
"$tmp/consumer/consumer"

"$prefix/bin/isusim" cycle --no-samples --json -o "$tmp/out" >"$tmp/cycle.json"
# The installed command line packs the installed FMU binary (byte for byte), not the build tree's.
"$prefix/bin/isusim" fmu -o "$tmp/isu.fmu" --json >"$tmp/fmu.json"
(cd "$tmp" && unzip -q -o isu.fmu binaries/x86_64-linux/isusim.so) &&
  cmp -s "$tmp/binaries/x86_64-linux/isusim.so" "$prefix/lib/isusim/isusim-fmu.so" ||
  { echo "install: the installed isusim fmu did not pack lib/isusim/isusim-fmu.so" >&2; exit 1; }

if [ -n "$python" ]; then
  PYTHONPATH="$prefix/lib/python3/dist-packages" PREFIX="$prefix" "$python" -c '
import math, os, isusim
assert isusim.__file__.startswith(os.environ["PREFIX"]), isusim.__file__
e = isusim.cycle(samples=False).summary["energy_J"]
assert math.isfinite(e) and e > 0, e
print(f"python: {isusim.__file__}: E_D = {e:.6g} J")
'
  # The installed command line's --plot finds the installed package (no PYTHONPATH).
  if "$python" -c "import matplotlib" 2>/dev/null; then
    env -u PYTHONPATH -u ISUSIM_PYTHONPATH ISUSIM_PYTHON="$python" \
      "$prefix/bin/isusim" static --points 11 --plot -o "$tmp/plot" >"$tmp/plot.log" 2>&1 ||
      { cat "$tmp/plot.log" >&2; exit 1; }
    [ -s "$tmp/plot/static_characteristic.png" ] || { echo "install: --plot drew no figure" >&2; exit 1; }
    echo "plot: $(grep -c . "$tmp/plot.log") lines, $tmp/plot/static_characteristic.png"
  fi
fi
echo "install: ok ($prefix)"
