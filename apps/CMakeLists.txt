# The single-binary CLI `seamgen`, on the public API alone (seamgen/seamgen.h,
# seamgen/seamgen_io.h; the test cli_public_headers_only checks its sources).
add_executable(seamgen
  seamgen.cc
  cmd_seams.cc
  cmd_info.cc
  cmd_cut.cc
  cmd_batch.cc
  cmd_eval.cc
  output.cc
)
# The public API is linked in statically: the binary stands alone, with the
# default model embedded.
target_link_libraries(seamgen PRIVATE seamgen_api_objects seamgen_options CLI11::CLI11 nlohmann_json::nlohmann_json)
# The binary lands at the top of the build tree: build/seamgen.
set_target_properties(seamgen PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")

# `seamgen-dataset`: the training-data builder (run by
# trainer/data/build_dataset.py), a developer tool on the engine's internals.
add_executable(seamgen-dataset seamgen_dataset.cc)
target_link_libraries(seamgen-dataset PRIVATE seamgen_engine seamgen_options CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
# Next to seamgen: build/seamgen-dataset.
set_target_properties(seamgen-dataset PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
