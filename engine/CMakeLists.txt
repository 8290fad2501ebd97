# libseamgen: mesh core, seams/chains, model, atlas.
add_library(seamgen_engine STATIC
  src/mesh_io.cc
  src/mesh_build.cc
  src/mesh_query.cc
  src/seams.cc
  src/dataset.cc
)
target_include_directories(seamgen_engine PUBLIC include)
target_link_libraries(seamgen_engine
  PUBLIC seamgen_options
  PRIVATE OpenMeshCore)
