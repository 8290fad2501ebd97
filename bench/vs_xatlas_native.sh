#!/bin/sh
# Whole-process time of `seamgen cut PART.obj -o OUT.obj --threads 1` (the
# default model's seams, then the atlas) against native xatlas with its
# default options (bench/xatlas_driver.cc: read OBJ, AddMesh, Generate, write
# OBJ), on validation parts of data/dataset, run alternately in one script
# (the machine is noisy), then both outputs through `seamgen eval --json`.
#
#   bench/vs_xatlas_native.sh XATLAS_SRC [SEAMGEN] [N] [WORK_DIR]
#     XATLAS_SRC  a folder with xatlas.h and xatlas.cpp (github.com/jpcy/xatlas,
#                 source/xatlas/; not part of seamgen and never copied into it)
#     SEAMGEN     the seamgen binary (default build/seamgen)
#     N           parts, spread evenly over the validation split (default 128)
#     WORK_DIR    scratch (default /tmp/vs_xatlas_native)
#
# Prints per-part ratio percentiles (seamgen time / xatlas time), medians of
# each, and the atlas quality of both. As root it drops the page cache first
# and reads both binaries once (see below).
set -e
cd "$(dirname "$0")/.."
XSRC=${1:?usage: bench/vs_xatlas_native.sh XATLAS_SRC [SEAMGEN] [N] [WORK_DIR]}
SEAMGEN=${2:-build/seamgen}
N=${3:-128}
WORK=${4:-/tmp/vs_xatlas_native}
mkdir -p "$WORK"
if [ ! -x "$WORK/xatlas_driver" ] || [ bench/xatlas_driver.cc -nt "$WORK/xatlas_driver" ]; then
  g++ -O2 -std=c++17 -I"$XSRC" bench/xatlas_driver.cc "$XSRC/xatlas.cpp" -o "$WORK/xatlas_driver" -lpthread
fi
[ -s "$WORK/parts/index.jsonl" ] || /usr/bin/python3 bench/export_val_obj.py --out "$WORK/parts" > /dev/null
# A binary just written by the linker and one read back from disk do not run
# equally fast: where allowed (root), drop the page cache and read both tools
# once, so that two builds compared in separate runs start alike.
if sync 2>/dev/null && (echo 3 > /proc/sys/vm/drop_caches) 2>/dev/null; then
  cat "$SEAMGEN" "$WORK/xatlas_driver" > /dev/null
else
  echo "note: the page cache was not dropped (not root): timings depend on how each binary was cached" >&2
fi
/usr/bin/python3 - "$SEAMGEN" "$WORK" "$N" <<'PY'
import json, os, statistics, subprocess, sys, time
seamgen, work, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
index = [json.loads(l) for l in open(os.path.join(work, "parts", "index.jsonl"))]
step = max(1, len(index) // n)
parts = [index[i] for i in range(0, len(index), step)][:n]
xa = os.path.join(work, "xatlas_driver")
def run(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t, p.returncode
ts, tx, fails = {}, {}, {"seamgen": 0, "xatlas": 0}
for rnd in range(3):
    for j in parts:
        src = os.path.join(work, "parts", "%05d.obj" % j["n"])
        a = run([seamgen, "cut", src, "-o", os.path.join(work, "s_%05d.obj" % j["n"]), "--threads", "1"])
        b = run([xa, src, os.path.join(work, "x_%05d.obj" % j["n"])])
        ts.setdefault(j["n"], []).append(a[0]); tx.setdefault(j["n"], []).append(b[0])
        if rnd == 0:
            fails["seamgen"] += a[1] != 0; fails["xatlas"] += b[1] != 0
ratios = sorted(statistics.median(ts[k]) / statistics.median(tx[k]) for k in ts)
q = lambda v, f: v[min(len(v) - 1, int(f * len(v)))]
ms = lambda d: 1000 * statistics.median(statistics.median(v) for v in d.values())
print(f"{len(parts)} parts, median {statistics.median(j['triangles'] for j in parts)} triangles; 3 alternating rounds, per-part medians")
print(f"whole process: seamgen {ms(ts):.1f} ms, xatlas {ms(tx):.1f} ms (medians over parts)")
print(f"ratio seamgen/xatlas: p10 {q(ratios, 0.1):.2f}  median {statistics.median(ratios):.2f}  p90 {q(ratios, 0.9):.2f}")
print(f"failed runs: {fails}")
def quality(prefix):
    charts, valid, dist, ang = [], 0, [], []
    for j in parts:
        out = os.path.join(work, "%s_%05d.obj" % (prefix, j["n"]))
        p = subprocess.run([seamgen, "eval", "--json", out], capture_output=True, text=True)
        if p.returncode: continue
        m = json.loads(p.stdout)["metrics"]
        charts.append(m["charts"]); dist.append(m["distortion"]); ang.append(m["angle_preservation"])
        valid += bool(m["validity"]["valid"])
    return f"charts median {statistics.median(charts)}, distortion mean {statistics.mean(dist):.4f}, angle preservation mean {statistics.mean(ang):.4f}, valid {valid}/{len(parts)}"
print("seamgen:", quality("s"))
print("xatlas: ", quality("x"))
PY
