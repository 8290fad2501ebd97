#!/usr/bin/env bash
# Installs the Debian packages seamgen needs to build, test and train.
# Idempotent: packages already present are skipped, and `apt-get update`
# runs only when something is missing (and at most once).
#
#   bash cmake/install_deps.sh           build, test and train dependencies
#   bash cmake/install_deps.sh --tests   the same plus what only the test
#                                        suite needs (Blender, for the add-on)
set -euo pipefail

WITH_TESTS=0
for arg in "$@"; do
  case "$arg" in
    --tests) WITH_TESTS=1 ;;
    *) echo "usage: bash cmake/install_deps.sh [--tests]" >&2; exit 2 ;;
  esac
done

PKGS=(
  build-essential cmake pkg-config git
  libeigen3-dev libopenmesh-dev libhwy-dev libtbb-dev nlohmann-json3-dev
  catch2 libbenchmark-dev libcli11-dev libstb-dev
)
# glTF 2.0 in and out (engine/src/io/gltf_io.cc compiles its implementation).
PKGS+=(libtinygltf-dev)
# Man pages: help2man writes them from `seamgen --help` at build time
# (apps/CMakeLists.txt; without it the build leaves them out).
PKGS+=(help2man)
# Trainer side and its tests: PyTorch, numpy, scipy from Debian; OpenBLAS so
# torch does not fall back to the slow reference BLAS.
PKGS+=(python3-torch python3-numpy python3-scipy libopenblas0-pthread)
# --tests: Blender (3.4 in Debian 12) runs the Blender add-on's test
# (tests/blender, apps/blender/seamgen_unwrap); without it CMake leaves that
# test out. Not needed to build or run seamgen itself.
if ((WITH_TESTS)); then
  PKGS+=(blender)
fi

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "seamgen: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
