# Engine tests: model parity against the trainer's golden vectors
# (tests/data/golden/), bf16 deviation, shape-check errors, generation.
seamgen_add_test(test_engine
  SOURCES test_engine.cc
  LIBS seamgen_engine seamgen_weights seamgen_kernels)
