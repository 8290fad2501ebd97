# libseamgen's engine, one folder per stage of the data flow (README,
# "Layout"): mesh/ (build, repair, queries), io/ (mesh files, OBJ and glTF
# writers, preview), seams/ (seams from UVs, ChainingSeams, dataset), model/
# (weights, session, cues, generation, divide), atlas/ (charts, disks,
# flattening, packing, checks), eval/ (metrics), api/ (the public C++ and C
# API); base/ holds the error type they share. Internal headers live beside
# their sources and are included by folder ("mesh/mesh.h"); only
# include/seamgen/ (seamgen.h, seamgen_io.h, seamgen_c.h) is installed.
add_library(seamgen_engine STATIC
  src/io/mesh_io.cc
  src/mesh/mesh_build.cc
  src/mesh/mesh_query.cc
  src/mesh/chart_topology.cc
  src/mesh/triangulate.cc
  src/seams/seams.cc
  src/seams/dataset.cc
  src/eval/metrics.cc
  src/io/obj_writer.cc
  src/io/preview.cc
)
target_include_directories(seamgen_engine PUBLIC include $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
target_link_libraries(seamgen_engine
  PUBLIC seamgen_options
  PRIVATE Stb::Stb)

# The learned seam model (model.h, generate.h).
target_sources(seamgen_engine PRIVATE
  src/model/model.cc
  src/model/model_session.cc
  src/model/decode_mask.cc
  src/model/sampler.cc
  src/model/model_cues.cc
  src/model/generate.cc)
target_link_libraries(seamgen_engine PRIVATE seamgen_kernels seamgen_weights Threads::Threads)
# Divide-and-conquer decoding of parts above the patch limit (generate.h).
target_sources(seamgen_engine PRIVATE src/model/divide.cc)

# Default model embedded in the library (default_model_bytes()): the
# SEAMGEN_DEFAULT_MODEL file if set, else models/default.sgw if present, else
# the tiny parity model tests/data/golden/model.sgw, so every build has one.
# Adding a file under models/ re-runs the configure step.
set(SEAMGEN_DEFAULT_MODEL "" CACHE FILEPATH "weights file embedded as the default model")
if(SEAMGEN_DEFAULT_MODEL)
  set(_seamgen_model "${SEAMGEN_DEFAULT_MODEL}")
elseif(EXISTS "${PROJECT_SOURCE_DIR}/models/default.sgw")
  set(_seamgen_model "${PROJECT_SOURCE_DIR}/models/default.sgw")
else()
  set(_seamgen_model "${PROJECT_SOURCE_DIR}/tests/data/golden/model.sgw")
endif()
file(RELATIVE_PATH SEAMGEN_DEFAULT_MODEL_NAME "${PROJECT_SOURCE_DIR}" "${_seamgen_model}")
set(SEAMGEN_DEFAULT_MODEL "${_seamgen_model}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/models")
set(SEAMGEN_DEFAULT_MODEL_PACKED "${CMAKE_CURRENT_BINARY_DIR}/default_model.packed")
configure_file(src/model/default_model.cc.in "${CMAKE_CURRENT_BINARY_DIR}/default_model.cc" @ONLY)
unset(SEAMGEN_DEFAULT_MODEL)
target_sources(seamgen_engine PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/default_model.cc")
# The embedded file is verified in full (checksum included) here, at build
# time, so a process does not checksum it again (Model::default_model).
add_custom_command(
  OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/default_model.verified"
  COMMAND seamgen_weights_verify "${_seamgen_model}" "${CMAKE_CURRENT_BINARY_DIR}/default_model.verified"
  DEPENDS "${_seamgen_model}" seamgen_weights_verify
  COMMENT "Verifying the embedded default model ${SEAMGEN_DEFAULT_MODEL_NAME}")
# Its Linear weights packed into the engine's panel layouts, embedded beside
# it (seamgen/prepacked.h), so a process reads them in place.
add_custom_command(
  OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/default_model.packed"
  COMMAND seamgen_prepack "${_seamgen_model}" "${CMAKE_CURRENT_BINARY_DIR}/default_model.packed"
  DEPENDS "${_seamgen_model}" seamgen_prepack
  COMMENT "Packing the embedded default model ${SEAMGEN_DEFAULT_MODEL_NAME}")
add_custom_target(seamgen_default_model_verified DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/default_model.verified"
  "${CMAKE_CURRENT_BINARY_DIR}/default_model.packed")
add_dependencies(seamgen_engine seamgen_default_model_verified)
set_source_files_properties("${CMAKE_CURRENT_BINARY_DIR}/default_model.cc" PROPERTIES
  OBJECT_DEPENDS "${_seamgen_model};${CMAKE_CURRENT_BINARY_DIR}/default_model.verified;${CMAKE_CURRENT_BINARY_DIR}/default_model.packed")
message(STATUS "seamgen: default model ${SEAMGEN_DEFAULT_MODEL_NAME}")

# The atlas: charts, make_disk, flattening (Eigen sparse solvers), packing.
target_sources(seamgen_engine PRIVATE
  src/atlas/atlas.cc
  src/atlas/atlas_chart.cc
  src/atlas/atlas_flatten.cc
  src/atlas/atlas_pack.cc
  src/atlas/atlas_check.cc
  src/atlas/uv_overlap.cc
  src/atlas/input_uvs.cc)
target_link_libraries(seamgen_engine PRIVATE Eigen3::Eigen)

# The default model's folded attention weights, made at build time by
# seamgen_prefold (which links the engine without them) and embedded as the
# seamgen_default_folds objects, linked into the CLI and libseamgen; a
# program that links the engine alone folds them at run time (the same
# numbers: test_default_model compares the two).
add_executable(seamgen_prefold src/model/prefold_main.cc)
target_link_libraries(seamgen_prefold PRIVATE seamgen_engine seamgen_kernels seamgen_weights seamgen_options)
set(SEAMGEN_DEFAULT_MODEL_FOLDED "${CMAKE_CURRENT_BINARY_DIR}/default_model.folded")
add_custom_command(
  OUTPUT "${SEAMGEN_DEFAULT_MODEL_FOLDED}"
  COMMAND seamgen_prefold "${_seamgen_model}" "${SEAMGEN_DEFAULT_MODEL_FOLDED}"
  DEPENDS "${_seamgen_model}" seamgen_prefold
  COMMENT "Folding the attention weights of the embedded default model ${SEAMGEN_DEFAULT_MODEL_NAME}")
add_custom_target(seamgen_default_model_folded DEPENDS "${SEAMGEN_DEFAULT_MODEL_FOLDED}")
configure_file(src/model/default_model_folded.cc.in "${CMAKE_CURRENT_BINARY_DIR}/default_model_folded.cc" @ONLY)
add_library(seamgen_default_folds OBJECT "${CMAKE_CURRENT_BINARY_DIR}/default_model_folded.cc")
add_dependencies(seamgen_default_folds seamgen_default_model_folded)
set_source_files_properties("${CMAKE_CURRENT_BINARY_DIR}/default_model_folded.cc" PROPERTIES
  OBJECT_DEPENDS "${SEAMGEN_DEFAULT_MODEL_FOLDED}")

# The public API (include/seamgen/seamgen.h, seamgen_c.h, seamgen_io.h),
# compiled once: seamgen_api_objects, linked statically into the `seamgen`
# binary (apps/) and making up libseamgen, below.
add_library(seamgen_api_objects OBJECT src/api/api.cc src/api/api_io.cc src/api/api_c.cc)
set_target_properties(seamgen_api_objects PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(seamgen_api_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(seamgen_api_objects PUBLIC cxx_std_17)
target_link_libraries(seamgen_api_objects PRIVATE
  seamgen_engine seamgen_weights seamgen_options nlohmann_json::nlohmann_json)

# libseamgen: a shared library that exports only seamgen::api and the
# seamgen_* C functions; the engine and kernels are linked in
# privately (the static archives' symbols hidden), so embedders see none of
# them.
add_library(seamgen_api SHARED $<TARGET_OBJECTS:seamgen_api_objects> $<TARGET_OBJECTS:seamgen_default_folds>)
add_library(seamgen::seamgen ALIAS seamgen_api)
set_target_properties(seamgen_api PROPERTIES
  OUTPUT_NAME seamgen EXPORT_NAME seamgen
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(seamgen_api PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(seamgen_api PUBLIC cxx_std_17)
target_link_libraries(seamgen_api PRIVATE seamgen_engine seamgen_weights seamgen_options)
target_link_options(seamgen_api PRIVATE "LINKER:--exclude-libs,ALL")

# `cmake --install BUILD --component seamgen_dev`: libseamgen, the three
# public headers and a CMake package (find_package(seamgen) -> seamgen::seamgen).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS seamgen_api EXPORT seamgenTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT seamgen_dev
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT seamgen_dev
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT seamgen_dev)
install(FILES include/seamgen/seamgen.h include/seamgen/seamgen_c.h include/seamgen/seamgen_io.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/seamgen COMPONENT seamgen_dev)
install(EXPORT seamgenTargets NAMESPACE seamgen::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seamgen COMPONENT seamgen_dev)
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/seamgenConfig.cmake.in"
  "${CMAKE_CURRENT_BINARY_DIR}/seamgenConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seamgen)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/seamgenConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/seamgenConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/seamgenConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seamgen COMPONENT seamgen_dev)

# glTF 2.0 in and out (gltf_io.h): tinygltf's header (/usr/include/tiny_gltf.h,
# found by find_package(TinyGLTF)), its implementation compiled in gltf_io.cc
# against Debian's nlohmann-json; the shared libtinygltf is not linked.
target_sources(seamgen_engine PRIVATE src/io/gltf_io.cc)
target_link_libraries(seamgen_engine PRIVATE nlohmann_json::nlohmann_json)
