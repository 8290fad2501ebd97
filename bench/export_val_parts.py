#!/usr/bin/env python3
"""Export validation parts of a `seamgen dataset` folder as OBJ files.

Reads data/dataset/samples-*.jsonl (read-only), keeps the lines whose
"split" is "val", and writes --count of them, evenly spaced over all
validation parts (files in sorted order, lines in file order; part
i * total // count for i = 0..count-1: the same parts every run, and every
source of the dataset represented) as
OUT/val-NNNN.obj with the sample's positions and faces only (no UVs, no
normals), plus OUT/index.jsonl naming the sample id behind each file.

These are the inputs of the `seamgen batch` throughput measurement:

    /usr/bin/python3 bench/export_val_parts.py --dataset data/dataset --out /tmp/batch-val --count 200
    seamgen batch /tmp/batch-val --out /tmp/batch-val-out-j1 --jobs 1 --greedy
"""
import argparse
import glob
import json
import os
import sys


def evenly_spaced(dataset, split, count):
    """(total, samples): the `split` parts of `dataset` (samples-*.jsonl,
    files in sorted order, lines in file order), `count` of them evenly
    spaced (part i * total // count for i = 0..count-1), parsed. Two passes
    over the raw lines; only the chosen ones are parsed."""
    shards = sorted(glob.glob(os.path.join(dataset, "samples-*.jsonl")))
    if not shards:
        sys.exit(f"export_val_parts: no samples-*.jsonl in {dataset}")

    def split_lines():
        for shard in shards:
            with open(shard) as f:
                for line in f:
                    # Cheap pre-filter on the raw line; the parsed field decides.
                    if f'"split":"{split}"' in line or f'"split": "{split}"' in line:
                        yield line

    total = sum(1 for _ in split_lines())
    count = min(count, total)
    wanted = {i * total // count for i in range(count)} if count else set()
    chosen = []
    for i, line in enumerate(split_lines()):
        if i in wanted:
            s = json.loads(line)
            if s.get("split") == split:
                chosen.append(s)
    return total, chosen


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dataset", default="data/dataset", help="folder with samples-*.jsonl")
    ap.add_argument("--out", default="/tmp/batch-val", help="folder for the OBJ files (created)")
    ap.add_argument("--count", type=int, default=200, help="number of validation parts to export")
    ap.add_argument("--split", default="val", help="which split to export")
    args = ap.parse_args()

    total, chosen = evenly_spaced(args.dataset, args.split, args.count)
    os.makedirs(args.out, exist_ok=True)
    n = 0
    tris = 0
    with open(os.path.join(args.out, "index.jsonl"), "w") as index:
        for s in chosen:
            name = f"val-{n:04d}.obj"
            with open(os.path.join(args.out, name), "w") as obj:
                obj.write(f"# {s['id']}\n")
                for x, y, z in s["positions"]:
                    obj.write(f"v {x:.9g} {y:.9g} {z:.9g}\n")
                for face in s["faces"]:
                    obj.write("f " + " ".join(str(v + 1) for v in face) + "\n")
            index.write(json.dumps({"file": name, "id": s["id"], "source": s.get("source"),
                                    "triangles": len(s["faces"]), "vertices": len(s["positions"])}) + "\n")
            tris += len(s["faces"])
            n += 1
    print(f"export_val_parts: {n} of {total} {args.split} parts ({tris} triangles) -> {args.out}")
    if n < args.count:
        print(f"export_val_parts: only {n} of the {args.count} asked for exist", file=sys.stderr)


if __name__ == "__main__":
    main()
