# Trainer tests: the PyTorch reference model, masks, sampler, training loop and
# exporter (tiny model, seconds each). Debian's python3-torch lives under
# /usr/bin/python3.
foreach(t masks model sampler train cues posttrain)
  add_test(NAME trainer_${t}
    COMMAND /usr/bin/python3 -m unittest discover -s tests/trainer -t tests/trainer -p test_${t}.py -v
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(trainer_${t} PROPERTIES
    ENVIRONMENT "OMP_NUM_THREADS=1;OPENBLAS_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 120 LABELS trainer)
endforeach()
# Seam-quality metrics of trainer/evaluate.py (hand-made cases, no checkpoint).
add_test(NAME trainer_evaluate
  COMMAND /usr/bin/python3 -m unittest discover -s tests/trainer -t tests/trainer -p test_evaluate.py -v
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(trainer_evaluate PROPERTIES
  ENVIRONMENT "OMP_NUM_THREADS=1;OPENBLAS_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 120 LABELS trainer)
# Post-training samples with the C++ engine (bench/engine_runner, built with
# the bench targets; the end-to-end case is skipped without them).
if(SEAMGEN_BUILD_BENCH)
  set_property(TEST trainer_posttrain APPEND PROPERTY ENVIRONMENT
    "SEAMGEN_ENGINE_RUNNER=${PROJECT_BINARY_DIR}/bench/engine_runner")
endif()

# Dataset-build tests (trainer/data): the mesh readers on small files written
# in each format's byte layout, the OBJ writer, the family split, and
# dataset_stats.py (tables and sampling weights) on tests/data/fixture_dataset.
# They need neither the network nor the downloaded packages.  numpy lives
# under Debian's /usr/bin/python3.
set(_seamgen_trainer_tests
  trainer_readers_pmd=tests.trainer.test_readers.TestPMD
  trainer_readers_g3d=tests.trainer.test_readers.TestG3D
  trainer_readers_spm=tests.trainer.test_readers.TestSPM
  trainer_readers_md2=tests.trainer.test_readers.TestMD2
  trainer_readers_c4group=tests.trainer.test_readers.TestC4Group
  trainer_objio_writer=tests.trainer.test_objio.TestObjWriter
  trainer_objio_reader=tests.trainer.test_objio.TestObjReader
  trainer_data_families=tests.trainer.test_families.TestFamilies
  trainer_dataset_stats=tests.trainer.test_dataset_stats.TestDatasetStatsFixture
  trainer_dataset_weights=tests.trainer.test_dataset_stats.TestWeightRule)
foreach(entry ${_seamgen_trainer_tests})
  string(REPLACE "=" ";" pair "${entry}")
  list(GET pair 0 name)
  list(GET pair 1 target)
  add_test(NAME ${name}
    COMMAND /usr/bin/python3 -m unittest -v ${target}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;OMP_NUM_THREADS=1"
    TIMEOUT 60 LABELS trainer_data)
endforeach()
