# Bad inputs with expected outcomes: every file the tests write (and every
# regression input under corpus/, found by the fuzz targets in tests/fuzz/)
# either loads and builds with its repairs counted or fails with one clear
# seamgen::Error; nothing crashes, hangs or throws anything else.
seamgen_add_test(test_robustness SOURCES test_robustness.cc
  LIBS seamgen_engine seamgen_weights)
target_compile_definitions(test_robustness PRIVATE
  SEAMGEN_ROBUSTNESS_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
add_dependencies(test_robustness seamgen)

# glTF external URIs confined to the asset's folder (gltf_io.cc).
seamgen_add_test(test_gltf_uris SOURCES test_gltf_uris.cc
  LIBS seamgen_engine nlohmann_json::nlohmann_json)

# Outputs never destroy inputs (apps/output.cc check_outputs, write_output;
# batch output names): runs the seamgen binary.
seamgen_add_test(test_outputs SOURCES test_outputs.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_outputs seamgen)

# No silent misreads (io/mesh_io.cc checks, JSON with non-UTF-8 names).
seamgen_add_test(test_misreads SOURCES test_misreads.cc LIBS seamgen_engine nlohmann_json::nlohmann_json)
add_dependencies(test_misreads seamgen)

# Limits on nesting, zero-filled accessors, material and weights files, and
# concurrent batches.
seamgen_add_test(test_limits SOURCES test_limits.cc LIBS seamgen_engine nlohmann_json::nlohmann_json)
add_dependencies(test_limits seamgen)
