#!/bin/sh
# Regenerates the engine's parity goldens (tests/model/test_engine.cc):
#   model.sgw       tiny model (trainer "tiny" preset, 2 decoder layers), f32
#   model_bf16.sgw  the same with every matrix stored as bfloat16
#   golden.sgw      inputs, per-stage activations, logits, greedy and sampled
#                   sequences for 4 synthetic meshes (trainer/golden.py)
# Run from the repository root: sh tests/data/golden/regenerate.sh
set -e
out=tests/data/golden
/usr/bin/python3 -m trainer.golden -o "$out" --meshes 4
# the cue model (pointer.cues = 1): tests/data/golden/cues_model.sgw, cues_golden.sgw
/usr/bin/python3 -m trainer.golden --preset tinyc --prefix cues_ -o "$out" --meshes 4
# the grouped stop decision: grouped_draws.json
/usr/bin/python3 tests/data/golden/make_grouped_draws.py
/usr/bin/python3 - "$out" <<'PY'
import sys
sys.path.insert(0, "weights_format/python")
import seamgen_weights as sw
out = sys.argv[1]
md, t = sw.read(f"{out}/model.sgw")
md["export.bf16"] = "matrices"
sw.write(f"{out}/model_bf16.sgw", md,
         t, bf16={n for n, a in t.items() if a.ndim == 2 and n.endswith(".weight")})
PY
ls -l "$out"
