# Seams from UVs, chain tracing, ChainingSeams order and tokens.
seamgen_add_test(test_seams
  SOURCES test_seams.cc
  LIBS seamgen_test_meshes seamgen_engine)
target_include_directories(test_seams PRIVATE "${PROJECT_SOURCE_DIR}/tests/mesh")
