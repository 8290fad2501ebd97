#!/usr/bin/env python3
"""Whole-process time of `seamgen cut` against `seamgen cut --candidates K`,
for one or two builds side by side (alternating per part, ROUNDS rounds,
medians per part).

    /usr/bin/python3 bench/candidates_time.py --bin OLD/seamgen --bin NEW/seamgen PART.obj...

Prints each configuration's median and sum, then per build the per-part
ratio K / one (median, p90) and, with two builds, the second's time over the
first's at K.
"""
import argparse
import statistics
import subprocess
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", action="append", required=True, help="a seamgen binary (once or twice)")
    ap.add_argument("--candidates", type=int, default=8)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default="/tmp/candidates_time.obj")
    ap.add_argument("parts", nargs="+")
    a = ap.parse_args()
    cfgs = [(b, x) for b in a.bin for x in ([], ["--candidates", str(a.candidates)])]
    res = [[] for _ in cfgs]
    for f in a.parts:
        ts = [[] for _ in cfgs]
        for _ in range(a.rounds):
            for i, (b, x) in enumerate(cfgs):
                t = time.perf_counter()
                subprocess.run([b, "cut", f, "-o", a.out, "--threads", "1", "-q"] + x,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
                ts[i].append(time.perf_counter() - t)
        for i in range(len(cfgs)):
            res[i].append(statistics.median(ts[i]))

    def ratio(i, j, name):
        r = sorted(y / x for x, y in zip(res[i], res[j]))
        print(f"{name}: median {statistics.median(r):.2f} p90 {r[int(0.9 * len(r))]:.2f}")

    for i, (b, x) in enumerate(cfgs):
        print(b, " ".join(x) or "(one)", f"median ms {1000 * statistics.median(res[i]):.1f}",
              f"sum s {sum(res[i]):.2f}")
    for k, b in enumerate(a.bin):
        ratio(2 * k, 2 * k + 1, f"{b}: K {a.candidates} / one")
    if len(a.bin) == 2:
        ratio(1, 3, f"K {a.candidates}: second / first")


if __name__ == "__main__":
    main()
