# libseamgen: mesh core, seams/chains, model, atlas.
add_library(seamgen_engine INTERFACE)
