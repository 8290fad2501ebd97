#!/usr/bin/env python3
"""Export the validation parts of data/dataset as OBJ files plus their artist
seams, for running `seamgen cut --seams-from` and other unwrappers on them.

Reads data/dataset/samples-*.jsonl (read-only, in file order) and, for every
line with split "val", writes into OUT:
  NNNNN.obj         `v x y z` (17 significant digits) and `f a b c` (1-based)
  NNNNN.seams.json  {"chains": [[v, ...], ...]}, input vertex ids, from the
                    line's tokens (token v + 2 is vertex v; 0 ends a chain,
                    1 ends the sequence)
  index.jsonl       one line per part: n, id, triangles, artist islands

  /usr/bin/python3 bench/export_val_obj.py --out /tmp/val_obj [--limit N] [--match TEXT]
"""
import argparse
import glob
import json
import os
import sys

EOC, EOS, VERTEX = 0, 1, 2


def chains_of(tokens):
    chains, cur = [], []
    for t in tokens:
        if t < VERTEX:
            if len(cur) >= 2:
                chains.append(cur)
            cur = []
            if t == EOS:
                break
            continue
        cur.append(t - VERTEX)
    if len(cur) >= 2:
        chains.append(cur)
    return chains


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dataset", default="data/dataset")
    ap.add_argument("--out", required=True)
    ap.add_argument("--limit", type=int, default=0, help="at most this many parts (0 = all)")
    ap.add_argument("--match", default="", help="only parts whose id contains this text")
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.dataset, "samples-*.jsonl")))
    if not files:
        sys.exit(f"export_val_obj: no samples-*.jsonl in {a.dataset}")
    os.makedirs(a.out, exist_ok=True)
    n = 0
    with open(os.path.join(a.out, "index.jsonl"), "w") as index:
        for path in files:
            with open(path) as f:
                for line in f:
                    if '"val"' not in line:
                        continue
                    j = json.loads(line)
                    if j.get("split") != "val" or a.match not in j.get("id", ""):
                        continue
                    stem = os.path.join(a.out, f"{n:05d}")
                    with open(stem + ".obj", "w") as o:
                        o.write(f"# {j.get('id', '')}\n")
                        for p in j["positions"]:
                            o.write("v %.17g %.17g %.17g\n" % tuple(p))
                        for t in j["faces"]:
                            o.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))
                    with open(stem + ".seams.json", "w") as o:
                        json.dump({"chains": chains_of(j["tokens"])}, o)
                    index.write(json.dumps({"n": n, "id": j.get("id", ""), "triangles": len(j["faces"]),
                                            "artist_islands": j.get("n_uv_islands", 0)}) + "\n")
                    n += 1
                    if a.limit and n >= a.limit:
                        break
            if a.limit and n >= a.limit:
                break
    print(f"export_val_obj: {n} validation parts -> {a.out}")


if __name__ == "__main__":
    main()
