#!/usr/bin/env bash
# `cmake --install BUILD --prefix P` into a user prefix (as ~/.local), then
# the Python package imported with P as the user base (PYTHONUSERBASE: what
# python3 adds for ~/.local, no PYTHONPATH), cutting a tetrahedron through
# the installed libseamgen, and the installed binary run.
#   bash user_prefix_test.sh BUILD_DIR
set -euo pipefail
build=$1
tmp=$(mktemp -d "${TMPDIR:-/tmp}/seamgen-prefix.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/local" >"$tmp/install.log"
"$tmp/local/bin/seamgen" --version
cd "$tmp"  # not the source tree: the package must come from the prefix
PYTHONUSERBASE="$tmp/local" PYTHONNOUSERSITE= /usr/bin/python3 - "$tmp/local" <<'PY'
import sys
import numpy as np
import seamgen
prefix = sys.argv[1]
assert seamgen.__file__.startswith(prefix), seamgen.__file__
r = seamgen.cut(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float),
                np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]))
assert r.metrics["valid"], r.metrics
print("seamgen from", seamgen.__file__, "- a valid cut")
PY
