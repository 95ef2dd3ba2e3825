#!/usr/bin/env bash
# Installs what isusim needs from Debian's packages. Idempotent: skips apt-get
# when every package is already installed.
#   bash scripts/setup.sh          the C++ core, the command line, the Python package
#   bash scripts/setup.sh --web    also the browser explorer (scripts/web.sh): emscripten,
#                                  chromium (its test), node and npm
set -euo pipefail

packages=(
  g++ cmake make pkg-config
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libboost-dev libboost-math-dev libeigen3-dev libceres-dev libnlopt-cxx-dev libsundials-dev
  libgtest-dev libgmock-dev libbenchmark-dev librapidcheck-dev
  pybind11-dev python3-dev python3-numpy python3-matplotlib python3-pytest python3-pandas
  python3-scipy
  python3-distributed
  clang-14 libclang-rt-14-dev
  unzip libxml2-utils  # the FMU test: unpack the archive, validate modelDescription.xml against the FMI schema
)
if [ "${1:-}" = "--web" ]; then
  packages+=(emscripten node-acorn chromium)
  # node and npm: Debian's, unless a node is already installed (e.g. from another source).
  command -v node >/dev/null || packages+=(nodejs)
  command -v npm >/dev/null || packages+=(npm)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
