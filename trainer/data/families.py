"""Asset families, licences and the train/validation split.

A family groups the files that are near-duplicates of each other (colour
variants, damage stages, LODs, a kart's parts, a track's scenery) so that
the split never puts one copy in training and another in validation.
"""

import hashlib
import os
import re

VAL_FRACTION = 0.10

_TRAIL = re.compile(r"(?:[_\-. ]?(?:dmg|lod|low|high|hi|lo|var|v)?\d+|[_\-. ](?:low|lod|dmg|[a-z]))$")


def stem_root(stem):
    """Strip numbered/variant suffixes: generator_dmg8 -> generator,
    robo6 -> robo, banana-low -> banana, support03 -> support,
    scutum_d_b -> scutum_d -> scutum."""
    s = stem.lower()
    while True:
        t = _TRAIL.sub("", s)
        if t == s or not t:
            return s
        s = t


def _stem(path):
    base = path.rsplit("/", 1)[-1]
    return base.split(".", 1)[0]


def family_0ad(member):
    # art/meshes/<category...>/<prefix>_<rest>.dae.cached.pmd
    rel = member[len("art/meshes/"):] if member.startswith("art/meshes/") else member
    parts = rel.split("/")
    category = "/".join(parts[:-1]) or "misc"
    prefix = _stem(parts[-1]).split("_", 1)[0].lower()
    return "%s/%s" % (category, prefix)


def family_megaglest(rel):
    # rel: path below usr/share/games/megaglest/ (of the real file)
    p = rel.split("/")
    if len(p) > 4 and p[0] == "techs" and p[2] == "factions":
        return "faction/%s" % p[3]
    if len(p) > 2 and p[0] == "tilesets":
        return "tileset/%s" % p[1]
    if p[0] == "data":
        return "menu"
    return "other/%s" % "/".join(p[:-1])


def stk_role(rel):
    p = rel.split("/")
    if len(p) > 2 and p[1] == "tracks":
        return "track"
    if len(p) > 2 and p[1] == "karts":
        return "kart"
    return "prop"


def family_stk(rel):
    # rel: data/{tracks,karts,library,models,editor}/...
    p = rel.split("/")
    if len(p) > 3 and p[1] == "tracks":
        return "track/%s" % p[2]
    if len(p) > 3 and p[1] == "karts":
        return "kart/%s" % p[2]
    if len(p) > 3 and p[1] == "library":
        return "prop/library/%s" % p[2]
    return "prop/%s/%s" % ("/".join(p[1:-1]) or "misc", stem_root(_stem(p[-1])))


_UFO_VARIANT = re.compile(r"(?:_adv|_alien|_big|light|medium|power|\d+)$")


def family_ufoai(member):
    # models/<category>/<folder>/.../file.md2 -> the folder, without armour
    # and upgrade suffixes (taman, tamanlight, tamanmedium; bloodspider_adv)
    # and without the category, so that the geoscape copies of the aircraft
    # and the soldier/pilot/civilian bodies of one sex stay together.
    p = member.split("/")
    if p[0] == "models":
        p = p[1:]
    # A file right under its category (models/geoscape/drop_herakles.md2)
    # stands for the folder of that name.
    f = (p[1] if len(p) >= 3 else _stem(p[-1])).lower()
    while True:
        g = _UFO_VARIANT.sub("", f)
        if g == f or not g:
            return f
        f = g


def family_nexuiz(member):
    # models/<dir...>/<stem>.md3: damage stages, numbered variants and the
    # g_/v_/h_/w_ (ground/view/...) copies of a weapon are one family.
    p = member.split("/")
    if p[0] == "models":
        p = p[1:]
    stem = _stem(p[-1]).lower()
    stem = re.sub(r"^[gvhw]_", "", stem)
    return "/".join(p[:-1] + [stem_root(stem)])


def family_openclonk(path):
    # <group>.ocd/.../<Object>.ocd/Graphics*.mesh -> the innermost object
    parts = path.split("/")
    for comp in reversed(parts[:-1]):
        if comp.lower().endswith(".ocd"):
            return comp[:-4]
    return _stem(parts[-1])


def family_quaternius(file):
    return file.split("/", 1)[0] if "/" in file else "misc"


# --- Debian machine-readable copyright (DEP-5) ------------------------------

class Dep5:
    """Files/License stanzas of a DEP-5 copyright file; the last matching
    stanza wins.  Not DEP-5 (or missing): every lookup gives None."""

    def __init__(self, path):
        self.stanzas = []
        if not path or not os.path.exists(path):
            return
        with open(path, encoding="utf-8", errors="replace") as fh:
            text = fh.read()
        if not text.startswith("Format:"):
            return
        for para in re.split(r"\n\s*\n", text):
            files, licence, key = [], None, None
            for line in para.splitlines():
                if line.startswith((" ", "\t")):
                    if key == "Files":
                        files.extend(line.split())
                    continue
                key, _, val = line.partition(":")
                if key == "Files":
                    files.extend(val.split())
                elif key == "License" and licence is None:
                    licence = val.strip()
            if files and licence:
                rx = re.compile("|".join(self._glob(f) for f in files))
                self.stanzas.append((rx, licence))

    @staticmethod
    def _glob(pat):
        out = []
        for ch in pat:
            out.append(".*" if ch == "*" else "." if ch == "?" else re.escape(ch))
        return "(?:%s)$" % "".join(out)

    def licence(self, path):
        found = None
        for rx, lic in self.stanzas:
            if rx.match(path):
                found = lic
        return found


# --- split ------------------------------------------------------------------

def family_hash(source, family):
    return hashlib.sha1(("%s/%s" % (source, family)).encode()).hexdigest()


def choose_val(counts, fraction=VAL_FRACTION):
    """counts: {(source, stratum, family): meshes}.  Per (source, stratum),
    take families in stable-hash order until about `fraction` of the meshes
    are in validation; a family that alone would overshoot to more than
    twice the target is passed over (a giant family would unbalance the
    split).  Returns the set of (source, family)."""
    strata = {}
    for (src, stratum, fam), n in counts.items():
        strata.setdefault((src, stratum), []).append((family_hash(src, fam), fam, n))
    val = set()
    for (src, _), fams in sorted(strata.items()):
        if len(fams) < 2:
            continue
        total = sum(n for _, _, n in fams)
        target = fraction * total
        got = 0
        for _, fam, n in sorted(fams):
            if got >= target:
                break
            if got + n > 2 * target and got > 0:
                continue
            if n > 2 * target and len(fams) > 3:
                continue
            val.add((src, fam))
            got += n
    return val


def read_val_file(path):
    """The committed split: lines `source<TAB>family`; # comments."""
    if not os.path.exists(path):
        return None
    val = set()
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            line = line.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            src, _, fam = line.partition("\t")
            val.add((src.strip(), fam.strip()))
    return val


def write_val_file(path, val, counts):
    by_src = {}
    for (src, _, fam), n in counts.items():
        by_src.setdefault(src, [0, 0, 0, 0])
        s = by_src[src]
        s[0] += 1
        s[1] += n
        if (src, fam) in val:
            s[2] += 1
            s[3] += n
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("# seamgen validation families: one `source<TAB>family` per line.\n"
                 "# Written by trainer/data/build_dataset.py --write-split; when this file\n"
                 "# exists the build reads the split from it (listed = val, else train), so\n"
                 "# the split stays fixed even if the family or hash rules change.\n")
        for src in sorted(by_src):
            nf, nm, vf, vm = by_src[src]
            fh.write("# %s: %d of %d families, %d of %d meshes\n" % (src, vf, nf, vm, nm))
        for src, fam in sorted(val):
            fh.write("%s\t%s\n" % (src, fam))
