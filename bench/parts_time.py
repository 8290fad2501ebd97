#!/usr/bin/env python3
"""Whole-process `seamgen cut` time of two or more builds, part by part, side by side.

    /usr/bin/python3 bench/parts_time.py --bin OLD/seamgen --bin NEW/seamgen
        [--cmd 'CMD {part} {out}'] [--parts DIR | --dir DIR] [--n 128] [--rounds 5]
        [--between 'CMD {part}'] [--drop-caches]

Cuts N validation parts (DIR/index.jsonl and DIR/NNNNN.obj as bench/export_val_obj.py
writes them; default /tmp/vs_xatlas_native/parts, which bench/vs_xatlas_native.sh
makes) with every binary in turn, ROUNDS rounds per part (`cut PART -o OUT
--threads 1 -q`), and prints each binary's median over the parts of its per-part
median, and each one's per-part time ratio to the first one (median, p10, p90);
then each one's mean and p90 over every run.
--cmd times any other command the same way ({part}: the input, {out}: an output
OBJ path), e.g. bench/vs_xatlas_native.sh's xatlas driver: '/tmp/vs_xatlas_native/
xatlas_driver {part} {out}'. --dir cuts every OBJ under DIR instead (e.g. ../shared/data/quaternius-cc0, whole
meshes).

--between runs a command before every timed cut ({part} = the part's OBJ), e.g.
the xatlas driver of bench/vs_xatlas_native.sh, as that script interleaves the
two tools: a process that ran just before changes what the next one finds in
the caches. --drop-caches drops the page cache first (root) and reads every
binary once, so that each is cached the same way (a binary just written by
the linker and a copy of it do not run equally fast).
"""
import argparse
import glob
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    # Both into one list, in command-line order (the first is the reference).
    ap.add_argument("--bin", dest="entries", action="append", type=lambda b: ("bin", b), default=[])
    ap.add_argument("--cmd", dest="entries", action="append", type=lambda c: ("cmd", c))
    ap.add_argument("--parts", default="/tmp/vs_xatlas_native/parts")
    ap.add_argument("--dir", default="")
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--between", default="")
    ap.add_argument("--drop-caches", action="store_true")
    a = ap.parse_args()
    # Each entry: its name and its command line template.
    entries = [(v, [v, "cut", "{part}", "-o", "{out}", "--threads", "1", "-q"] if kind == "bin" else shlex.split(v))
               for kind, v in a.entries]
    if not entries:
        ap.error("nothing to time: give --bin or --cmd")
    if a.dir:
        parts = sorted(glob.glob(os.path.join(a.dir, "**", "*.obj"), recursive=True))
    else:
        index = [json.loads(l) for l in open(os.path.join(a.parts, "index.jsonl"))]
        step = max(1, len(index) // a.n)
        parts = [os.path.join(a.parts, "%05d.obj" % index[i]["n"]) for i in range(0, len(index), step)][: a.n]
    if a.drop_caches:
        subprocess.run(["sync"], check=True)
        with open("/proc/sys/vm/drop_caches", "w") as f:
            f.write("3\n")
        for b in [cmd[0] for _, cmd in entries]:
            with open(b, "rb") as f:
                while f.read(1 << 20):
                    pass
    per = {name: [] for name, _ in entries}
    every = {name: [] for name, _ in entries}  # every run, for the means
    with tempfile.TemporaryDirectory(prefix="seamgen-parts-time-") as tmp:
        out = os.path.join(tmp, "out.obj")
        for part in parts:
            ts = {name: [] for name, _ in entries}
            for _ in range(a.rounds):
                for name, cmd in entries:
                    if a.between:
                        subprocess.run(shlex.split(a.between.replace("{part}", part)), cwd=tmp,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                    argv = [x.replace("{part}", part).replace("{out}", out) for x in cmd]
                    t = time.perf_counter()
                    r = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                    ts[name].append(time.perf_counter() - t)
                    if r.returncode != 0:
                        print(f"{name}: exit {r.returncode} on {part}", file=sys.stderr)
            for name, _ in entries:
                per[name].append(statistics.median(ts[name]))
                every[name] += ts[name]
    q = lambda v, f: v[min(len(v) - 1, int(f * len(v)))]
    print(f"{len(parts)} meshes, {a.rounds} rounds each, the commands alternating"
          + (f", `{a.between}` before every cut" if a.between else ""))
    base = per[entries[0][0]]
    for name, _ in entries:
        r = sorted(x / y for x, y in zip(per[name], base))
        print(f"{1000 * statistics.median(per[name]):7.2f} ms  ratio to the first: median {statistics.median(r):.3f}"
              f"  p10 {q(r, 0.1):.3f}  p90 {q(r, 0.9):.3f}  {name}")
    # Per-part medians hide what happens in a few runs of every part (a
    # process that lands badly); the mean over every run shows it.
    for name, _ in entries:
        v = sorted(every[name])
        print(f"  every run: mean {1000 * statistics.mean(v):.2f} ms, p90 {1000 * q(v, 0.9):.2f} ms  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
