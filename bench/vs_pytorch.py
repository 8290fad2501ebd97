"""Side by side: the C++ engine vs the trainer's PyTorch reference sampler, on
the same weights and meshes, greedy (or --sampled), one thread each.

    /usr/bin/python3 bench/vs_pytorch.py [--build build-engine] [--model M.sgw | --ckpt C.pt]
                                         [--preset d128] [--reps 3]

Without --model/--ckpt a freshly initialised model of --preset (default d128,
the trainer's default size) is exported; with random weights the sequences
are arbitrary walks, which is all a timing needs. Meshes: capped, deformed
cylinders (trainer.dataset.synthetic_sample) from 64 to 2,000 triangles,
written as OBJ for the engine (bench/engine_runner, built with the bench
targets). Timed on both sides: surface points + features + encode + decode
of the whole mesh (not file loading). The PyTorch side is
trainer.sampler.generate (KV cache, torch.set_num_threads(1)); the engine side
is generate_seams with threads = 1. Prints per-mesh times, ratios, and whether
the two produced the same chains (vertex ids of the OBJ).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402
import torch  # noqa: E402

from trainer.config import model_config  # noqa: E402
from trainer.dataset import permute_sample, sample_surface_pcg, single_batch, synthetic_sample  # noqa: E402
from trainer.export import export, weights_module  # noqa: E402
from trainer.model import SeamModel  # noqa: E402
from trainer.sampler import generate, tokens_to_chains  # noqa: E402

# (around, rings): triangles = 2 * around * rings
SIZES = [(8, 4), (16, 8), (20, 13), (32, 16), (40, 25)]


def model_from_file(path):
    """A SeamModel with the weights of a .sgw file (f32 or bf16 promoted)."""
    from trainer.config import ModelConfig
    sw = weights_module()
    md, tensors = sw.read(path)
    keys = {"d": "model.d", "n_heads": "model.n_heads", "ffn_mult": "model.ffn_mult",
            "ln_eps": "model.ln_eps", "fourier_v": "vertex.fourier_rows", "d_p": "vertex.d_p",
            "sage_widths": "vertex.sage_widths", "n_vx_layers": "fusion.layers",
            "n_points": "shape.n_points", "fourier_p": "shape.fourier_rows",
            "n_latents": "shape.latents", "n_pt_self_layers": "shape.self_layers",
            "n_dec_layers": "decoder.layers", "rope_base": "decoder.rope_theta",
            "chain_pos_max": "decoder.chain_pos_max", "t_max": "decoding.t_max"}
    cfg = ModelConfig(**{k: (list(md[v]) if k == "sage_widths" else md[v]) for k, v in keys.items()},
                      dropout=0.0)
    m = SeamModel(cfg)
    m.load_state_dict({k: torch.from_numpy(np.asarray(v, dtype=np.float32)) for k, v in tensors.items()})
    return m.eval()


def first_use_order(s):
    """Relabel vertices in order of first use by the faces, as the engine's
    extract_component numbers a part: sampled draws walk the allowed
    candidates in ascending id, so both sides must use the same ids."""
    perm = np.full(s.n, -1, dtype=np.int64)
    k = 0
    for v in s.faces.reshape(-1):
        if perm[v] < 0:
            perm[v] = k
            k += 1
    return permute_sample(s, perm)


def write_obj(path, s):
    with open(path, "w") as f:
        for p in s.positions:
            f.write(f"v {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")
        for a, b, c in s.faces:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")


def torch_run(model, s, reps, sampled=False, seed=0):
    times, cpu, out = [], [], None
    for k in range(reps + 1):  # the first run warms up (allocator, caches) and is not counted
        t0, c0 = time.perf_counter(), time.process_time()
        pts = sample_surface_pcg(s.positions, s.faces, model.cfg.n_points, seed)  # as generate_seams: one seed
        out = generate(model, single_batch(s, pts), s.n, s.ring_offsets, s.ring, seed=seed,
                       temperature=0.1, greedy=not sampled)
        if k > 0:
            times.append(1000 * (time.perf_counter() - t0))
            cpu.append(1000 * (time.process_time() - c0))
    return statistics.median(times), statistics.median(cpu), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build-engine"))
    ap.add_argument("--model", default="", help="weights file (.sgw) to use on both sides")
    ap.add_argument("--ckpt", default="", help="trainer checkpoint (exported to .sgw)")
    ap.add_argument("--preset", default="d128")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--engine-reps", type=int, default=5)
    ap.add_argument("--sampled", action="store_true", help="temperature 0.1 sampling (seed --seed) instead of greedy")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    runner = os.path.join(a.build, "bench", "engine_runner")
    if not os.path.exists(runner):
        sys.exit(f"{runner} not found: cmake --build {a.build} --target engine_runner")
    tmp = tempfile.mkdtemp(prefix="seamgen-vs-pytorch-")
    if a.model:
        path = a.model
        model = model_from_file(path)
    else:
        if a.ckpt:
            from trainer.train import load_model
            model = load_model(a.ckpt)
        else:
            torch.manual_seed(0)
            model = SeamModel(model_config(a.preset, dropout=0.0))
        model.eval()
        path = os.path.join(tmp, "model.sgw")
        export(model, path)
    rng = np.random.default_rng(3)
    meshes = []
    for i, (na, nr) in enumerate(SIZES):
        s = first_use_order(synthetic_sample(rng, i, around=(na, na + 1), rings=(nr, nr + 1)))
        obj = os.path.join(tmp, f"cyl_{len(s.faces)}.obj")
        write_obj(obj, s)
        meshes.append((s, obj))
    extra = ["--sampled", f"--seed={a.seed}"] if a.sampled else []
    eng = subprocess.run([runner, path, f"--reps={a.engine_reps}", "--threads=1"] + extra + [m[1] for m in meshes],
                         check=True, capture_output=True, text=True).stdout.splitlines()
    eng = [json.loads(line) for line in eng if line.startswith("{")]
    cfg = model.cfg
    print(f"model: {path} (d={cfg.d}, dec_layers={cfg.n_dec_layers}, heads={cfg.n_heads}, "
          f"points={cfg.n_points}); engine SIMD {eng[0]['simd']}, threads 1; torch {torch.__version__}, "
          f"threads {torch.get_num_threads()}")
    print(("sampled, T = 0.1, seed %d; " % a.seed if a.sampled else "greedy; ") + "times: median wall ms (and process CPU ms) per whole mesh; ratio = torch / engine")
    print(f"{'tris':>5} {'verts':>5} {'steps':>5} {'torch ms':>9} {'(cpu)':>7} {'engine ms':>9} {'(cpu)':>7} "
          f"{'enc ms':>7} {'ratio':>7} {'(cpu)':>7} {'torch ms/step':>13} {'eng ms/step':>11}  same chains")
    ratios, cratios = [], []
    for (s, obj), e in zip(meshes, eng):
        t_ms, t_cpu, out = torch_run(model, s, a.reps, a.sampled, a.seed)
        same = tokens_to_chains(out["tokens"]) == e["chains"]
        ratio, cratio = t_ms / e["total_ms"], t_cpu / e["cpu_ms"]
        ratios.append(ratio)
        cratios.append(cratio)
        steps = len(out["tokens"])
        print(f"{len(s.faces):>5} {s.n:>5} {steps:>5} {t_ms:>9.1f} {t_cpu:>7.1f} {e['total_ms']:>9.2f} "
              f"{e['cpu_ms']:>7.2f} {e['encode_ms']:>7.2f} {ratio:>6.1f}x {cratio:>6.1f}x "
              f"{t_ms / max(steps, 1):>13.3f} {e['decode_ms'] / max(e['steps'], 1):>11.4f}  "
              f"{'yes' if same else 'NO (steps %d vs %d)' % (steps, e['steps'])}")
    print(f"wall ratio: min {min(ratios):.1f}x, median {statistics.median(ratios):.1f}x, max {max(ratios):.1f}x; "
          f"CPU ratio: min {min(cratios):.1f}x, median {statistics.median(cratios):.1f}x (target >= 30x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
