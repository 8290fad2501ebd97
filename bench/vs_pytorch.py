"""Side by side: the C++ engine vs the trainer's PyTorch reference sampler, on
the same weights and meshes, greedy (or --sampled), one thread each.

    /usr/bin/python3 bench/vs_pytorch.py [--build build-engine] [--model M.sgw | --ckpt C.pt]
                                         [--preset d128] [--reps 3] [--engine-encoder f32|bf16|both]
                                         [--sizes 50,100,... | --val-count N]

Without --model/--ckpt a freshly initialised model of --preset (default d128,
the trainer's default size) is exported; with random weights the sequences
are arbitrary walks, which is all a timing needs. Meshes: capped, deformed
cylinders (trainer.dataset.synthetic_sample) from 64 to 2,000 triangles,
written as OBJ for the engine (bench/engine_runner, built with the bench
targets). Timed on both sides: surface points + features + encode + decode
of the whole mesh (not file loading). The PyTorch side is
trainer.sampler.generate (KV cache, torch.set_num_threads(1)); the engine side
is generate_seams with threads = 1. Prints per-mesh times, ratios, and whether
the two produced the same chains (vertex ids of the OBJ). With --val-count N
the meshes are N validation parts evenly spaced over the split and, above 20
parts, the ratio distribution is printed instead of one line per mesh.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

# One thread each: torch.set_num_threads(1) alone still lets OpenBLAS/OpenMP
# start helper threads (measured: torch CPU time above its wall time).
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402
import torch  # noqa: E402

from trainer.config import model_config  # noqa: E402
from trainer.dataset import permute_sample, sample_surface_pcg, single_batch, synthetic_sample  # noqa: E402
from trainer.export import export, load_weights_file, weights_module  # noqa: E402
from trainer.model import SeamModel  # noqa: E402
from trainer.sampler import generate, tokens_to_chains  # noqa: E402

# (around, rings): triangles = 2 * around * rings
SIZES = [(8, 4), (16, 8), (20, 13), (32, 16), (40, 25)]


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


def val_parts(data, targets):
    """The validation part closest in triangle count to each target (first in
    shard order among equals), relabelled like the engine numbers a part."""
    import glob
    from trainer.dataset import sample_from_json
    best = {t: None for t in targets}
    for fn in sorted(glob.glob(os.path.join(data, "samples-*.jsonl"))):
        with open(fn) as f:
            for line in f:
                d = json.loads(line)
                if d.get("split") != "val":
                    continue
                nt = int(d.get("n_triangles", 0))
                for t in targets:
                    if best[t] is None or abs(nt - t) < abs(best[t][0] - t):
                        best[t] = (nt, line)
    out = []
    for t in targets:
        if best[t] is not None:
            out.append(first_use_order(sample_from_json(json.loads(best[t][1]))))
    return out


def val_even(data, count):
    """`count` validation parts evenly spaced over all of them, the parts
    bench/export_val_parts.py exports, relabelled like the engine numbers a part."""
    from bench.export_val_parts import evenly_spaced
    from trainer.dataset import sample_from_json
    return [first_use_order(sample_from_json(d)) for d in evenly_spaced(data, "val", count)[1]]


def step_bytes(path, t_mean):
    """Bytes a decode step reads: the decoder's per-step weights in their
    stored dtype (self-attention QKV/out, cross-attention Q/out, FFN, layer
    norms, output norm, cue query/MLP; the cross-attention K/V of the shape
    tokens are precomputed per mesh and read as f32), plus the f32 KV cache
    at position t_mean and the few pointer-key rows."""
    sw = weights_module()
    md, tensors = sw.read(path)
    bf16 = md.get("export.bf16", "none")
    total = 0
    for name, a in tensors.items():
        per_step = (name.startswith("dec.") and ".cross_attn.kv." not in name) or \
            name.startswith("dec_ln_out") or name.startswith("cue_")
        if not per_step:
            continue
        is_matrix = a.ndim == 2 and name.endswith(".weight")
        width = 2 if (bf16 == "all" or (bf16 == "matrices" and is_matrix)) else 4
        total += a.size * width
    d, L, M = int(md["model.d"]), int(md["decoder.layers"]), int(md["shape.latents"])
    total += 2 * L * d * 4 * (t_mean + M)       # self K/V cache + cross K/V, f32
    total += 8 * d * 4                            # ~8 candidate key rows
    return total


def torch_run(model, s, reps, sampled=False, seed=0):
    times, cpu, out = [], [], None
    for k in range(reps + 1):  # the first run warms up (allocator, caches) and is not counted
        t0, c0 = time.perf_counter(), time.process_time()
        pts = sample_surface_pcg(s.positions, s.faces, model.cfg.n_points, seed)  # as generate_seams: one seed
        out = generate(model, single_batch(s, pts, bool(model.cfg.vert_cues)), s.n, s.ring_offsets, s.ring, seed=seed,
                       temperature=0.1, greedy=not sampled, faces=s.faces, positions=s.positions)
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
    ap.add_argument("--data", default=os.path.join(ROOT, "data", "dataset"),
                    help="dataset folder: validation parts near --sizes triangles (synthetic cylinders if absent)")
    ap.add_argument("--sizes", default="50,100,250,500,1000,2000")
    ap.add_argument("--val-count", type=int, default=0,
                    help="instead of --sizes: this many validation parts evenly spaced over the split "
                         "(the parts bench/export_val_parts.py exports); prints the ratio distribution")
    ap.add_argument("--engine-encoder", choices=["f32", "bf16", "both"], default="f32",
                    help="engine encoder GEMMs (engine_runner --encoder): f32, bf16 products, or both "
                         "(bf16 columns added next to f32)")
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    runner = os.path.join(a.build, "bench", "engine_runner")
    if not os.path.exists(runner):
        sys.exit(f"{runner} not found: cmake --build {a.build} --target engine_runner")
    tmp = tempfile.mkdtemp(prefix="seamgen-vs-pytorch-")
    if a.model:
        path = a.model
        model = load_weights_file(path)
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
    if os.path.isdir(a.data):
        if a.val_count > 0:
            parts = val_even(a.data, a.val_count)
            source = f"{len(parts)} validation parts of {a.data}, evenly spaced over the split"
        else:
            parts = val_parts(a.data, [int(x) for x in a.sizes.split(",")])
            source = f"validation parts of {a.data}"
    else:
        parts = [first_use_order(synthetic_sample(rng, i, around=(na, na + 1), rings=(nr, nr + 1)))
                 for i, (na, nr) in enumerate(SIZES)]
        source = "synthetic capped cylinders"
    for i, s in enumerate(parts):
        obj = os.path.join(tmp, f"part{i}_{len(s.faces)}.obj")
        write_obj(obj, s)
        meshes.append((s, obj))
    bw = json.loads(subprocess.run([runner, "--bandwidth"], check=True, capture_output=True,
                                   text=True).stdout.strip().splitlines()[-1])["bandwidth"]
    extra = ["--sampled", f"--seed={a.seed}"] if a.sampled else []
    def run_engine(encoder):
        out = subprocess.run([runner, path, f"--reps={a.engine_reps}", "--threads=1", f"--encoder={encoder}"] +
                             extra + [m[1] for m in meshes], check=True, capture_output=True, text=True)
        return [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]

    eng = run_engine("bf16" if a.engine_encoder == "bf16" else "f32")
    eng16 = run_engine("bf16") if a.engine_encoder == "both" else None
    cfg = model.cfg
    print(f"model: {path} (d={cfg.d}, dec_layers={cfg.n_dec_layers}, heads={cfg.n_heads}, "
          f"points={cfg.n_points}); engine SIMD {eng[0]['simd']}, threads 1; torch {torch.__version__}, "
          f"threads {torch.get_num_threads()}")
    print(f"meshes: {source}")
    print("single-core read bandwidth (engine SIMD dot kernel): " +
          ", ".join(f"{r['bytes'] / 1024:.0f} KiB {r['gb_s']:.0f} GB/s" for r in bw))
    print(("sampled, T = 0.1, seed %d; " % a.seed if a.sampled else "greedy; ") + "times: median wall ms (and process CPU ms) per whole mesh; ratio = torch / engine")
    print(f"engine encoder: {a.engine_encoder}" +
          ("; bf16 columns: engine ms, encode ms and ratio with bf16 encoder products, same chains" if eng16 else ""))
    print(f"{'tris':>5} {'verts':>5} {'steps':>5} {'torch ms':>9} {'(cpu)':>7} {'engine ms':>9} {'(cpu)':>7} "
          f"{'enc ms':>7} {'ratio':>7} {'(cpu)':>7} {'torch ms/step':>13} {'eng ms/step':>11}  same chains" +
          (f" {'bf16 ms':>8} {'bf16 enc':>8} {'ratio':>7}  same" if eng16 else ""))
    ratios, cratios, ratios16, rows = [], [], [], []
    quiet = a.val_count > 20  # many parts: the distribution, not one line each
    for i, ((s, obj), e) in enumerate(zip(meshes, eng)):
        t_ms, t_cpu, out = torch_run(model, s, a.reps, a.sampled, a.seed)
        same = tokens_to_chains(out["tokens"]) == e["chains"]
        ratio, cratio = t_ms / e["total_ms"], t_cpu / e["cpu_ms"]
        ratios.append(ratio)
        cratios.append(cratio)
        steps = len(out["tokens"])
        rows.append((len(s.faces), t_ms, e["total_ms"], same, eng16[i]["total_ms"] if eng16 else None))
        if not quiet:
            print(f"{len(s.faces):>5} {s.n:>5} {steps:>5} {t_ms:>9.1f} {t_cpu:>7.1f} {e['total_ms']:>9.2f} "
                  f"{e['cpu_ms']:>7.2f} {e['encode_ms']:>7.2f} {ratio:>6.1f}x {cratio:>6.1f}x "
                  f"{t_ms / max(steps, 1):>13.3f} {e['decode_ms'] / max(e['steps'], 1):>11.4f}  "
                  f"{'yes' if same else 'NO (steps %d vs %d)' % (steps, e['steps'])}" +
                  (f" {eng16[i]['total_ms']:>8.2f} {eng16[i]['encode_ms']:>8.2f} {t_ms / eng16[i]['total_ms']:>6.1f}x  "
                   f"{'yes' if tokens_to_chains(out['tokens']) == eng16[i]['chains'] else 'NO'}" if eng16 else ""))
        if eng16:
            ratios16.append(t_ms / eng16[i]["total_ms"])
    if quiet:
        def dist(col, name):
            rs = sorted(r[1] / r[col] for r in rows)
            q = lambda f: rs[min(len(rs) - 1, int(f * len(rs)))]
            tot = sum(r[1] for r in rows) / sum(r[col] for r in rows)
            print(f"{name}: {len(rs)} parts, ratio min {rs[0]:.1f}x, p10 {q(0.1):.1f}x, median {q(0.5):.1f}x, "
                  f"p90 {q(0.9):.1f}x, max {rs[-1]:.1f}x; {sum(x >= 30 for x in rs)}/{len(rs)} parts >= 30x; "
                  f"total time torch {sum(r[1] for r in rows) / 1e3:.2f} s / engine {sum(r[col] for r in rows) / 1e3:.3f} s "
                  f"= {tot:.1f}x")
            for lo, hi in ((0, 100), (100, 250), (250, 500), (500, 1000), (1000, 10 ** 9)):
                b = [r for r in rows if lo < r[0] <= hi]
                if b:
                    bs = sorted(r[1] / r[col] for r in b)
                    print(f"   {lo + 1}-{hi if hi < 10 ** 9 else 'max'} triangles: {len(b)} parts, median "
                          f"{bs[len(bs) // 2]:.1f}x, min {bs[0]:.1f}x, {sum(x >= 30 for x in bs)} >= 30x")
        dist(2, "engine f32 encoder")
        if eng16:
            dist(4, "engine bf16 encoder")
        print(f"same chains as torch: {sum(r[3] for r in rows)}/{len(rows)}")
    print(f"wall ratio: min {min(ratios):.1f}x, median {statistics.median(ratios):.1f}x, max {max(ratios):.1f}x; "
          f"CPU ratio: min {min(cratios):.1f}x, median {statistics.median(cratios):.1f}x (target >= 30x)")
    if eng16:
        print(f"bf16 encoder wall ratio: min {min(ratios16):.1f}x, median {statistics.median(ratios16):.1f}x, "
              f"max {max(ratios16):.1f}x")
    # decode step vs the bandwidth bound
    print("decode step vs bandwidth: bytes read per step (weights in their stored dtype + KV cache at the "
          "mean position) / measured bandwidth for that working set")
    over, worst = [], []
    for (s, obj), e in zip(meshes, eng):
        t_mean = max(e["steps"], 1) // 2
        nb = step_bytes(path, t_mean)
        fit = [r for r in bw if r["bytes"] >= nb]
        g = (fit[0] if fit else bw[-1])["gb_s"]
        bound_ms = nb / (g * 1e9) * 1e3
        step_ms = e["decode_ms"] / max(e["steps"], 1)
        over.append(step_ms / bound_ms)
        worst.append((step_ms / bound_ms, len(s.faces), s.n, e["steps"], 1000 * step_ms, 1000 * bound_ms))
        if not quiet:
            print(f"{len(s.faces):>5} tris: {nb / 1024:.0f} KiB/step at {g:.0f} GB/s -> bound {1000 * bound_ms:.1f} us; "
                  f"engine {1000 * step_ms:.1f} us/step = {step_ms / bound_ms:.2f}x the bound (target <= 2x)")
    if quiet:
        over.sort()
        print(f"engine step / bound over {len(over)} parts: median {over[len(over) // 2]:.2f}x, max {over[-1]:.2f}x "
              f"(target <= 2x); {sum(x > 2 for x in over)} parts above 2x")
        for r in sorted(worst, reverse=True)[:3]:
            print(f"   {r[0]:.2f}x: {r[1]} tris, {r[2]} verts, {r[3]} steps, {r[4]:.1f} us/step, bound {r[5]:.1f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
