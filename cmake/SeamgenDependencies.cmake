# All dependencies come from Debian's packages (cmake/install_deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)      # tests only (an independent half-edge check)
find_package(hwy REQUIRED)
find_package(TBB REQUIRED)          # seamgen-dataset only (the engine uses std::thread)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Stb REQUIRED)            # cmake/FindStb.cmake (Debian ships no config)
# Debian's libtinygltf-dev: only its header is used; engine/src/io/gltf_io.cc
# compiles the implementation itself (TINYGLTF_IMPLEMENTATION, no stb codecs).
find_package(TinyGLTF 2.7 REQUIRED)
find_package(Threads REQUIRED)
if(SEAMGEN_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
endif()
if(SEAMGEN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
