# Engine tests: model parity against the trainer's golden vectors
# (tests/data/golden/), bf16 deviation, shape-check errors, generation.
seamgen_add_test(test_engine
  SOURCES test_engine.cc
  LIBS seamgen_engine seamgen_weights seamgen_kernels)

# The shipped default model (models/default.sgw) against the reference
# sampler on real validation parts (tests/data/golden/default_golden.sgw,
# trainer/golden_default.py); skipped while the tiny parity model is embedded.
# Linked with the folds made at build time (seamgen_default_folds), as the
# CLI and libseamgen are.
seamgen_add_test(test_default_model
  SOURCES test_default_model.cc
  LIBS seamgen_engine seamgen_weights seamgen_kernels seamgen_default_folds)

# The pointer's cue bonus (pointer.cues = 1): features, bonus, logits and
# sequences against tests/data/golden/cues_golden.sgw (trainer/golden.py
# --preset tinyc), known answers on hand-made boxes, load errors.
seamgen_add_test(test_cues
  SOURCES test_cues.cc
  LIBS seamgen_engine seamgen_weights seamgen_kernels)

# The grouped stop decision (decoding.group_stop) against the reference
# sampler's draw_grouped (tests/data/golden/grouped_draws.json).
seamgen_add_test(test_grouped
  SOURCES test_grouped.cc
  LIBS seamgen_engine nlohmann_json::nlohmann_json)

# Divide-and-conquer decoding of parts above max_patch_tris (divide.cc):
# known answers on generated grids/spheres/capsules, a 50k-triangle capsule
# through generate_seams + build_atlas ("[large]").
seamgen_add_test(test_divide
  SOURCES test_divide.cc
  LIBS seamgen_engine)
