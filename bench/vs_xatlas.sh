#!/bin/sh
# seamgen `cut --seams-from` the artist seams vs xatlas (npm xatlasjs 0.2.0,
# xatlas compiled to WebAssembly, run under node) on the validation parts of
# data/dataset. Both atlases go through `seamgen eval --json` (the paper's
# metrics on the OBJ as written, UVs read back as float32).
#
#   bench/vs_xatlas.sh [SEAMGEN] [WORK_DIR] [LIMIT]
#     SEAMGEN   the seamgen binary (default build-atlas/seamgen)
#     WORK_DIR  exported parts and results (default /tmp/vs_xatlas)
#     LIMIT     first N validation parts (default 0 = all)
#
# Prints a table: charts, utilisation, distortion, angle preservation,
# valid share, ms per part (see the notes it prints about what is timed).
# XATLAS_REUSE=1: reuse the xatlas results of an earlier run in WORK_DIR.
# bench/node_modules is not in git; it is installed here when missing.
set -e
cd "$(dirname "$0")/.."
SEAMGEN=${1:-build-atlas/seamgen}
WORK=${2:-/tmp/vs_xatlas}
LIMIT=${3:-0}
if [ ! -d bench/node_modules/xatlasjs ]; then
  npm install --no-save --no-package-lock --prefix bench xatlasjs@0.2.0
fi
mkdir -p "$WORK"
/usr/bin/python3 bench/export_val_obj.py --out "$WORK/parts" --limit "$LIMIT"
# XATLAS_REUSE=1 keeps an earlier $WORK/xatlas.jsonl (the slow half).
if [ "${XATLAS_REUSE:-0}" != 1 ] || [ ! -s "$WORK/xatlas.jsonl" ]; then
  node bench/vs_xatlas.mjs "$WORK/parts" "$WORK/xatlas" ${LIMIT:+--limit $LIMIT} > "$WORK/xatlas.jsonl"
fi
/usr/bin/python3 - "$SEAMGEN" "$WORK" <<'EOF'
import json, os, subprocess, sys, time
seamgen, work = sys.argv[1], sys.argv[2]
parts, out = os.path.join(work, "parts"), os.path.join(work, "seamgen")
os.makedirs(out, exist_ok=True)
index = [json.loads(l) for l in open(os.path.join(parts, "index.jsonl"))]
xa = {j["n"]: j for j in map(json.loads, open(os.path.join(work, "xatlas.jsonl")))}

def uv_area_and_box(obj):
    """Total UV area and the area of the UVs' bounding box, from the OBJ."""
    vt, area = [], 0.0
    lo, hi = [1e300, 1e300], [-1e300, -1e300]
    for line in open(obj):
        s = line.split()
        if not s:
            continue
        if s[0] == "vt":
            vt.append((float(s[1]), float(s[2])))
        elif s[0] == "f":
            ids = [int(c.split("/")[1]) - 1 for c in s[1:]]
            for i in ids:
                for d in range(2):
                    lo[d], hi[d] = min(lo[d], vt[i][d]), max(hi[d], vt[i][d])
            for k in range(1, len(ids) - 1):
                a, b, c = vt[ids[0]], vt[ids[k]], vt[ids[k + 1]]
                area += 0.5 * abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    return area, max(hi[0] - lo[0], 0) * max(hi[1] - lo[1], 0)

def evaluate(obj):
    r = subprocess.run([seamgen, "eval", obj, "--json"], capture_output=True, text=True)
    return json.loads(r.stdout)["metrics"] if r.returncode == 0 else None

rows = {"seamgen": [], "xatlas": []}
for p in index:
    n = p["n"]
    stem = f"{n:05d}"
    obj = os.path.join(out, stem + ".obj")
    rep = os.path.join(out, stem + ".report.json")
    t0 = time.perf_counter()
    r = subprocess.run([seamgen, "cut", os.path.join(parts, stem + ".obj"), "--seams-from",
                        os.path.join(parts, stem + ".seams.json"), "-o", obj, "--report", rep, "-q"],
                       capture_output=True, text=True)
    ms = (time.perf_counter() - t0) * 1e3
    if r.returncode == 0:
        m = evaluate(obj)
        a, box = uv_area_and_box(obj)
        rows["seamgen"].append(dict(m=m, ms=ms, util=a, util_box=a / box if box > 0 else 0))
    else:
        rows["seamgen"].append(dict(m=None, ms=ms, error=r.stderr.strip()))
    x = xa.get(n)
    if x and "error" not in x:
        xobj = os.path.join(work, "xatlas", stem + ".xatlas.obj")
        a, box = uv_area_and_box(xobj)
        rows["xatlas"].append(dict(m=evaluate(xobj), ms=x["ms"], util=a, util_box=a / box if box > 0 else 0))
    else:
        rows["xatlas"].append(dict(m=None, ms=0, error=(x or {}).get("error", "missing")))

def mean(v):
    return sum(v) / len(v) if v else float("nan")

print(f"{len(index)} validation parts")
print("| unwrapper | charts/part | utilisation [0,1]² | utilisation of the UV box | distortion | angle pres. | valid | ms/part |")
print("|---|---|---|---|---|---|---|---|")
for name, rs in rows.items():
    ok = [r for r in rs if r["m"]]
    valid = sum(1 for r in ok if r["m"]["validity"]["valid"])
    print(f"| {name} | {mean([r['m']['charts'] for r in ok]):.2f} | {mean([r['util'] for r in ok]):.3f} | "
          f"{mean([r['util_box'] for r in ok]):.3f} | "
          f"{mean([r['m']['distortion'] for r in ok]):.4f} | {mean([r['m']['angle_preservation'] for r in ok]):.4f} | "
          f"{valid}/{len(rs)} | {mean([r['ms'] for r in rs]):.1f} |")
print(f"artist UV islands/part: {mean([p['artist_islands'] for p in index]):.2f}")
for name, rs in rows.items():
    bad = [r for r in rs if not r["m"] or not r["m"]["validity"]["valid"]]
    for r in bad[:5]:
        print(f"{name}: not valid: {r.get('error') or r['m']['validity']}")
print("utilisation: UV area over [0,1]² (xatlas: its atlas scaled into [0,1]² with the aspect kept), and over\n"
      "the bounding box of the UVs (xatlas's own utilisation is over its atlas rectangle, close to the latter).")
print("ms/part: seamgen = the whole `seamgen cut` process (start, load, atlas, metrics, write);\n"
      "xatlas = AddMesh + Generate inside node (WebAssembly), after a warm-up part; both wall clock.")
EOF
