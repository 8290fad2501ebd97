# glTF 2.0 in and out (engine/src/io/gltf_io.h) on files the tests
# write by hand (gltf_fixture.h), read back by an independent reader.
seamgen_add_test(test_gltf SOURCES test_gltf.cc LIBS seamgen_engine nlohmann_json::nlohmann_json)
# `seamgen cut` / `seamgen eval` on glTF end to end (runs the seamgen binary).
seamgen_add_test(test_gltf_cli SOURCES test_gltf_cli.cc LIBS seamgen_engine nlohmann_json::nlohmann_json)
add_dependencies(test_gltf_cli seamgen)
