seamgen_add_test(test_atlas
  SOURCES test_atlas.cc
  LIBS seamgen_engine seamgen_test_meshes nlohmann_json::nlohmann_json Eigen3::Eigen)
target_include_directories(test_atlas PRIVATE "${PROJECT_SOURCE_DIR}/tests/mesh")
