# Google Benchmark suites guarding the hot paths.
#
# bench_kernels: every kernel at the model's shapes, SIMD next to the scalar
# reference (see the comment at the top of bench_kernels.cc).
add_executable(bench_kernels bench_kernels.cc)
target_link_libraries(bench_kernels PRIVATE seamgen_kernels benchmark::benchmark seamgen_options)

if(SEAMGEN_BUILD_TESTS)
  # Fails unless dispatched SIMD dot / GEMV / gather-dot are >= 3x faster than
  # the scalar references timed in the same run (a ratio: robust to noise).
  add_test(NAME kernels_simd_speedup COMMAND bench_kernels --seamgen_speedup_check --min_ratio=3)
  set_tests_properties(kernels_simd_speedup PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
  # Fails if a decoder step of the embedded default model (positions 0 and
  # 200) takes more than 2.5x the time its bytes need at the read bandwidth
  # measured in the same run, if gemv_rows with 8 rows on bf16 weights of
  # the decoder's shapes runs below 70% of the f32 FMA peak measured in the
  # same run, or if best of 8 on a 50-vertex cylinder (whose samples mostly
  # agree and share rows) costs more than 3x one sequence (ratios: robust to
  # noise; see the top of bench_engine.cc).
  # Sized for the d128 model in models/default.sgw: a tiny model
  # (tests/data/golden/model.sgw) breaks them, its per-step overheads
  # dominating. About 2 s.
  add_test(NAME decode_speed_check COMMAND bench_engine --seamgen_decode_check)
  set_tests_properties(decode_speed_check PROPERTIES RUN_SERIAL TRUE TIMEOUT 60)
endif()

# bench_engine: decode step by position, encoder by vertex count, whole part
# (and --seamgen_decode_check, the test decode_speed_check above).
add_executable(bench_engine bench_engine.cc)
target_link_libraries(bench_engine PRIVATE seamgen_engine seamgen_kernels benchmark::benchmark seamgen_options)
target_compile_definitions(bench_engine PRIVATE SEAMGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# engine_runner: the engine side of bench/vs_pytorch.py (engine vs the PyTorch
# reference sampler on the same weights and meshes).
add_executable(engine_runner engine_runner.cc)
target_link_libraries(engine_runner PRIVATE seamgen_engine seamgen_kernels nlohmann_json::nlohmann_json seamgen_options)

# bench_atlas: build_atlas per part on the fixture meshes and the first
# validation parts of data/dataset (see the comment at the top of bench_atlas.cc).
add_executable(bench_atlas bench_atlas.cc)
target_link_libraries(bench_atlas PRIVATE seamgen_engine benchmark::benchmark nlohmann_json::nlohmann_json seamgen_options)
target_compile_definitions(bench_atlas PRIVATE SEAMGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
