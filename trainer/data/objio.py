"""OBJ reading and writing for the seamgen dataset build.

The dataset OBJ is plain: `v x y z`, `vt u v`, `g name` per submesh and
triangles `f v/vt v/vt v/vt` (1-based).  Positions and UVs keep the source
file's vertex split (no welding); UVs are written as stored in the source.
"""

import os

import numpy as np

from .readers import Submesh


class ObjStats:
    __slots__ = ("vertices", "uvs", "faces", "submeshes", "dropped_faces", "dropped_submeshes")

    def __init__(self):
        self.vertices = self.uvs = self.faces = self.submeshes = 0
        self.dropped_faces = 0        # bad indices or non-finite values
        self.dropped_submeshes = 0    # submeshes without UVs

    def as_dict(self):
        return {k: getattr(self, k) for k in self.__slots__}


def clean_submesh(sm):
    """Keep the faces whose indices are in range and whose positions and
    UVs are finite.  Returns (positions, uvs, faces_v, faces_t, dropped) or
    None when the submesh has no UVs."""
    if not sm.has_uvs or len(sm.faces_v) != len(sm.faces_t):
        return None
    pos, uv, fv, ft = sm.positions, sm.uvs, sm.faces_v, sm.faces_t
    ok = (fv >= 0).all(1) & (fv < len(pos)).all(1) & (ft >= 0).all(1) & (ft < len(uv)).all(1)
    if ok.any():
        pfin = np.isfinite(pos).all(1)
        tfin = np.isfinite(uv).all(1)
        fvc = np.where(ok[:, None], fv, 0)
        ftc = np.where(ok[:, None], ft, 0)
        ok &= pfin[fvc].all(1) & tfin[ftc].all(1)
    return pos, uv, fv[ok], ft[ok], int((~ok).sum())


def write_obj(path, submeshes, comment=None):
    """Write the submeshes with UVs into one OBJ (atomically) and return
    ObjStats.  Submeshes without UVs are left out and counted; nothing is
    written when no face remains (stats.faces == 0)."""
    st = ObjStats()
    chunks = []
    if comment:
        chunks.extend("# %s\n" % line for line in comment.splitlines())
    voff = toff = 0
    for i, sm in enumerate(submeshes):
        c = clean_submesh(sm)
        if c is None:
            st.dropped_submeshes += 1
            continue
        pos, uv, fv, ft, dropped = c
        st.dropped_faces += dropped
        if len(fv) == 0:
            continue
        # Only the vertices and UVs the faces use, in first-use order of the
        # file's own indexing (keeps the split, drops unused entries).
        vused = np.unique(fv)
        tused = np.unique(ft)
        vmap = np.full(len(pos), -1, np.int64)
        vmap[vused] = np.arange(len(vused)) + voff + 1
        tmap = np.full(len(uv), -1, np.int64)
        tmap[tused] = np.arange(len(tused)) + toff + 1
        p = pos[vused]
        t = uv[tused]
        name = "".join(ch if ch.isalnum() or ch in "._-" else "_" for ch in (sm.name or "mesh%d" % i))
        chunks.append("g %s\n" % (name or "mesh%d" % i))
        chunks.append(("v %.7g %.7g %.7g\n" * len(p)) % tuple(p.ravel().tolist()))
        chunks.append(("vt %.7g %.7g\n" * len(t)) % tuple(t.ravel().tolist()))
        f = np.stack([vmap[fv], tmap[ft]], axis=2).reshape(-1, 6)
        chunks.append(("f %d/%d %d/%d %d/%d\n" * len(f)) % tuple(f.ravel().tolist()))
        voff += len(vused)
        toff += len(tused)
        st.vertices += len(vused)
        st.uvs += len(tused)
        st.faces += len(fv)
        st.submeshes += 1
    if st.faces:
        d = os.path.dirname(path)
        if d:
            os.makedirs(d, exist_ok=True)
        tmp = path + ".tmp"
        with open(tmp, "w") as fh:
            fh.write("".join(chunks))
        os.replace(tmp, path)
    return st


def _index(tok, n):
    i = int(tok)
    return i - 1 if i > 0 else n + i


def read_obj(path_or_text, name="obj", is_text=False):
    """Read an OBJ into one Submesh per `g`/`o` group (v and vt are global in
    OBJ, so every group shares the full arrays).  Polygons are split into a
    triangle fan.  Corners without a vt index get -1 in faces_t; returns
    (submeshes, corners_without_vt)."""
    if is_text:
        lines = path_or_text.splitlines()
    else:
        with open(path_or_text, "r", encoding="utf-8", errors="replace") as fh:
            lines = fh.read().splitlines()
    v, vt = [], []
    groups = []          # (name, faces_v list, faces_t list)
    cur = None
    missing = 0
    for line in lines:
        if not line or line[0] == "#":
            continue
        parts = line.split()
        if not parts:
            continue
        key = parts[0]
        if key == "v":
            v.append((float(parts[1]), float(parts[2]), float(parts[3])))
        elif key == "vt":
            vt.append((float(parts[1]), float(parts[2]) if len(parts) > 2 else 0.0))
        elif key in ("g", "o"):
            gname = " ".join(parts[1:]) or name
            if cur is None or cur[1] or cur[0] != gname:
                if cur is not None and not cur[1]:
                    groups.pop()
                cur = (gname, [], [])
                groups.append(cur)
        elif key == "f":
            if cur is None:
                cur = (name, [], [])
                groups.append(cur)
            cv, ct = [], []
            for tok in parts[1:]:
                sub = tok.split("/")
                cv.append(_index(sub[0], len(v)))
                if len(sub) > 1 and sub[1]:
                    ct.append(_index(sub[1], len(vt)))
                else:
                    ct.append(-1)
                    missing += 1
            for k in range(1, len(cv) - 1):
                cur[1].append((cv[0], cv[k], cv[k + 1]))
                cur[2].append((ct[0], ct[k], ct[k + 1]))
    pos = np.array(v, np.float64).reshape(-1, 3)
    uvs = np.array(vt, np.float64).reshape(-1, 2) if vt else None
    out = []
    for gname, fv, ft in groups:
        if not fv:
            continue
        out.append(Submesh(gname, pos, uvs, np.array(fv, np.int64).reshape(-1, 3),
                           np.array(ft, np.int64).reshape(-1, 3) if uvs is not None else None))
    return out, missing
