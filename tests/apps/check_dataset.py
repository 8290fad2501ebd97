#!/usr/bin/python3
"""Checks a `seamgen-dataset` output folder on its own terms.

For every sample: the token grammar ([EOC]=0, [EOS]=1, vertex v -> v+2;
chains of at least one edge separated by [EOC], one [EOS] at the end), every
step an edge of the sample's triangles, no immediate backtrack, no edge
twice, the 1-ring table equal to the triangles' edges, positions inside
[-1, 1] with the longest side spanning it, one normal per vertex, and the
recorded counts (chains, loops, triangles) equal to what the tokens and
faces say. Optionally the expected totals: --samples N --stat KEY=N
(keys of stats.json per source, e.g. duplicates=2, dropped.too_small=1),
and --same-as DIR: the samples equal those of another folder.
"""
import argparse
import glob
import json
import os
import sys


def check_sample(s):
    n = len(s["positions"])
    faces = s["faces"]
    edges = set()
    nbrs = [set() for _ in range(n)]
    for f in faces:
        assert len(f) == 3 and all(0 <= v < n for v in f), "face out of range"
        for k in range(3):
            a, b = f[k], f[(k + 1) % 3]
            edges.add((min(a, b), max(a, b)))
            nbrs[a].add(b)
            nbrs[b].add(a)
    off, ring = s["ring_offsets"], s["ring"]
    assert len(off) == n + 1 and off[0] == 0 and off[-1] == len(ring), "ring offsets"
    for v in range(n):
        r = ring[off[v]:off[v + 1]]
        assert len(r) == len(set(r)) and set(r) == nbrs[v], f"ring of vertex {v}"
    assert len(s["normals"]) == n
    lo = [min(p[d] for p in s["positions"]) for d in range(3)]
    hi = [max(p[d] for p in s["positions"]) for d in range(3)]
    assert all(-1.0001 <= lo[d] and hi[d] <= 1.0001 for d in range(3)), "positions outside [-1,1]"
    assert abs(max(hi[d] - lo[d] for d in range(3)) - 2) < 1e-4, "longest side does not span [-1,1]"
    tok = s["tokens"]
    assert tok and tok[-1] == 1 and tok.count(1) == 1, "[EOS] placement"
    chains, cur = [], []
    for t in tok:
        if t in (0, 1):
            assert len(cur) >= 2, "chain without an edge or control token at a chain start"
            chains.append(cur)
            cur = []
        else:
            assert 2 <= t < n + 2, "vertex id out of range"
            cur.append(t - 2)
    used = set()
    loops = 0
    for c in chains:
        loops += c[0] == c[-1]
        for i in range(1, len(c)):
            e = (min(c[i - 1], c[i]), max(c[i - 1], c[i]))
            assert e in edges, "step is not a mesh edge"
            assert e not in used, "edge twice"
            used.add(e)
            assert i < 2 or c[i] != c[i - 2], "immediate backtrack"
    assert s["n_chains"] == len(chains) and s["n_loops"] == loops, "chain counts"
    assert s["n_triangles"] == len(faces) and s["n_seam_edges"] == len(used), "triangle / seam counts"


def load(folder):
    out = []
    for p in sorted(glob.glob(os.path.join(folder, "samples-*.jsonl"))):
        with open(p) as f:
            out += [json.loads(l) for l in f if l.strip()]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("folder")
    ap.add_argument("--samples", type=int)
    ap.add_argument("--stat", action="append", default=[])
    ap.add_argument("--same-as")
    a = ap.parse_args()
    samples = load(a.folder)
    bad = 0
    for s in samples:
        try:
            check_sample(s)
        except AssertionError as e:
            bad += 1
            print(f"FAIL {s.get('id')}: {e}")
    stats = json.load(open(os.path.join(a.folder, "stats.json")))
    if a.samples is not None and (len(samples) != a.samples or stats["samples"] != a.samples):
        bad += 1
        print(f"FAIL {len(samples)} samples, expected {a.samples}")
    for kv in a.stat:
        key, want = kv.split("=")
        got = 0
        for src in stats["sources"].values():
            v = src
            for part in key.split("."):
                v = v[part]
            got += v
        if got != int(want):
            bad += 1
            print(f"FAIL stat {key} = {got}, expected {want}")
    if a.same_as:
        other = load(a.same_as)
        if other != samples:
            bad += 1
            print(f"FAIL samples differ from {a.same_as} ({len(other)} there): regenerate it")
    print(f"check_dataset: {len(samples)} samples, {bad} problems")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
