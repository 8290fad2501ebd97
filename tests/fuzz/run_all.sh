#!/usr/bin/env bash
# Runs every fuzz target for a fixed budget, one at a time, niced.
#   tests/fuzz/run_all.sh [SECONDS_PER_TARGET] [TARGETS...]   (default 300, all)
# Crashes, timeouts and OOMs land in build-fuzz/artifacts/<target>/; the
# growing corpus in build-fuzz/corpus/<target>/; logs in build-fuzz/logs/.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
b="$root/build-fuzz"
secs="${1:-300}"; shift || true
targets=("$@")
(( ${#targets[@]} )) || targets=(fuzz_load_obj fuzz_load_ply fuzz_load_off fuzz_load_stl fuzz_load_gltf fuzz_weights)
python3 "$here/make_seeds.py" "$b/seeds"
mkdir -p "$b/logs"
for t in "${targets[@]}"; do
  case "$t" in fuzz_load_*) seed="$b/seeds/${t#fuzz_load_}" ;; *) seed="$b/seeds/weights" ;; esac
  mkdir -p "$b/corpus/$t" "$b/artifacts/$t"
  echo "== $t for ${secs}s"
  (cd "$b" && nice -n 10 "./$t" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
      -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
      -artifact_prefix="$b/artifacts/$t/" "$b/corpus/$t" "$seed" >"$b/logs/$t.log" 2>&1)
  grep -E "^#[0-9]+: cov|DONE|crash|timeout|oom" "$b/logs/$t.log" | tail -3
  ls "$b/artifacts/$t"
  rm -rf "${TMPDIR:-/tmp}"/seamgen-fuzz-*.d  # fuzz_load_gltf's asset folders
done
