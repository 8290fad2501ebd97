"""Atlas metrics of whole meshes, two seamgen builds side by side.

    /usr/bin/python3 bench/quaternius_atlas.py OLD_SEAMGEN NEW_SEAMGEN [--dir DIR]

Cuts every OBJ under DIR (default ../shared/data/quaternius-cc0, the
Quaternius props read in place) whole with each binary (`seamgen cut
--threads 1 --report`, the embedded model's seams) and prints, per binary,
the means over the files of the report's metrics, the stretch splits and the
cuts they added, validity and the median process time; then how many files
got fewer / as many / more charts with the second binary.
"""

import argparse
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cut(exe, path, tmp):
    out, rep = os.path.join(tmp, "out.obj"), os.path.join(tmp, "report.json")
    t0 = time.perf_counter()
    subprocess.run([exe, "cut", path, "-o", out, "--report", rep, "--threads", "1", "-q"], check=True)
    wall = time.perf_counter() - t0
    with open(rep) as f:
        j = json.load(f)
    m = j["metrics"]
    return dict(tris=m["triangles"], charts=m["charts"], distortion=m["distortion"],
                angle=m["angle_preservation"], compactness=m["compactness"], jaggedness=m["jaggedness"],
                utilisation=m["utilisation"], splits=j["atlas"]["split_charts"],
                stretch_edges=j["atlas"]["added_stretch_edges"], valid=m["validity"]["valid"], wall=wall)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("binaries", nargs=2)
    ap.add_argument("--dir", default=os.path.join(os.path.dirname(ROOT), "shared", "data", "quaternius-cc0"))
    a = ap.parse_args(argv)
    files = sorted(glob.glob(os.path.join(a.dir, "**", "*.obj"), recursive=True))
    if not files:
        print(f"no OBJ files under {a.dir}", file=sys.stderr)
        return 1
    rows = {b: [] for b in a.binaries}
    with tempfile.TemporaryDirectory(prefix="seamgen-atlas-") as tmp:
        for path in files:
            for b in a.binaries:  # alternating, so machine noise hits both
                rows[b].append(cut(b, path, tmp))
    for b, rs in rows.items():
        mean = lambda k: sum(r[k] for r in rs) / len(rs)
        print(f"{b}: {len(rs)} files, {sum(r['tris'] for r in rs)} triangles; charts {mean('charts'):.1f}, "
              f"distortion {mean('distortion'):.4f}, angle preservation {mean('angle'):.4f}, "
              f"compactness {mean('compactness'):.3f}, jaggedness {mean('jaggedness'):.4f}, "
              f"utilisation {mean('utilisation'):.3f}; splits {sum(r['splits'] for r in rs)}, "
              f"stretch edges {sum(r['stretch_edges'] for r in rs)}; valid {sum(r['valid'] for r in rs)}/{len(rs)}; "
              f"median wall {statistics.median(r['wall'] for r in rs):.3f} s")
    x, y = rows[a.binaries[0]], rows[a.binaries[1]]
    print("files with fewer / as many / more charts (second against first): "
          f"{sum(q['charts'] < p['charts'] for p, q in zip(x, y))} / "
          f"{sum(q['charts'] == p['charts'] for p, q in zip(x, y))} / "
          f"{sum(q['charts'] > p['charts'] for p, q in zip(x, y))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
