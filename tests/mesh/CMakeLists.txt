add_library(seamgen_test_meshes STATIC test_meshes.cc)
target_link_libraries(seamgen_test_meshes PUBLIC seamgen_engine seamgen_options)

# Mesh loading, repair and queries, polygon triangulation.
seamgen_add_test(test_mesh
  SOURCES test_mesh.cc test_triangulate.cc
  LIBS seamgen_test_meshes seamgen_engine OpenMeshCore)
