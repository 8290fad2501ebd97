"""seamgen's atlas against xatlas and Blender's unwrappers, side by side.

    /usr/bin/python3 bench/atlas_baselines.py --xatlas-src DIR [--seamgen build/seamgen]
        [--parts DIR] [--n 128] [--work /tmp/atlas_baselines] [--variants "" "--foo 1"]

DIR (--xatlas-src) holds xatlas.h and xatlas.cpp (github.com/jpcy/xatlas,
source/xatlas/; not part of seamgen, never copied into it); the driver
bench/xatlas_driver.cc is built against them. --parts is a folder of OBJ
meshes, searched recursively (default: the validation parts, exported from data/dataset by
bench/export_val_obj.py into WORK/parts); --n of them, evenly spread, are
unwrapped by:

  seamgen        `seamgen cut IN -o OUT --threads 1` plus each --variants entry
  xatlas         xatlas defaults (its atlas rectangle scaled into [0,1]², aspect kept)
  xatlas 1024 bf xatlas packed into a 1024² atlas, padding 2, brute-force packing
  Blender Smart  Smart UV Project, 66°, island margin 0.005 (bench/blender_uv.py)
  Blender ABF    the Smart islands as seams, Unwrap Angle Based (ABF++), Pack Islands

(Blender is skipped when `blender` is not on PATH.) Every output is measured
by `seamgen eval --json --per-chart`. Printed per unwrapper: charts median
and mean, parts whose every chart is a disk, angle preservation, area
distortion, convexity, jaggedness, the share of thin charts (compactness under
0.1; called "combs < 0.1" in tables before 2026-12-25's strip straightening), the
share of combs (thin charts that are no straight strip: `seamgen eval`'s comb_share),
utilisation of [0,1]², parts whose UV bounding box leaves a band of
the square empty (a side under 0.9), parts valid as written, and the median
ms per part: whole process for seamgen and xatlas, Blender's operators alone.
"""

import argparse
import concurrent.futures as cf
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def run(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    return time.perf_counter() - t, p.returncode, p.stderr


def evaluate(seamgen, path):
    if not os.path.exists(path):
        return None
    p = subprocess.run([seamgen, "eval", "--json", "--per-chart", path], capture_output=True, text=True)
    if p.returncode:
        return None
    m = json.loads(p.stdout)["metrics"]
    return m


def uv_box(path):
    lo, hi = [1e300, 1e300], [-1e300, -1e300]
    with open(path) as f:
        for line in f:
            if line.startswith("vt "):
                u, v = map(float, line.split()[1:3])
                lo = [min(lo[0], u), min(lo[1], v)]
                hi = [max(hi[0], u), max(hi[1], v)]
    return hi[0] - lo[0], hi[1] - lo[1]


def summary(name, rows, ms):
    ok = [r for r in rows if r is not None]
    if not ok:
        return "| %s | no output |" % name
    charts = [m["charts"] for m, _ in ok]
    comps = [c["compactness"] for m, _ in ok for c in m["per_chart"]]
    combs = sum(m["comb_charts"] for m, _ in ok)
    mean = lambda k: statistics.mean(m[k] for m, _ in ok)
    disks = sum(m["validity"]["non_disk_charts"] == 0 for m, _ in ok)
    valid = sum(bool(m["validity"]["valid"]) for m, _ in ok)
    band = sum(min(box) < 0.9 for _, box in ok)
    return ("| %s | %g | %.2f | %d | %.4f | %.4f | %.3f | %.4f | %.1f %% | %.1f %% | %.3f | %d | %d/%d | %s |" %
            (name, statistics.median(charts), statistics.mean(charts), disks, mean("angle_preservation"),
             mean("distortion"), mean("convexity"), mean("jaggedness"),
             100 * sum(c < 0.1 for c in comps) / max(1, len(comps)), 100 * combs / max(1, len(comps)),
             mean("utilisation"), band, valid, len(rows),
             "%.1f" % (1000 * statistics.median(ms)) if ms else "-"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--xatlas-src", required=True)
    ap.add_argument("--seamgen", default=os.path.join(ROOT, "build", "seamgen"))
    ap.add_argument("--parts", default=None)
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--work", default="/tmp/atlas_baselines")
    ap.add_argument("--variants", nargs="*", default=[""])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-blender", action="store_true")
    ap.add_argument("--seamgen-only", action="store_true", help="only the seamgen variants (no xatlas, no Blender)")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    driver = os.path.join(a.work, "xatlas_driver")
    src = os.path.join(HERE, "xatlas_driver.cc")
    if not os.path.exists(driver) or os.path.getmtime(src) > os.path.getmtime(driver):
        subprocess.check_call(["g++", "-O2", "-std=c++17", "-I" + a.xatlas_src, src,
                               os.path.join(a.xatlas_src, "xatlas.cpp"), "-o", driver, "-lpthread"])
    parts_dir = a.parts or os.path.join(a.work, "parts")
    if a.parts is None and not os.path.exists(os.path.join(parts_dir, "index.jsonl")):
        subprocess.check_call([sys.executable, os.path.join(HERE, "export_val_obj.py"), "--out", parts_dir],
                              stdout=subprocess.DEVNULL)
    files = sorted(os.path.relpath(os.path.join(d, f), parts_dir)
                   for d, _, fs in os.walk(parts_dir) for f in fs if f.lower().endswith(".obj"))
    step = max(1, len(files) // a.n)
    files = files[::step][:a.n]
    names = ["%04d" % i for i in range(len(files))]
    src_of = {n: os.path.join(parts_dir, f) for n, f in zip(names, files)}

    tools = []  # (label, output prefix, command maker)
    for i, v in enumerate(a.variants):
        tools.append(("seamgen " + (v or "default"), "s%d" % i,
                      lambda inp, out, v=v: [a.seamgen, "cut", inp, "-o", out, "--threads", "1", "-q"] + v.split()))
    if not a.seamgen_only:
        tools.append(("xatlas defaults", "xd", lambda inp, out: [driver, inp, out]))
        tools.append(("xatlas 1024² pad 2 brute force", "xb",
                      lambda inp, out: [driver, inp, out, "--resolution", "1024", "--padding", "2", "--brute-force"]))
    out_of = lambda prefix, n: os.path.join(a.work, "%s_%s.obj" % (prefix, n))
    ms = {}
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        for label, prefix, make in tools:
            futs = {n: ex.submit(run, make(src_of[n], out_of(prefix, n))) for n in names}
            ms[prefix] = [f.result()[0] for f in futs.values() if f.result()[1] == 0]
    blender = shutil.which("blender") and not a.no_blender and not a.seamgen_only
    if blender:
        lst = os.path.join(a.work, "blender_list.txt")
        with open(lst, "w") as f:
            f.write("".join("%s\t%s\n" % (n, src_of[n]) for n in names))
        bdir = os.path.join(a.work, "blender")
        p = subprocess.run(["blender", "-b", "--factory-startup", "-noaudio", "--python",
                            os.path.join(HERE, "blender_uv.py"), "--", lst, bdir], capture_output=True, text=True)
        ms["bs"], ms["ba"] = [], []
        for line in p.stdout.splitlines():
            w = line.split()
            if w and w[0] == "ms":
                ms["bs"].append(float(w[2]) / 1000)
                ms["ba"].append(float(w[3]) / 1000)
        for n in names:
            for pre, b in (("bs", "smart"), ("ba", "abf")):
                path = os.path.join(bdir, "%s_%s.obj" % (b, n))
                if os.path.exists(path):
                    shutil.copyfile(path, out_of(pre, n))
        tools += [("Blender Smart UV", "bs", None), ("Blender Smart + ABF++", "ba", None)]

    print("%d parts from %s; seamgen %s; %s" % (len(names), parts_dir, a.seamgen, time.strftime("%Y-%m-%d")))
    print()
    print("| unwrapper | charts median | charts mean | all disks | angle pres. | distortion | convexity | "
          "jaggedness | thin < 0.1 | combs | utilisation | band empty | valid | ms/part |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        for label, prefix, _ in tools:
            paths = [out_of(prefix, n) for n in names]
            metrics = list(ex.map(lambda p: evaluate(a.seamgen, p), paths))
            rows = [(m, uv_box(p)) if m is not None else None for m, p in zip(metrics, paths)]
            print(summary(label, rows, ms.get(prefix)), flush=True)


if __name__ == "__main__":
    main()
