#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build and test subset.
# CI (.ci/run) runs it after the README test command; locally:
#   bash cmake/sanitize.sh                 # build-asan, all cores
#   JOBS=1 NICE=15 bash cmake/sanitize.sh  # on a busy machine
#
# Build: SEAMGEN_SANITIZE=ON (cmake/SeamgenCompileOptions.cmake) at -O1 -g
# without NDEBUG (asserts on, the tests' unoptimised time limits), no
# benches; only the targets the subset runs.
#
# Subset (ctest -R): the engine (test_engine: model parity, sessions,
# generation; test_divide: divide-and-conquer decoding), mesh loading and
# repair (test_mesh), seams and their order (test_seams), the robustness corpus (test_robustness), the weights
# reader (test_weights), the atlas (test_atlas) and the CLI error paths
# (test_cli). Excluded (ctest -E), and why:
#   - every Python-driven test (trainer_*, model_*, weights_python_*,
#     weights_cross_*, check_seams_*, dataset_fixture_*): need Python/torch,
#     and the sanitizers only see the C++ side anyway;
#   - test_default_model, test_cli_cut, test_metrics, test_kernels and the
#     "[large]" 50k-triangle capsule of test_divide: minutes under ASan on a
#     2-core machine (full-size model decoding, the atlas on many meshes,
#     SIMD kernel sweeps); the Release run of the README command covers them.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${SEAMGEN_ASAN_DIR:-build-asan}
jobs=${JOBS:-$(nproc)}
nice=()
[[ -n "${NICE:-}" ]] && nice=(nice -n "$NICE")
t0=$(date +%s)
"${nice[@]}" cmake -S . -B "$dir" -DSEAMGEN_SANITIZE=ON -DSEAMGEN_BUILD_BENCH=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" >/dev/null
targets=(seamgen test_engine test_divide test_mesh test_seams test_robustness test_weights test_atlas test_cli)
"${nice[@]}" cmake --build "$dir" -j"$jobs" --target "${targets[@]}"
t1=$(date +%s)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# test_engine replaces the global operator new/delete with malloc/free to
# count allocations (tests/model/test_engine.cc); ASan then reports objects
# its own operator new made as freed by free() (alloc-dealloc-mismatch), so
# that one check is off for test_engine only.
"${nice[@]}" ctest --test-dir "$dir" --output-on-failure -j"$jobs" \
  -R '^test_(divide|mesh|seams|robustness|weights|atlas|cli):' -E '50k-triangle'
ASAN_OPTIONS="$ASAN_OPTIONS:alloc_dealloc_mismatch=0" \
  "${nice[@]}" ctest --test-dir "$dir" --output-on-failure -j"$jobs" -R '^test_engine:'
t2=$(date +%s)
echo "sanitize.sh: build $((t1 - t0)) s, tests $((t2 - t1)) s"
