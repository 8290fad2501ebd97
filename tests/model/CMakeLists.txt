# Model tests: the PyTorch reference model, masks, sampler, training loop and
# exporter (tiny model, seconds each). Debian's python3-torch lives under
# /usr/bin/python3.
foreach(t masks model sampler train cues posttrain)
  add_test(NAME model_${t}
    COMMAND /usr/bin/python3 -m unittest discover -s tests/model -t tests/model -p test_${t}.py -v
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(model_${t} PROPERTIES
    ENVIRONMENT "OMP_NUM_THREADS=1;OPENBLAS_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 120 LABELS model)
endforeach()
# Seam-quality metrics of trainer/evaluate.py (hand-made cases, no checkpoint).
add_test(NAME model_evaluate
  COMMAND /usr/bin/python3 -m unittest discover -s tests/model -t tests/model -p test_evaluate.py -v
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(model_evaluate PROPERTIES
  ENVIRONMENT "OMP_NUM_THREADS=1;OPENBLAS_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 120 LABELS model)
# Post-training samples with the C++ engine (bench/engine_runner, built with
# the bench targets; the end-to-end case is skipped without them).
if(SEAMGEN_BUILD_BENCH)
  set_property(TEST model_posttrain APPEND PROPERTY ENVIRONMENT
    "SEAMGEN_ENGINE_RUNNER=${PROJECT_BINARY_DIR}/bench/engine_runner")
endif()
