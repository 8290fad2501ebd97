"""Training-throughput benchmark on synthetic parts shaped like the real data
(~45 vertices, ~35 tokens), including augmentation and batching.

    /usr/bin/python3 -m trainer.bench --threads 2 [--steps 30] [--configs d96:2,d128:3]
"""

import os
import sys

if __name__ == "__main__":
    _t = "2"
    for i, a in enumerate(sys.argv):
        if a == "--threads" and i + 1 < len(sys.argv):
            _t = sys.argv[i + 1]
    os.environ.setdefault("OMP_NUM_THREADS", _t)
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", os.environ.get("SEAMGEN_BLAS_THREADS", "1"))

import argparse
import time

import numpy as np
import torch

from trainer.config import TrainConfig, model_config
from trainer.dataset import AugConfig, augment, collate, make_batches, sample_surface_numpy, synthetic_set
from trainer.model import SeamModel, count_parameters, nll_loss
from trainer import train as T


def bench_one(preset, layers, data, steps, batch_size, workers, warmup=3):
    mc = model_config(preset, n_dec_layers=layers)
    torch.manual_seed(0)
    model = SeamModel(mc)
    model.train()
    opt = T.make_optimizer(model, TrainConfig())
    rng = np.random.default_rng(0)
    batches = make_batches(data, batch_size, rng)
    maker = T.BatchMaker(data, AugConfig(), mc.n_points, workers)
    stream = maker.stream([(batches[i % len(batches)], i) for i in range(steps + warmup)])
    n_s = n_t = 0
    t0 = None
    for i in range(steps + warmup):
        if i == warmup:
            t0 = time.time()
            n_s = n_t = 0
        b = next(stream)
        idx = b["ids"]
        s, n, _, _ = nll_loss(model(b), b["targets"])
        opt.zero_grad(set_to_none=True)
        (s / n).backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        n_s += len(idx)
        n_t += int(n)
    dt = time.time() - t0
    stream.close()
    maker.close()
    return count_parameters(model), n_s / dt, n_t / dt


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--batch-size", type=int, default=32)
    ap.add_argument("--data-workers", type=int, default=1)
    ap.add_argument("--data", default="", help="benchmark on real shards (train split) instead of synthetic")
    ap.add_argument("--configs", default="d96:2,d128:2,d128:3,d128:4,d192:2,d192:3,d256:3,d256:4")
    a = ap.parse_args(argv)
    torch.set_num_threads(a.threads)
    if a.data:
        from trainer.dataset import load_shards
        data, _, _ = load_shards(a.data, log=None)
        data = [data[i] for i in np.random.default_rng(0).permutation(len(data))[:2048]]
    else:
        data = synthetic_set(512, seed=0, around=(7, 12), rings=(4, 7), extra_loops=1)
    nv = np.mean([s.n for s in data])
    nt = np.mean([len(s.tokens) for s in data])
    print(f"load average {os.getloadavg()[0]:.2f}; torch {torch.__version__}, {torch.get_num_threads()} "
          f"threads + {a.data_workers} data worker, batch {a.batch_size}, "
          f"{'real' if a.data else 'synthetic'} parts: {nv:.1f} vertices, {nt:.1f} tokens")
    print("| preset | d | dec layers | params | samples/s | tokens/s | s per 12k-sample epoch | h for 30 epochs of 21k |")
    print("|---|---|---|---|---|---|---|---|")
    for c in a.configs.split(","):
        preset, layers = c.split(":")
        p, sps, tps = bench_one(preset, int(layers), data, a.steps, a.batch_size, a.data_workers)
        d = model_config(preset).d
        print(f"| {preset} | {d} | {layers} | {p / 1e6:.2f} M | {sps:.0f} | {tps:.0f} | {12000 / sps:.0f} | {30 * 21036 / sps / 3600:.1f} |",
              flush=True)


if __name__ == "__main__":
    sys.exit(main())
