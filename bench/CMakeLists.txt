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
endif()

# bench_engine: decode step by position, encoder by vertex count, whole part.
add_executable(bench_engine bench_engine.cc)
target_link_libraries(bench_engine PRIVATE seamgen_engine seamgen_kernels benchmark::benchmark seamgen_options)

# engine_runner: the engine side of bench/vs_pytorch.py (engine vs the PyTorch
# reference sampler on the same weights and meshes).
add_executable(engine_runner engine_runner.cc)
target_link_libraries(engine_runner PRIVATE seamgen_engine seamgen_kernels nlohmann_json::nlohmann_json seamgen_options)

# bench_atlas: build_atlas per part on the fixture meshes and the first
# validation parts of data/dataset (see the comment at the top of bench_atlas.cc).
add_executable(bench_atlas bench_atlas.cc)
target_link_libraries(bench_atlas PRIVATE seamgen_engine benchmark::benchmark nlohmann_json::nlohmann_json seamgen_options)
target_compile_definitions(bench_atlas PRIVATE SEAMGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
