"""Asset families, DEP-5 licences and the family split."""

import os
import sys
import tempfile
import unittest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if REPO not in sys.path:
    sys.path.insert(0, REPO)

from trainer.data import families as fam  # noqa: E402


class TestFamilies(unittest.TestCase):
    def test_family_rules(self):
        self.assertEqual(fam.family_0ad("art/meshes/structural/athen_barracks.dae.cached.pmd"), "structural/athen")
        self.assertEqual(fam.family_0ad("art/meshes/props/helmet/hele_crest_b.dae.cached.pmd"), "props/helmet/hele")
        self.assertEqual(fam.family_megaglest("techs/megapack/factions/romans/units/a/models/a.g3d"),
                         "faction/romans")
        self.assertEqual(fam.family_megaglest("tilesets/winter/models/tree1.g3d"), "tileset/winter")
        self.assertEqual(fam.family_stk("data/tracks/hacienda/Plane.021.spm"), "track/hacienda")
        self.assertEqual(fam.family_stk("data/karts/tux/tux.spm"), "kart/tux")
        self.assertEqual(fam.family_stk("data/library/crate/crate.spm"), "prop/library/crate")
        self.assertEqual(fam.family_stk("data/models/banana-low.spm"), fam.family_stk("data/models/banana.spm"))
        self.assertEqual(fam.stk_role("data/tracks/x/y.spm"), "track")
        self.assertEqual(fam.family_ufoai("models/aircraft/craft_arm_plate/plating.md2"), "craft_arm_plate")
        self.assertEqual(fam.family_ufoai("models/aliens/tamanmedium/body.md2"), "taman")
        self.assertEqual(fam.family_ufoai("models/aliens/bloodspider_adv/head.md2"), "bloodspider")
        self.assertEqual(fam.family_ufoai("models/geoscape/drop_firebird.md2"),
                         fam.family_ufoai("models/aircraft/drop_firebird/b.md2"))
        gens = {fam.family_nexuiz("models/onslaught/generator_dmg%d.md3" % i) for i in range(1, 10)}
        self.assertEqual(gens, {"onslaught/generator"})
        self.assertEqual(fam.family_nexuiz("models/weapons/v_hagar.md3"), fam.family_nexuiz("models/weapons/g_hagar.md3"))
        self.assertEqual(fam.family_openclonk("Objects.ocd/Animals.ocd/Bat.ocd/Graphics.mesh"), "Bat")
        self.assertEqual(fam.family_quaternius("RPG_Pack/Book.obj"), "RPG_Pack")

    def test_split_is_deterministic_and_near_ten_percent(self):
        counts = {("s", "", "f%03d" % i): 1 + i % 7 for i in range(300)}
        a = fam.choose_val(counts)
        b = fam.choose_val(dict(reversed(list(counts.items()))))
        self.assertEqual(a, b)
        total = sum(counts.values())
        got = sum(n for (s, _, f), n in counts.items() if (s, f) in a)
        self.assertTrue(0.09 * total <= got <= 0.13 * total, got / total)

    def test_val_file_round_trip(self):
        counts = {("a", "", "x"): 3, ("a", "", "y"): 5, ("b", "kart", "z"): 2}
        val = {("a", "x"), ("b", "z")}
        with tempfile.TemporaryDirectory() as tmp:
            p = os.path.join(tmp, "val.txt")
            self.assertIsNone(fam.read_val_file(p))
            fam.write_val_file(p, val, counts)
            self.assertEqual(fam.read_val_file(p), val)

    def test_dep5_last_match_wins(self):
        text = ("Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/\n\n"
                "Files: *\nCopyright: x\nLicense: GPL-3+\n\n"
                "Files: data/karts/tux/*\n data/models/banana?.spm\nCopyright: y\nLicense: CC-BY-SA-4.0\n")
        with tempfile.TemporaryDirectory() as tmp:
            p = os.path.join(tmp, "copyright")
            with open(p, "w") as fh:
                fh.write(text)
            d = fam.Dep5(p)
        self.assertEqual(d.licence("data/karts/tux/a/b.spm"), "CC-BY-SA-4.0")
        self.assertEqual(d.licence("data/models/banana2.spm"), "CC-BY-SA-4.0")
        self.assertEqual(d.licence("data/models/banana.spm"), "GPL-3+")
        self.assertIsNone(fam.Dep5(os.path.join(REPO, "no/such/file")).licence("x"))


if __name__ == "__main__":
    unittest.main()
