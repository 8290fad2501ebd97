# The single-binary CLI `seamgen`.
add_executable(seamgen
  seamgen.cc
  cmd_seams.cc
  cmd_info.cc
  cmd_dataset.cc
  cmd_cut.cc
  cmd_batch.cc
  cmd_eval.cc
  output.cc
)
# The public API (seamgen.h, seamgen_io.h) is linked in statically: the
# binary stands alone, with the default model embedded.
target_link_libraries(seamgen PRIVATE seamgen_api_objects seamgen_engine seamgen_weights seamgen_options CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
# The binary lands at the top of the build tree: build/seamgen.
set_target_properties(seamgen PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
