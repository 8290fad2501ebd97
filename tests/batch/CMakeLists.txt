# `seamgen batch` end to end (runs the seamgen binary on meshes the test writes).
seamgen_add_test(test_batch SOURCES test_batch.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_batch seamgen)
