#!/usr/bin/python3
"""seamgen dataset build, first half: fetch, unpack, convert, manifest.

For each game-art source (Debian packages 0ad-data, megaglest-data,
supertuxkart-data, ufoai-data, nexuiz-data, openclonk-data):

  1. `apt-get download PKG` into data/debs/          (marker data/debs/PKG.downloaded)
  2. `dpkg -x` into data/pkgs/PKG/                   (marker data/pkgs/PKG.extracted)
  3. find the meshes and convert each to data/raw/SOURCE/<path>.obj with
     per-corner UVs (v, vt, f v/vt; the file's own vertex split, all
     submeshes of a file in one OBJ); per-file results are appended to
     data/raw/SOURCE.results.jsonl, so an interrupted run resumes where it
     stopped, and data/raw/SOURCE.done marks a finished source.

The Quaternius CC0 OBJs (--quaternius, default ../shared/data/quaternius-cc0
from the repository root) are referenced in place.  Then
data/raw/manifest.jsonl gets one line per converted mesh, with the
train/validation split by asset family (trainer/data/val_families.txt when
present).  Then `seamgen-dataset --manifest data/raw/manifest.jsonl --out
data/dataset` (binary build/seamgen-dataset, next to build/seamgen) builds
the samples, and
trainer/data/dataset_stats.py writes trainer/data/STATS.md and
trainer/data/sampling_weights.json from them.

Usage: /usr/bin/python3 trainer/data/build_dataset.py [--sources a,b]
       [--jobs 2] [--force SOURCE] [--write-split] [--seamgen-dataset PATH]
Progress goes to stderr.
"""

import argparse
import collections
import hashlib
import json
import multiprocessing
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import zipfile

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if REPO not in sys.path:
    sys.path.insert(0, REPO)

from trainer.data import families as fam  # noqa: E402
from trainer.data.objio import read_obj, write_obj  # noqa: E402
from trainer.data.readers import FormatError  # noqa: E402
from trainer.data.readers import c4group  # noqa: E402
from trainer.data.readers.g3d import G3DVersionError, read_g3d  # noqa: E402
from trainer.data.readers.md2 import read_md2  # noqa: E402
from trainer.data.readers.pmd import read_pmd  # noqa: E402
from trainer.data.readers.spm import read_spm  # noqa: E402

# Bump when the conversion changes so that old per-file results are redone.
CONVERT_VERSION = 1

SOURCES = [
    # source, package, default licence
    ("0ad", "0ad-data", "CC-BY-SA-3.0"),
    ("megaglest", "megaglest-data", "CC-BY-SA-3.0"),
    ("supertuxkart", "supertuxkart-data", "CC-BY-SA-3.0"),
    ("ufoai", "ufoai-data", "GPL-2+"),
    ("nexuiz", "nexuiz-data", "GPL-2+"),
    ("openclonk", "openclonk-data", "ISC"),
]
PKG = {s: p for s, p, _ in SOURCES}
DEFAULT_LICENCE = {s: l for s, _, l in SOURCES}
ALL_SOURCES = [s for s, _, _ in SOURCES] + ["quaternius"]

GAME_ROOT = {
    "0ad": "usr/share/games/0ad",
    "megaglest": "usr/share/games/megaglest",
    "supertuxkart": "usr/share/games/supertuxkart",
    "ufoai": "usr/share/games/ufoai",
    "nexuiz": "usr/share/games/nexuiz",
    "openclonk": "usr/share/games/openclonk",
}
ARCHIVE_SEP = "!"   # source_file of an archive member: ARCHIVE!MEMBER

ASSIMP_TIMEOUT = 120
MAGIC_EXT = {b"IDP3": ".md3", b"IDPO": ".mdl", b"IDP2": ".md2"}


def log(msg):
    sys.stderr.write("[build_dataset %s] %s\n" % (time.strftime("%H:%M:%S"), msg))
    sys.stderr.flush()


def run(cmd, **kw):
    log("$ " + " ".join(cmd))
    return subprocess.run(cmd, **kw)


# --- fetch and unpack ---------------------------------------------------------

def fetch(pkg, debs):
    os.makedirs(debs, exist_ok=True)
    marker = os.path.join(debs, pkg + ".downloaded")
    if os.path.exists(marker) and find_deb(pkg, debs):
        return find_deb(pkg, debs)
    if not find_deb(pkg, debs):
        r = run(["apt-get", "download", pkg], cwd=debs, stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            log("apt-get download %s failed (%s); running apt-get update" % (pkg, r.stderr.strip()[-300:]))
            run(["apt-get", "update"], stdout=subprocess.DEVNULL)
            r = run(["apt-get", "download", pkg], cwd=debs)
            if r.returncode != 0:
                raise SystemExit("cannot download %s" % pkg)
    deb = find_deb(pkg, debs)
    if not deb:
        raise SystemExit("no .deb for %s in %s" % (pkg, debs))
    with open(marker, "w") as fh:
        fh.write(os.path.basename(deb) + "\n")
    return deb


def find_deb(pkg, debs):
    if not os.path.isdir(debs):
        return None
    c = sorted(f for f in os.listdir(debs) if f.startswith(pkg + "_") and f.endswith(".deb"))
    return os.path.join(debs, c[-1]) if c else None


def unpack(pkg, deb, pkgs):
    dest = os.path.join(pkgs, pkg)
    marker = dest + ".extracted"
    if os.path.exists(marker):
        return dest
    if os.path.exists(dest):
        shutil.rmtree(dest)
    os.makedirs(dest)
    r = run(["dpkg", "-x", deb, dest])
    if r.returncode != 0:
        raise SystemExit("dpkg -x %s failed" % deb)
    with open(marker, "w") as fh:
        fh.write(os.path.basename(deb) + "\n")
    return dest


def ensure_assimp():
    if shutil.which("assimp"):
        return
    log("assimp not found: installing assimp-utils")
    r = run(["apt-get", "install", "-y", "assimp-utils"], stdout=subprocess.DEVNULL)
    if r.returncode != 0:
        run(["apt-get", "update"], stdout=subprocess.DEVNULL)
        r = run(["apt-get", "install", "-y", "assimp-utils"], stdout=subprocess.DEVNULL)
    if r.returncode != 0 or not shutil.which("assimp"):
        raise SystemExit("cannot install assimp-utils")


# --- discovery ----------------------------------------------------------------

def family_of(source, source_file):
    """(family, role) of a mesh from its source_file alone, so that family
    rules can change without converting again."""
    inner = source_file.split(ARCHIVE_SEP, 1)[1] if ARCHIVE_SEP in source_file else source_file
    root = GAME_ROOT.get(source, "") + "/"
    rel = source_file[len(root):] if source_file.startswith(root) else source_file
    if source == "0ad":
        return fam.family_0ad(inner), None
    if source == "megaglest":
        return fam.family_megaglest(rel), None
    if source == "supertuxkart":
        return fam.family_stk(rel), fam.stk_role(rel)
    if source == "ufoai":
        return fam.family_ufoai(inner), None
    if source == "nexuiz":
        return fam.family_nexuiz(inner), None
    if source == "openclonk":
        return fam.family_openclonk(rel.replace(ARCHIVE_SEP, "/")), None
    if source == "quaternius":
        return fam.family_quaternius(source_file), None
    raise ValueError(source)


def out_name(base, used):
    """<path without its extension>.obj, or <path>.obj when that is taken."""
    stem, ext = os.path.splitext(base)
    name = stem + ".obj"
    if name in used or ext.lower() == ".obj":
        name = base + ".obj"
    used.add(name)
    return name


def discover(source, pkgdir, work):
    """List of tasks (dicts) and discovery notes for a source."""
    root = os.path.join(pkgdir, GAME_ROOT[source])
    tasks, notes = [], collections.Counter()
    used = set()

    def add(source_file, kind, out_rel, **extra):
        family, role = family_of(source, source_file)
        t = {"source": source, "source_file": source_file, "kind": kind,
             "out_rel": out_rel, "family": family}
        if role:
            t["role"] = role
        t.update(extra)
        tasks.append(t)

    if source == "0ad":
        zpath = os.path.join(root, "mods/public/public.zip")
        with zipfile.ZipFile(zpath) as z:
            members = sorted(i.filename for i in z.infolist()
                             if i.filename.startswith("art/meshes/") and i.filename.endswith(".pmd"))
        zrel = os.path.relpath(zpath, pkgdir)
        for m in members:
            base = m[len("art/meshes/"):]
            if base.endswith(".dae.cached.pmd"):
                base = base[:-len(".dae.cached.pmd")] + ".pmd"
            add(zrel + ARCHIVE_SEP + m, "pmd", out_name(base, used),
                zip=zpath, member=m, dep5="binaries/data/mods/public/" + m)
    elif source == "megaglest":
        seen = {}
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames.sort()
            for f in sorted(filenames):
                if not f.lower().endswith(".g3d"):
                    continue
                p = os.path.join(dirpath, f)
                notes["found"] += 1
                real = os.path.realpath(p)
                if os.path.islink(p):
                    notes["symlinks"] += 1
                if not os.path.exists(real):
                    notes["broken_symlink"] += 1
                    continue
                if real in seen:
                    continue
                seen[real] = p
        for real in sorted(seen):
            rel = os.path.relpath(real, root)
            add(os.path.relpath(real, pkgdir), "g3d", out_name(rel, used),
                path=real, dep5=rel)
    elif source == "supertuxkart":
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, "data")):
            dirnames.sort()
            for f in sorted(filenames):
                if f.lower().endswith(".spm"):
                    p = os.path.join(dirpath, f)
                    rel = os.path.relpath(p, root)
                    add(os.path.relpath(p, pkgdir), "spm", out_name(rel[len("data/"):], used),
                        path=p, dep5=rel)
    elif source == "ufoai":
        zpath = os.path.join(root, "base/0models.pk3")
        with zipfile.ZipFile(zpath) as z:
            members = sorted(i.filename for i in z.infolist()
                             if i.filename.lower().endswith((".md2", ".obj")))
        zrel = os.path.relpath(zpath, pkgdir)
        for m in members:
            kind = "md2" if m.lower().endswith(".md2") else "obj"
            add(zrel + ARCHIVE_SEP + m, kind, out_name(m[len("models/"):] if m.startswith("models/") else m, used),
                zip=zpath, member=m, dep5="base/" + m)
    elif source == "nexuiz":
        zpath = os.path.join(root, "data/data.pk3")
        with zipfile.ZipFile(zpath) as z:
            members = sorted(i.filename for i in z.infolist()
                             if i.filename.lower().endswith((".md3", ".ase", ".mdl")))
        zrel = os.path.relpath(zpath, pkgdir)
        for m in members:
            add(zrel + ARCHIVE_SEP + m, "assimp", out_name(m, used),
                zip=zpath, member=m, dep5="data/" + m)
    elif source == "openclonk":
        for rel, path, patched in extract_openclonk(root, os.path.join(work, "openclonk")):
            notes["v1.41_patched"] += patched
            group = rel.split("/", 1)[0]
            add(os.path.relpath(os.path.join(root, group), pkgdir) + ARCHIVE_SEP + rel.split("/", 1)[1],
                "assimp", out_name(rel, used), path=path, dep5=None)
    notes.setdefault("found", len(tasks))
    return tasks, notes


def extract_openclonk(root, dest):
    """Pull every *.mesh (with the .skeleton and .material files beside it)
    out of the packed group files into dest, patching the
    [MeshSerializer_v1.41] header to [MeshSerializer_v1.8].  Returns
    [(path inside the groups, extracted file, patched 0/1)]."""
    index = os.path.join(dest, "index.json")
    if os.path.exists(index):
        with open(index) as fh:
            return [tuple(x) for x in json.load(fh)]
    if os.path.exists(dest):
        shutil.rmtree(dest)
    out = []
    for g in sorted(os.listdir(root)):
        gp = os.path.join(root, g)
        if not os.path.isfile(gp):
            continue
        with open(gp, "rb") as fh:
            head = fh.read(2)
        if head != c4group.MAGIC:
            continue
        try:
            raw = c4group.read_group_file(gp)
            items = list(c4group.walk(raw))
        except (FormatError, OSError, EOFError, Exception) as e:  # zlib errors too
            log("openclonk: cannot read group %s: %s" % (g, e))
            continue
        for path, data in items:
            low = path.lower()
            if not low.endswith((".mesh", ".skeleton", ".material")):
                continue
            patched = 0
            if low.endswith(".mesh"):
                old, new = b"[MeshSerializer_v1.41]", b"[MeshSerializer_v1.8]"
                i = data.find(old, 0, 64)
                if i >= 0:
                    data = data[:i] + new + data[i + len(old):]
                    patched = 1
            fp = os.path.join(dest, g, path)
            os.makedirs(os.path.dirname(fp), exist_ok=True)
            with open(fp, "wb") as fh:
                fh.write(data)
            if low.endswith(".mesh"):
                out.append((g + "/" + path, fp, patched))
    with open(index + ".tmp", "w") as fh:
        json.dump(out, fh)
    os.replace(index + ".tmp", index)
    return out


# --- conversion (worker processes) ----------------------------------------------

_ZIPS = {}


def _zip_bytes(zpath, member):
    z = _ZIPS.get(zpath)
    if z is None:
        z = _ZIPS[zpath] = zipfile.ZipFile(zpath)
    return z.read(member)


def _input_bytes(t):
    if "zip" in t:
        return _zip_bytes(t["zip"], t["member"])
    with open(t["path"], "rb") as fh:
        return fh.read()


def _assimp(data, name, t):
    """Run `assimp export` on the bytes (named `name`) and read the OBJ back.
    Returns (submeshes, corners without vt) or raises FormatError."""
    with tempfile.TemporaryDirectory(prefix="seamgen_assimp_") as tmp:
        if "path" in t:
            src = t["path"]          # keep the .skeleton/.material neighbours
        else:
            # Name the copy by its content: some Nexuiz ".mdl" files are MD3.
            base, ext = os.path.splitext(os.path.basename(name))
            ext = MAGIC_EXT.get(bytes(data[:4]), ext)
            src = os.path.join(tmp, base + ext)
            with open(src, "wb") as fh:
                fh.write(data)
        dst = os.path.join(tmp, "out.obj")
        try:
            r = subprocess.run(["assimp", "export", src, dst], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, timeout=ASSIMP_TIMEOUT)
        except subprocess.TimeoutExpired:
            raise FormatError("assimp timed out")
        if r.returncode != 0 or not os.path.exists(dst):
            msg = [l for l in r.stdout.decode("utf-8", "replace").splitlines() if "ERROR" in l or "rror" in l]
            raise FormatError("assimp: " + (msg[-1].strip() if msg else "exit %d" % r.returncode)[:200])
        return read_obj(dst, name=os.path.splitext(os.path.basename(name))[0])


def _worker_init():
    # The main process handles interrupts and terminates the pool.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _terminate(signum, frame):
    raise SystemExit(128 + signum)


def convert(args):
    t, raw_dir = args
    rec = {k: t[k] for k in ("source", "source_file", "family")}
    rec["version"] = CONVERT_VERSION
    if "role" in t:
        rec["role"] = t["role"]
    out = os.path.join(raw_dir, t["source"], t["out_rel"])
    rec["obj"] = out
    try:
        data = _input_bytes(t)
        rec["sha1"] = hashlib.sha1(data).hexdigest()
        name = os.path.splitext(os.path.basename(t.get("member") or t.get("path")))[0]
        missing_vt = 0
        kind = t["kind"]
        if kind == "pmd":
            subs = read_pmd(data, name)
        elif kind == "g3d":
            subs = read_g3d(data, name)
        elif kind == "spm":
            subs = read_spm(data, name)
        elif kind == "md2":
            subs = read_md2(data, name)
        elif kind == "obj":
            subs, missing_vt = read_obj(data.decode("utf-8", "replace"), name=name, is_text=True)
        elif kind == "assimp":
            subs, missing_vt = _assimp(data, t.get("member") or t.get("path"), t)
        else:
            raise FormatError("unknown kind %s" % kind)
        rec["corners_without_vt"] = missing_vt
        rec["file_faces"] = int(sum(len(s.faces_v) for s in subs))
        if not any(s.has_uvs for s in subs):
            rec["status"] = "no_uv"
            rec["reason"] = "no texture coordinates"
            return rec
        st = write_obj(out, subs, comment="seamgen dataset: %s %s" % (t["source"], t["source_file"]))
        rec.update(st.as_dict())
        if st.faces == 0:
            rec["status"] = "empty"
            rec["reason"] = "no valid faces with UVs"
        else:
            rec["status"] = "ok"
    except G3DVersionError as e:
        rec["status"] = "old_version"
        rec["reason"] = str(e)
    except (FormatError, ValueError, IndexError, zipfile.BadZipFile, OSError) as e:
        rec["status"] = "error"
        rec["reason"] = "%s: %s" % (type(e).__name__, e)
    return rec


def convert_quaternius(qdir):
    """Read (not copy) the Quaternius OBJs; returns result records."""
    mpath = os.path.join(qdir, "MANIFEST.json")
    with open(mpath) as fh:
        man = json.load(fh)
    recs = []
    for f in sorted(man["files"], key=lambda x: x["file"]):
        p = os.path.join(qdir, f["file"])
        rec = {"source": "quaternius", "source_file": f["file"], "family": fam.family_quaternius(f["file"]),
               "obj": os.path.abspath(p), "licence": f.get("licence", man.get("licence", "CC0-1.0")),
               "attribution": f.get("attribution"), "version": CONVERT_VERSION}
        try:
            with open(p, "rb") as fh:
                rec["sha1"] = hashlib.sha1(fh.read()).hexdigest()
            subs, missing = read_obj(p)
            rec["corners_without_vt"] = missing
            rec["faces"] = int(sum(len(s.faces_v) for s in subs))
            polys = sum(1 for line in open(p) if line.startswith("f ") and len(line.split()) > 4)
            rec["polygons_over_3"] = polys
            rec["status"] = "ok" if rec["faces"] and any(s.has_uvs for s in subs) and not missing else "no_uv"
        except (OSError, ValueError) as e:
            rec["status"] = "error"
            rec["reason"] = str(e)
        recs.append(rec)
    return recs


# --- per-source driver ----------------------------------------------------------

def load_results(path):
    res = {}
    if os.path.exists(path):
        with open(path) as fh:
            for line in fh:
                try:
                    r = json.loads(line)
                except ValueError:
                    continue            # a line cut off by an interrupted run
                res[r["source_file"]] = r
    return res


def process_source(source, args, dirs):
    raw_dir = dirs["raw"]
    done = os.path.join(raw_dir, source + ".done")
    results_path = os.path.join(raw_dir, source + ".results.jsonl")
    if source in args.force:
        for p in (done, results_path):
            if os.path.exists(p):
                os.remove(p)
        shutil.rmtree(os.path.join(raw_dir, source), ignore_errors=True)
        if source == "openclonk":
            shutil.rmtree(os.path.join(dirs["work"], "openclonk"), ignore_errors=True)
    if source == "quaternius":
        recs = convert_quaternius(args.quaternius)
        with open(results_path, "w") as fh:
            for r in recs:
                fh.write(json.dumps(r) + "\n")
        return recs, {"found": len(recs)}
    if os.path.exists(done):
        with open(done) as fh:
            summary = json.load(fh)
        if summary.get("version") == CONVERT_VERSION:
            log("%s: already converted (%s)" % (source, done))
            return list(load_results(results_path).values()), summary.get("notes", {})
    pkg = PKG[source]
    deb = fetch(pkg, dirs["debs"])
    pkgdir = unpack(pkg, deb, dirs["pkgs"])
    if source in ("nexuiz", "openclonk"):
        ensure_assimp()
    t0 = time.time()
    tasks, notes = discover(source, pkgdir, dirs["work"])
    notes["tasks"] = len(tasks)
    log("%s: %d mesh files to convert (%s)" % (source, len(tasks), dict(notes)))
    prev = load_results(results_path)
    todo = []
    for t in tasks:
        r = prev.get(t["source_file"])
        if r and r.get("version") == CONVERT_VERSION and (r["status"] != "ok" or os.path.exists(r["obj"])):
            continue
        todo.append(t)
    if len(todo) < len(tasks):
        log("%s: resuming, %d already done" % (source, len(tasks) - len(todo)))
    os.makedirs(raw_dir, exist_ok=True)
    dep5 = fam.Dep5(os.path.join(pkgdir, "usr/share/doc", pkg, "copyright"))
    lic_of = {t["source_file"]: (dep5.licence(t["dep5"]) if t.get("dep5") else None) or DEFAULT_LICENCE[source]
              for t in tasks}
    by_file = dict(prev)
    with open(results_path, "a") as fh:
        n = 0
        step = max(1, len(todo) // 20)
        jobs = max(1, min(2, args.jobs))
        it_args = [(t, raw_dir) for t in todo]
        if jobs > 1 and len(todo) > 1:
            pool = multiprocessing.Pool(jobs, initializer=_worker_init)
            it = pool.imap_unordered(convert, it_args, chunksize=4)
        else:
            pool = None
            it = map(convert, it_args)
        try:
            for rec in it:
                rec["licence"] = lic_of[rec["source_file"]]
                fh.write(json.dumps(rec) + "\n")
                fh.flush()
                by_file[rec["source_file"]] = rec
                n += 1
                if rec["status"] == "old_version":
                    log("warning: %s: %s: %s (skipped)" % (source, rec["source_file"], rec["reason"]))
                if n % step == 0 or n == len(todo):
                    log("%s: %d/%d converted (%.0f s)" % (source, n, len(todo), time.time() - t0))
            if pool:
                pool.close()
        except BaseException:
            if pool:
                pool.terminate()    # interrupted: the results file keeps what is done
            raise
        finally:
            if pool:
                pool.join()
    wanted = {t["source_file"] for t in tasks}
    recs = [r for k, r in by_file.items() if k in wanted]
    for r in recs:
        r.setdefault("licence", lic_of.get(r["source_file"], DEFAULT_LICENCE[source]))
    with open(done, "w") as fh:
        json.dump({"version": CONVERT_VERSION, "notes": dict(notes), "seconds": round(time.time() - t0, 1)}, fh)
    return recs, dict(notes)


def dedupe(recs):
    """Mark byte-identical input files after the first (by source_file) as
    duplicates; returns the number marked."""
    seen = {}
    n = 0
    for r in sorted(recs, key=lambda r: r["source_file"]):
        if r.get("status") != "ok" or "sha1" not in r:
            continue
        if r["sha1"] in seen:
            r["status"] = "duplicate"
            r["reason"] = "same bytes as " + seen[r["sha1"]]
            n += 1
        else:
            seen[r["sha1"]] = r["source_file"]
    return n


# --- main ---------------------------------------------------------------------

def seamgen_supports_dataset(exe):
    """True when `exe --help` describes the dataset builder (its --manifest
    and --out options): the exit status alone says nothing, as any CLI11
    binary exits 0 on --help."""
    if not exe or not os.path.exists(exe) or not os.access(exe, os.X_OK):
        return False
    try:
        r = subprocess.run([exe, "--help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return False
    text = r.stdout.decode("utf-8", "replace")
    return r.returncode == 0 and "--manifest" in text and "--out" in text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default=os.path.join(REPO, "data"), help="data folder (default: REPO/data)")
    ap.add_argument("--sources", default=",".join(ALL_SOURCES),
                    help="comma-separated subset of %s" % ",".join(ALL_SOURCES))
    ap.add_argument("--quaternius", default=os.path.normpath(os.path.join(REPO, "../shared/data/quaternius-cc0")),
                    help="folder of the Quaternius OBJs and MANIFEST.json (read in place)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (at most 2)")
    ap.add_argument("--force", default="", help="comma-separated sources to convert again from scratch")
    ap.add_argument("--val-families", default=os.path.join(REPO, "trainer/data/val_families.txt"),
                    help="committed split file (read when present)")
    ap.add_argument("--write-split", action="store_true",
                    help="(re)write --val-families from the stable-hash rule")
    ap.add_argument("--seamgen-dataset", default=os.path.join(REPO, "build/seamgen-dataset"),
                    help="dataset builder binary (default REPO/build/seamgen-dataset)")
    ap.add_argument("--seamgen", default=None,
                    help="a seamgen binary: the seamgen-dataset next to it is used (instead of --seamgen-dataset)")
    ap.add_argument("--no-dataset", action="store_true", help="stop after the manifest")
    ap.add_argument("--stats-out", default=os.path.join(REPO, "trainer/data"),
                    help="folder for STATS.md and sampling_weights.json (dataset_stats.py)")
    args = ap.parse_args(argv)
    # Stop cleanly on SIGTERM, and on SIGINT even when started in the
    # background (where the shell ignores it): finished files stay recorded.
    signal.signal(signal.SIGTERM, _terminate)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    args.force = {s for s in args.force.split(",") if s}
    sources = [s for s in args.sources.split(",") if s]
    for s in sources:
        if s not in ALL_SOURCES:
            ap.error("unknown source %s" % s)
    dirs = {k: os.path.join(args.data, k) for k in ("debs", "pkgs", "raw", "work")}
    for d in dirs.values():
        os.makedirs(d, exist_ok=True)

    t_start = time.time()
    all_recs, report = [], {}
    for s in ALL_SOURCES:
        if s not in sources:
            # Not built in this run: its finished results still go into the
            # manifest, so a partial run never shrinks it.
            rp = os.path.join(dirs["raw"], s + ".results.jsonl")
            if (s == "quaternius" or os.path.exists(os.path.join(dirs["raw"], s + ".done"))) and os.path.exists(rp):
                recs, notes = list(load_results(rp).values()), {}
                done = os.path.join(dirs["raw"], s + ".done")
                if os.path.exists(done):
                    with open(done) as fh:
                        notes = json.load(fh).get("notes", {})
            else:
                continue
        elif s == "quaternius" and not os.path.exists(os.path.join(args.quaternius, "MANIFEST.json")):
            log("quaternius: %s/MANIFEST.json not found, skipping" % args.quaternius)
            continue
        else:
            recs, notes = process_source(s, args, dirs)
        ndup = dedupe(recs)
        c = collections.Counter(r["status"] for r in recs)
        faces = sum(r.get("faces", 0) for r in recs if r["status"] == "ok")
        reasons = collections.Counter(r.get("reason", "")[:70] for r in recs
                                      if r["status"] not in ("ok", "duplicate"))
        report[s] = {"files": notes.get("found", len(recs)), "notes": notes, "status": dict(c),
                     "faces": faces, "duplicates": ndup, "reasons": reasons.most_common(8)}
        log("%s: %s, %d faces converted" % (s, dict(c), faces))
        all_recs.extend(recs)

    # Split by family (families recomputed: the rules may have changed).
    ok = [r for r in all_recs if r["status"] == "ok"]
    for r in ok:
        r["family"], role = family_of(r["source"], r["source_file"])
        if role:
            r["role"] = role
    counts = collections.Counter()
    for r in ok:
        counts[(r["source"], r.get("role", ""), r["family"])] += 1
    val = None if args.write_split else fam.read_val_file(args.val_families)
    if val is None:
        val = fam.choose_val(counts)
        if set(report) >= set(ALL_SOURCES) or args.write_split:
            fam.write_val_file(args.val_families, val, counts)
            log("wrote the split to %s (commit it)" % args.val_families)
        else:
            log("split chosen by hash; not written (not all sources are built yet)")
    manifest = os.path.join(dirs["raw"], "manifest.jsonl")
    mdir = os.path.dirname(manifest)
    with open(manifest + ".tmp", "w") as fh:
        for r in sorted(ok, key=lambda r: (r["source"], r["source_file"])):
            m = {"obj": os.path.relpath(r["obj"], mdir), "source": r["source"], "source_file": r["source_file"],
                 "family": r["family"], "split": "val" if (r["source"], r["family"]) in val else "train",
                 "licence": r.get("licence") or DEFAULT_LICENCE.get(r["source"], "unknown"),
                 "faces": r.get("faces", 0)}
            if r.get("role"):
                m["role"] = r["role"]
            if r.get("attribution"):
                m["attribution"] = r["attribution"]
            fh.write(json.dumps(m) + "\n")
    os.replace(manifest + ".tmp", manifest)
    nval = sum(1 for r in ok if (r["source"], r["family"]) in val)
    log("manifest: %s (%d meshes, %d val)" % (manifest, len(ok), nval))
    with open(os.path.join(dirs["raw"], "report.json"), "w") as fh:
        json.dump(report, fh, indent=1)
    for s, rep in report.items():
        log("report %-12s files %-5s %s faces %d dup %d%s" % (
            s, rep["files"], rep["status"], rep["faces"], rep["duplicates"],
            ("  skipped: %s" % rep["reasons"]) if rep["reasons"] else ""))
    log("first half done in %.0f s" % (time.time() - t_start))

    if args.no_dataset:
        return 0
    builder = args.seamgen_dataset
    if args.seamgen:
        builder = os.path.join(os.path.dirname(os.path.abspath(args.seamgen)), "seamgen-dataset")
    if not seamgen_supports_dataset(builder):
        log("`seamgen-dataset` step skipped: %s missing or not the dataset builder "
            "(build it: cmake --build build --target seamgen-dataset)" % builder)
        return 1
    out = os.path.join(args.data, "dataset")
    r = run([builder, "--manifest", manifest, "--out", out,
             "-j", str(max(1, min(2, args.jobs)))])
    if r.returncode != 0:
        log("seamgen-dataset failed (exit %d)" % r.returncode)
        return r.returncode
    # Statistics and sampling weights of the new dataset.
    r = run([sys.executable, os.path.join(REPO, "trainer/data/dataset_stats.py"), "--dataset", out,
             "--out", args.stats_out])
    if r.returncode != 0:
        log("dataset_stats failed (exit %d)" % r.returncode)
    log("done in %.0f s" % (time.time() - t_start))
    return r.returncode


if __name__ == "__main__":
    sys.exit(main())
