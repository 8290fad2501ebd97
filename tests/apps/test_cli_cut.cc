// `seamgen eval` and `seamgen cut` end to end.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <set>
#include <algorithm>

#include "cli_util.h"

namespace fs = std::filesystem;
using namespace seamgen_cli_test;

namespace {


size_t count_lines(const std::string& text, const std::string& prefix) {
  size_t n = 0;
  std::istringstream s(text);
  std::string line;
  while (std::getline(s, line)) n += line.rfind(prefix, 0) == 0;
  return n;
}

}  // namespace

TEST_CASE("seamgen eval prints the metrics as a table and as JSON", "[cli][eval]") {
  const Run t = run("eval " + kExample);
  INFO(t.err);
  REQUIRE(t.code == 0);
  for (const char* row : {"distortion", "angle preservation", "charts", "island compactness", "island convexity", "comb or sliver charts",
                          "seam length / area", "jaggedness", "flipped", "overlapping pairs", "non-disk charts"})
    CHECK(t.out.find(row) != std::string::npos);
  CHECK(t.out.find("validity: valid") != std::string::npos);

  const Run j = run("eval --json " + kExample);
  REQUIRE(j.code == 0);
  const auto r = nlohmann::json::parse(j.out);
  const auto& m = r["metrics"];
  CHECK(m["charts"] == 6);
  CHECK(m["triangles"] == 600);
  CHECK(m["seam_edges"] == 78);
  CHECK(m["validity"]["valid"] == true);
  CHECK(m["validity"]["non_disk_charts"] == 0);
  CHECK(m["distortion"].get<double>() >= 1.0);
  CHECK(m["angle_preservation"].get<double>() > 0.9);
  CHECK(r["input_faces_without_uv"] == 0);
  CHECK_FALSE(m.contains("per_chart"));
  const auto pc = nlohmann::json::parse(run("eval --json --per-chart " + kExample).out);
  CHECK(pc["metrics"]["per_chart"].size() == 6);

  const std::string out = dir() + "/eval.json";
  CHECK(run("eval --json " + kExample + " -o " + out).code == 0);
  CHECK(nlohmann::json::parse(slurp(out)) == r);
}

TEST_CASE("seamgen eval: a file without UVs is one line of error", "[cli][eval][errors]") {
  check_one_line_error(run("eval " + write("nouv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")),
                       "no texture coordinates");
  check_one_line_error(run("eval " + dir() + "/missing.obj"), "no such file");
}

TEST_CASE("seamgen cut --seams-from: seams of `seamgen seams` give a valid atlas", "[cli][cut]") {
  const std::string seams = dir() + "/capsule_seams.json";
  REQUIRE(run("seams -q " + kExample + " -o " + seams).code == 0);
  // the same mesh without its UVs: the seams must come from the file
  std::string bare;
  {
    std::istringstream s(slurp(kExample));
    std::string line;
    while (std::getline(s, line)) {
      if (line.rfind("vt ", 0) == 0) continue;
      if (line.rfind("f ", 0) == 0) {
        std::istringstream ls(line.substr(2));
        std::string tok;
        line = "f";
        while (ls >> tok) line.append(" ").append(tok, 0, tok.find('/'));
      }
      bare += line + "\n";
    }
  }
  const std::string in = write("bare.obj", bare);
  const std::string obj = dir() + "/bare_uv.obj", rep = dir() + "/report.json", png = dir() + "/preview.png",
                    parts = dir() + "/parts.json", final_seams = dir() + "/final_seams.json";
  const Run r = run("cut " + in + " -o " + obj + " --seams-from " + seams + " --report " + rep + " --preview " + png +
                    " --parts " + parts + " --seams " + final_seams);
  INFO(r.err);
  REQUIRE(r.code == 0);

  // the OBJ: same v list, same faces in the same order, a UV on every corner
  const std::string text = slurp(obj);
  CHECK(count_lines(text, "v ") == count_lines(bare, "v "));
  CHECK(count_lines(text, "f ") == 600);
  CHECK(count_lines(text, "vt ") > 0);
  {
    std::istringstream a(bare), b(text);
    std::string la, lb;
    std::vector<std::string> va, vb, fa, fb;
    while (std::getline(a, la)) {
      if (la.rfind("v ", 0) == 0) va.push_back(la);
      if (la.rfind("f ", 0) == 0) fa.push_back(la);
    }
    while (std::getline(b, lb)) {
      if (lb.rfind("v ", 0) == 0) vb.push_back(lb);
      if (lb.rfind("f ", 0) == 0) {
        // strip the /vt parts: the vertex ids must be the input's
        std::istringstream ls(lb.substr(2));
        std::string tok, f = "f";
        while (ls >> tok) {
          CHECK(tok.find('/') != std::string::npos);
          f.append(" ").append(tok, 0, tok.find('/'));
        }
        fb.push_back(f);
      }
    }
    CHECK(va == vb);
    CHECK(fa == fb);
  }

  // the report: repairs, atlas, metrics of a valid result
  const auto j = nlohmann::json::parse(slurp(rep));
  CHECK(j["seams_from"] == seams);
  CHECK(j["repairs"]["triangles"] == 600);
  CHECK(j["atlas"]["input_seam_edges"] == 78);
  CHECK(j["atlas"]["charts"].get<int>() >= 6);
  CHECK(j["atlas"].contains("notes"));
  CHECK(j["atlas"].contains("merged_tiny"));
  CHECK(j["metrics"]["validity"]["valid"] == true);
  CHECK(j["metrics"]["charts"] == j["atlas"]["charts"]);
  CHECK(j["obj"]["faces_written"] == 600);

  // eval of the output agrees with the report
  const Run e = run("eval --json " + obj);
  REQUIRE(e.code == 0);
  const auto ej = nlohmann::json::parse(e.out);
  CHECK(ej["metrics"]["charts"] == j["metrics"]["charts"]);
  CHECK(ej["metrics"]["validity"]["valid"] == true);
  CHECK(ej["input_faces_without_uv"] == 0);

  // parts: six parts from five loops, one per input face
  const auto p = nlohmann::json::parse(slurp(parts));
  CHECK(p["num_parts"] == 6);
  CHECK(p["loops"] == 5);
  REQUIRE(p["face_part"].size() == 600);
  for (const auto& v : p["face_part"]) CHECK((v.get<int>() >= 0 && v.get<int>() < 6));

  // final seams contain the given ones
  const auto fs_ = nlohmann::json::parse(slurp(final_seams));
  CHECK(fs_["seam_edges"].size() >= 78);

  // the preview is a PNG
  CHECK(slurp(png).compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
}

TEST_CASE("seamgen cut takes {\"chains\": ...} and, with --uv-seams, the mesh's own UV seams", "[cli][cut]") {
  const std::string seams = dir() + "/s.json";
  REQUIRE(run("seams -q " + kExample + " -o " + seams).code == 0);
  const auto sj = nlohmann::json::parse(slurp(seams));
  const std::string chains = write("chains.json", nlohmann::json{{"chains", sj["chains"]}}.dump());
  const std::string a = dir() + "/a.obj", b = dir() + "/b.obj", ra = dir() + "/ra.json", rb = dir() + "/rb.json";
  REQUIRE(run("cut -q " + kExample + " -o " + a + " --seams-from " + chains + " --report " + ra).code == 0);
  REQUIRE(run("cut -q " + kExample + " -o " + b + " --uv-seams --report " + rb + " --margin 0.01").code == 0);
  const auto ja = nlohmann::json::parse(slurp(ra)), jb = nlohmann::json::parse(slurp(rb));
  CHECK(ja["atlas"]["input_seam_edges"] == 78);
  CHECK(jb["atlas"]["input_seam_edges"] == 78);
  CHECK(jb["seams_from"] == "uv");
  CHECK(jb["atlas"]["margin"] == 0.01);
  CHECK(ja["metrics"]["validity"]["valid"] == true);
  CHECK(jb["metrics"]["validity"]["valid"] == true);
}

TEST_CASE("seamgen cut with the model: seams JSON names the model and seed, results are reproducible", "[cli][cut][model]") {
  const std::string plain = dir() + "/plain_capsule.obj";
  {  // the example's geometry without its UVs
    std::ifstream in(kExample);
    std::ofstream out(plain);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("vt ", 0) == 0) continue;
      if (line.rfind("f ", 0) == 0) {
        std::istringstream ls(line.substr(2));
        std::string c;
        out << "f";
        while (ls >> c) out << ' ' << c.substr(0, c.find('/'));
        out << '\n';
        continue;
      }
      out << line << '\n';
    }
  }
  const std::string s1 = dir() + "/m1.json", s2 = dir() + "/m2.json", s3 = dir() + "/m3.json", obj = dir() + "/m.obj";
  const std::string rep = dir() + "/m_report.json";
  const Run r = run("cut -q " + plain + " --seams " + s1 + " --seed 7 -o " + obj + " --report " + rep);
  INFO(r.err);
  REQUIRE(r.code == 0);
  REQUIRE(run("cut -q " + plain + " --seams " + s2 + " --seed 7 --threads 1").code == 0);
  REQUIRE(run("cut -q " + plain + " --seams " + s3 + " --greedy").code == 0);
  const auto j1 = nlohmann::json::parse(slurp(s1)), j2 = nlohmann::json::parse(slurp(s2));
  CHECK(j1["seams_from"] == "model");
  CHECK(j1["model"]["seed"] == 7);
  CHECK(j1["model"]["weights"].get<std::string>().find("embedded") == 0);
  CHECK(j1["seam_edges"] == j2["seam_edges"]);  // same seed, any thread count
  CHECK(nlohmann::json::parse(slurp(s3))["model"]["greedy"] == true);
  CHECK(nlohmann::json::parse(slurp(rep))["metrics"]["validity"]["valid"] == true);
  CHECK(j1["model"]["encoder"] == "bf16");  // the default
  // --f32-encoder: named in the seams JSON, still a valid atlas; --bf16-encoder
  // (the default) is still accepted
  const std::string s4 = dir() + "/m4.json", rep4 = dir() + "/m4_report.json", s5 = dir() + "/m5.json";
  REQUIRE(run("cut -q " + plain + " --seams " + s4 + " --f32-encoder --greedy --report " + rep4).code == 0);
  CHECK(nlohmann::json::parse(slurp(s4))["model"]["encoder"] == "f32");
  CHECK(nlohmann::json::parse(slurp(rep4))["metrics"]["validity"]["valid"] == true);
  REQUIRE(run("cut -q " + plain + " --seams " + s5 + " --bf16-encoder --greedy").code == 0);
  CHECK(nlohmann::json::parse(slurp(s5))["seam_edges"] == nlohmann::json::parse(slurp(s3))["seam_edges"]);
  // at least one output is required
  CHECK(run("cut -q " + plain).code != 0);
}

TEST_CASE("seamgen seams --parts writes the loop-induced parts", "[cli][parts]") {
  const std::string parts = dir() + "/seams_parts.json";
  const Run r = run("seams -q " + kExample + " -o " + dir() + "/x.json --parts " + parts);
  REQUIRE(r.code == 0);
  const auto p = nlohmann::json::parse(slurp(parts));
  CHECK(p["num_parts"] == 6);
  CHECK(p["face_part"].size() == 600);
  CHECK(p["parts"][0]["created_by_chain"] == -1);
  for (int i = 1; i < 6; ++i) CHECK(p["parts"][i]["created_by_chain"] == i - 1);
}

TEST_CASE("seamgen cut: bad input is one line of error and writes nothing", "[cli][cut][errors]") {
  const std::string nouv = write("plain.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n");
  const std::string out = dir() + "/never.obj";
  check_one_line_error(run("cut " + nouv + " --uv-seams -o " + out), "has no UVs");
  check_one_line_error(run("cut " + kExample + " -o " + out + " --seams-from " + write("bad.json", "{oops")),
                       "not valid JSON");
  check_one_line_error(run("cut " + kExample + " -o " + out + " --seams-from " + write("far.json", "{\"seam_edges\": [[0, 99999]]}")),
                       "is not a vertex");
  check_one_line_error(run("cut " + kExample + " -o " + out + " --seams-from " + write("notedge.json", "{\"seam_edges\": [[0, 200]]}")),
                       "is not an edge of the mesh");
  check_one_line_error(run("cut " + kExample + " -o " + out + " --seams-from " + write("what.json", "[1, 2]")),
                       "expected");
  check_one_line_error(run("cut " + kExample + " -o " + out + " --report " + dir() + "/no/such/r.json"),
                       "does not exist");
  CHECK_FALSE(fs::exists(out));
  const Run h = run("cut --help");
  CHECK(h.code == 0);
  for (const char* opt : {"--output", "--seams", "--report", "--preview", "--margin", "--seams-from", "--parts"})
    CHECK(h.out.find(opt) != std::string::npos);
}

TEST_CASE("seamgen cut round-trips artist OBJ files line for line (shared data, when present)", "[cli][cut][shared]") {
  std::string root = std::string(SEAMGEN_SOURCE_DIR) + "/../shared/data/quaternius-cc0";
  if (!fs::is_directory(root)) root = "/work/shared/data/quaternius-cc0";
  if (!fs::is_directory(root)) {
    WARN("no shared data folder: nothing checked");
    return;
  }
  int checked = 0;
  for (const char* name : {"Junk_Food_Pack_-_Apr_2017/Donut.obj", "RPG_Asset_Pack_-_May_2017/Book.obj",
                           "RPG_Asset_Pack_-_May_2017/Sword.obj", "Basic_Car_Pack_-_Jan_2017/Taxi.obj",
                           "quaternius-showcase/Bob.obj"}) {
    const std::string in = root + "/" + name;
    if (!fs::exists(in)) continue;
    INFO(in);
    const std::string out = dir() + "/shared_uv.obj";
    const Run r = run("cut -q " + in + " -o " + out);
    INFO(r.err);
    REQUIRE(r.code == 0);
    // every line but vt and f is kept as it was; every f line has a vt per corner
    std::vector<std::string> keep_in, keep_out;
    size_t f_in = 0, f_out = 0;
    auto split = [](const std::string& text, std::vector<std::string>& keep, size_t& faces, bool check_vt) {
      std::istringstream s(text);
      std::string line;
      while (std::getline(s, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.rfind("vt ", 0) == 0 || line.rfind("# UVs by seamgen", 0) == 0) continue;
        if (line.rfind("f ", 0) == 0) {
          ++faces;
          if (check_vt) {
            std::istringstream ls(line.substr(2));
            std::string tok;
            while (ls >> tok) {
              const size_t a = tok.find('/');
              CHECK((a != std::string::npos && a + 1 < tok.size() && tok[a + 1] != '/'));
            }
          }
          continue;
        }
        keep.push_back(line);
      }
    };
    split(slurp(in), keep_in, f_in, false);
    split(slurp(out), keep_out, f_out, true);
    CHECK(keep_in == keep_out);
    CHECK(f_out >= f_in);  // polygons an added cut runs through become triangles
    const auto e = nlohmann::json::parse(run("eval --json " + out).out);
    CHECK(e["input_faces_without_uv"] == 0);
    CHECK(e["metrics"]["validity"]["overlap_pairs"] == 0);
    ++checked;
  }
  CHECK(checked > 0);
}

TEST_CASE("seamgen cut --max-patch-tris decodes a part in patches; the atlas stays valid", "[cli][cut][model]") {
  // apps/examples/capsule.obj is one 600-triangle part: with a 150-triangle
  // limit it is decoded as patches (their boundaries become seams where a
  // chart would otherwise not be a disk), so the seams differ from the
  // whole-part decode, and the result is still a valid atlas.
  const std::string whole = dir() + "/whole.json", patched = dir() + "/patched.json";
  const std::string rep = dir() + "/patched_report.json", obj = dir() + "/patched.obj";
  REQUIRE(run("cut -q " + kExample + " --seams " + whole + " --greedy --max-patch-tris 0").code == 0);
  const Run r = run("cut -q " + kExample + " --seams " + patched + " --greedy --max-patch-tris 150 -o " + obj +
                    " --report " + rep);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto a = nlohmann::json::parse(slurp(whole)), b = nlohmann::json::parse(slurp(patched));
  CHECK(a["seam_edges"] != b["seam_edges"]);
  CHECK(nlohmann::json::parse(slurp(rep))["metrics"]["validity"]["valid"] == true);
  const Run bad = run("cut -q " + kExample + " --seams " + patched + " --max-patch-tris -5");
  CHECK(bad.code != 0);
}

TEST_CASE("seamgen cut --candidates K keeps the best of K seam sets and reports every one", "[cli][cut][model]") {
  const std::string rep = dir() + "/cand_report.json", obj = dir() + "/cand.obj";
  const Run r = run("cut -q " + kExample + " --candidates 8 --threads 1 -o " + obj + " --report " + rep);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(slurp(rep));
  CHECK(j["metrics"]["validity"]["valid"] == true);
  REQUIRE(j["candidates"].size() == 1);  // one part
  const auto& part = j["candidates"][0];
  REQUIRE(part["candidates"].size() == 8);
  const int chosen = part["chosen"];
  double lowest = 1e9;
  for (const auto& c : part["candidates"]) lowest = std::min(lowest, c["rank_sum"].get<double>());
  CHECK(part["candidates"][chosen]["rank_sum"].get<double>() == lowest);
  CHECK(j["atlas"]["charts"] == part["candidates"][chosen]["charts"]);
  // Without it the report's list is empty; with greedy decoding or out of range it is an error.
  const std::string rep1 = dir() + "/cand1_report.json";
  REQUIRE(run("cut -q " + kExample + " -o " + dir() + "/cand1.obj --report " + rep1).code == 0);
  CHECK(nlohmann::json::parse(slurp(rep1))["candidates"].empty());
  CHECK(run("cut -q " + kExample + " -o " + dir() + "/cand2.obj --candidates 2 --greedy").code != 0);
  CHECK(run("cut -q " + kExample + " -o " + dir() + "/cand3.obj --candidates 17").code != 0);
  CHECK_FALSE(fs::exists(dir() + "/cand2.obj"));
}

TEST_CASE("seamgen cut --keep-seams / --forbid-seams / --keep-sharp steer the seams", "[cli][cut][constraints]") {
  // The capsule's own UV seams, kept: every one is a final seam.
  const std::string uv_seams = dir() + "/keep_capsule_seams.json";
  REQUIRE(run("seams -q " + kExample + " -o " + uv_seams).code == 0);
  const nlohmann::json kept = nlohmann::json::parse(slurp(uv_seams))["seam_edges"];
  REQUIRE(kept.size() > 10);
  const std::string out_seams = dir() + "/kept_final.json", rep = dir() + "/kept_report.json";
  Run r = run("cut -q " + kExample + " --keep-seams " + uv_seams + " --seams " + out_seams + " --report " + rep);
  INFO(r.err);
  REQUIRE(r.code == 0);
  auto edge = [](const nlohmann::json& e) {
    const int a = e[0].get<int>(), b = e[1].get<int>();
    return std::pair<int, int>{std::min(a, b), std::max(a, b)};
  };
  std::set<std::pair<int, int>> final_edges, kept_edges;
  const nlohmann::json final_json = nlohmann::json::parse(slurp(out_seams));
  for (const auto& e : final_json["seam_edges"]) final_edges.insert(edge(e));
  for (const auto& e : kept) kept_edges.insert(edge(e));
  for (const auto& e : kept_edges) CHECK(final_edges.count(e));
  const nlohmann::json report = nlohmann::json::parse(slurp(rep));
  CHECK(report["constraints"]["kept_edges"].get<size_t>() >= kept.size());
  CHECK(report["metrics"]["validity"]["valid"] == true);

  // The same edges forbidden: none of them is cut, the atlas stays valid.
  const std::string forbid_seams = dir() + "/forbid_final.json", rep2 = dir() + "/forbid_report.json";
  r = run("cut -q " + kExample + " --forbid-seams " + uv_seams + " --seams " + forbid_seams + " --report " + rep2);
  REQUIRE(r.code == 0);
  const nlohmann::json report2 = nlohmann::json::parse(slurp(rep2));
  std::set<std::pair<int, int>> forced;
  for (const auto& e : report2["constraints"]["forced_edges"]) forced.insert(edge(e));
  const nlohmann::json forbid_json = nlohmann::json::parse(slurp(forbid_seams));
  for (const auto& e : forbid_json["seam_edges"]) {
    const std::pair<int, int> p = edge(e);
    CHECK((!kept_edges.count(p) || forced.count(p)));  // a forbidden edge is cut only when reported as forced
  }
  CHECK(report2["metrics"]["validity"]["valid"] == true);

  // Sharp edges kept; glTF input refuses vertex-id constraints.
  const std::string rep3 = dir() + "/sharp_report.json";
  REQUIRE(run("cut -q " + kExample + " --keep-sharp 30 --report " + rep3).code == 0);
  CHECK(nlohmann::json::parse(slurp(rep3))["constraints"]["kept_edges"].get<int>() > 0);

  // Bad constraint files: one line naming the file and the problem (and no
  // report; another test of this binary may have left an x.json).
  fs::remove(dir() + "/x.json");
  check_one_line_error(run("cut -q " + kExample + " --report " + dir() + "/x.json --keep-seams " +
                           write("bad_keep.json", "{\"seam_edges\": [[0, 383]]}")),
                       "bad_keep.json: seam edge (0, 383) is not an edge of the mesh");
  check_one_line_error(run("cut -q " + kExample + " --report " + dir() + "/x.json --forbid-seams " +
                           write("bad_forbid.json", "{\"seam_edges\": [[0, 100000]]}")),
                       "bad_forbid.json: vertex 100000 is not a vertex of");
  const std::string both = write("both.json", "{\"seam_edges\": [" + kept[0].dump() + "]}");
  check_one_line_error(run("cut -q " + kExample + " --report " + dir() + "/x.json --keep-seams " + both +
                           " --forbid-seams " + both),
                       "is both kept (" );
  CHECK(!fs::exists(dir() + "/x.json"));
  const Run usage = run("cut " + kExample + " --report " + dir() + "/y.json --keep-sharp 200");
  CHECK(usage.code == 2);
}

TEST_CASE("an OBJ written into another folder keeps its materials: mtllib rebased", "[cli][cut][materials]") {
  const fs::path in_dir = fs::path(dir()) / "mtl-in", out_dir = fs::path(dir()) / "mtl-out";
  fs::create_directories(in_dir / "tex");
  fs::create_directories(out_dir);
  std::ofstream(in_dir / "tex" / "wood.png") << "texture";
  std::ofstream(in_dir / "box.mtl") << "newmtl wood\nmap_Kd tex/wood.png\n";
  std::ofstream(in_dir / "box.obj")
      << "mtllib box.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
         "usemtl wood\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  // Next to the input: the OBJ's mtllib line as it was.
  REQUIRE(run("cut -q " + (in_dir / "box.obj").string() + " -o " + (in_dir / "box_uv.obj").string()).code == 0);
  CHECK(slurp((in_dir / "box_uv.obj").string()).find("mtllib box.mtl\n") != std::string::npos);
  // In another folder: the line resolves from there, and so does the texture.
  const Run r = run("cut -q " + (in_dir / "box.obj").string() + " -o " + (out_dir / "box_uv.obj").string());
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string text = slurp((out_dir / "box_uv.obj").string());
  std::istringstream s(text);
  std::string line, mtllib;
  while (std::getline(s, line))
    if (line.rfind("mtllib ", 0) == 0) mtllib = line.substr(7);
  CHECK(mtllib == "../mtl-in/box.mtl");
  const fs::path mtl = out_dir / mtllib;
  REQUIRE(fs::exists(mtl));
  CHECK(fs::exists(mtl.parent_path() / "tex" / "wood.png"));
  CHECK(text.find("usemtl wood") != std::string::npos);
}

TEST_CASE("seamgen eval --preview draws any UV'd mesh; --up z stands a z-up mesh upright", "[cli][eval][preview]") {
  // The capsule as exported (y up), and the same capsule turned z-up
  // ((x, y, z) -> (x, -z, y)) under the same file name in another folder.
  const fs::path y_dir = fs::path(dir()) / "up-y", z_dir = fs::path(dir()) / "up-z";
  fs::create_directories(y_dir);
  fs::create_directories(z_dir);
  fs::copy_file(kExample, y_dir / "capsule.obj", fs::copy_options::overwrite_existing);
  {
    std::istringstream s(slurp(kExample));
    std::ofstream out(z_dir / "capsule.obj");
    std::string line;
    while (std::getline(s, line)) {
      if (line.rfind("v ", 0) == 0) {
        std::istringstream v(line.substr(2));
        std::string x, y, z;
        v >> x >> y >> z;
        const std::string neg_z = z[0] == '-' ? z.substr(1) : "-" + z;
        out << "v " << x << " " << neg_z << " " << y << "\n";
      } else {
        out << line << "\n";
      }
    }
  }
  const std::string py = dir() + "/prev_y.png", pz = dir() + "/prev_z.png", pz_wrong = dir() + "/prev_z_wrong.png";
  Run r = run("eval " + (y_dir / "capsule.obj").string() + " -o " + dir() + "/ev_y.txt --preview " + py);
  INFO(r.err);
  REQUIRE(r.code == 0);
  REQUIRE(run("eval " + (z_dir / "capsule.obj").string() + " -o " + dir() + "/ev_z.txt --preview " + pz + " --up z")
              .code == 0);
  REQUIRE(run("eval " + (z_dir / "capsule.obj").string() + " -o " + dir() + "/ev_z2.txt --preview " + pz_wrong)
              .code == 0);
  const std::string a = slurp(py), b = slurp(pz), c = slurp(pz_wrong);
  CHECK(a.rfind("\x89PNG", 0) == 0);
  CHECK(a.size() > 10000);
  CHECK(a == b);  // turned upright: the same picture
  CHECK(a != c);  // drawn as if y were up: lying on its side
  // The eval text is not changed by --preview.
  CHECK(slurp(dir() + "/ev_y.txt").find("utilisation") != std::string::npos);
  // STL, the 3D-printing and CAD format, is drawn z up by default (--up
  // auto): the z-up capsule as ASCII STL, cut with a preview three ways.
  {
    std::vector<std::array<std::string, 3>> v;
    std::ostringstream stl;
    stl << "solid capsule\n";
    std::istringstream s(slurp((z_dir / "capsule.obj").string()));
    std::string line;
    while (std::getline(s, line)) {
      std::istringstream t(line.substr(std::min<size_t>(2, line.size())));
      if (line.rfind("v ", 0) == 0) {
        std::array<std::string, 3> p;
        t >> p[0] >> p[1] >> p[2];
        v.push_back(p);
      } else if (line.rfind("f ", 0) == 0) {
        std::vector<int> f;
        std::string c;
        while (t >> c) f.push_back(std::stoi(c.substr(0, c.find('/'))) - 1);
        for (size_t k = 1; k + 1 < f.size(); ++k) {
          stl << "facet normal 0 0 0\nouter loop\n";
          for (int q : {f[0], f[k], f[k + 1]}) stl << "vertex " << v[q][0] << " " << v[q][1] << " " << v[q][2] << "\n";
          stl << "endloop\nendfacet\n";
        }
      }
    }
    stl << "endsolid capsule\n";
    const std::string in = write("capsule_z.stl", stl.str());
    const std::string pa = dir() + "/stl_auto.png", pzz = dir() + "/stl_z.png", pyy = dir() + "/stl_y.png";
    for (const auto& [png, up] : std::vector<std::pair<std::string, std::string>>{{pa, ""}, {pzz, " --up z"}, {pyy, " --up y"}}) {
      const Run q = run("cut -q " + in + " -o " + dir() + "/stl_out.obj --greedy --preview " + png + up);
      INFO(q.err);
      REQUIRE(q.code == 0);
    }
    CHECK(slurp(pa) == slurp(pzz));
    CHECK(slurp(pa) != slurp(pyy));
  }
  // A mesh without UVs: one line of error, no PNG.
  const std::string bare = write("bare_prev.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  check_one_line_error(run("eval " + bare + " -o " + dir() + "/ev_bare.txt --preview " + dir() + "/bare.png"),
                       "no texture coordinates");
  CHECK(!fs::exists(dir() + "/bare.png"));
}

TEST_CASE("seamgen cut with bare file names (in the working directory)", "[cli][cut][materials]") {
  // Input and output named without a folder, and an output in a subfolder:
  // the working directory is their folder.
  const fs::path d = fs::path(dir()) / "bare-names";
  fs::create_directories(d / "sub");
  std::ofstream(d / "box.mtl") << "newmtl wood\n";
  std::ofstream(d / "box.obj") << "mtllib box.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                  "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  const std::string cmd = "cd " + d.string() + " && " + kBin + " cut -q box.obj -o box_uv.obj && " + kBin +
                          " cut -q box.obj -o sub/box_uv.obj 2>" + (d / "err.txt").string();
  const int st = std::system(cmd.c_str());
  INFO(slurp((d / "err.txt").string()));
  REQUIRE(WIFEXITED(st));
  CHECK(WEXITSTATUS(st) == 0);
  CHECK(slurp((d / "box_uv.obj").string()).find("mtllib box.mtl\n") != std::string::npos);
  CHECK(slurp((d / "sub" / "box_uv.obj").string()).find("mtllib ../box.mtl\n") != std::string::npos);
}

TEST_CASE("seamgen cut --resolution/--padding set the gap in texels; --no-rotate", "[cli][cut][packing]") {
  const std::string rep = dir() + "/pad_report.json";
  Run r = run("cut -q " + kExample + " --report " + rep + " --resolution 512 --padding 8");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(rep));
  CHECK(j["atlas"]["margin"].get<double>() == 8.0 / 512);
  CHECK(j["atlas"]["margin_used"].get<double>() == 8.0 / 512);
  // Usage errors: a padding needs a resolution, and excludes --margin.
  CHECK(run("cut -q " + kExample + " --report " + rep + " --padding 8").code == 2);
  CHECK(run("cut -q " + kExample + " --report " + rep + " --resolution 512 --padding 8 --margin 0.01").code == 2);
  CHECK(run("cut -q " + kExample + " --report " + rep + " --resolution 16 --padding 8").code == 2);  // half the square
  // --no-rotate changes the packing of a file whose charts turn, and stays valid.
  const std::string cubes = std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/fixture/cubes.obj";
  const std::string a = dir() + "/rot.obj", b = dir() + "/norot.obj";
  REQUIRE(run("cut -q " + cubes + " -o " + a).code == 0);
  REQUIRE(run("cut -q " + cubes + " -o " + b + " --no-rotate").code == 0);
  CHECK(slurp(a) != slurp(b));
  const Run e = run("eval " + b + " --json");
  REQUIRE(e.code == 0);
  CHECK(nlohmann::json::parse(e.out)["metrics"]["validity"]["valid"] == true);
}

TEST_CASE("seamgen cut lays a bent strip out straight; --straighten-strips 0 keeps the arc", "[cli][cut][packing]") {
  // A flat half ring (radii 1 and 1.06, 32 quads) with its own UVs as one
  // island, cut along them: one chart that flattens into an arc (no pack
  // splits, which would cut it in pieces).
  std::ostringstream obj;
  for (int i = 0; i <= 32; ++i)
    for (double r : {1.0, 1.06}) {
      const double a = M_PI * i / 32;
      obj << "v " << r * std::cos(a) << " " << r * std::sin(a) << " 0\n";
    }
  for (int i = 0; i <= 32; ++i)
    for (double r : {1.0, 1.06}) obj << "vt " << 0.5 + 0.4 * r * std::cos(M_PI * i / 32) << " " << 0.4 * r * std::sin(M_PI * i / 32) << "\n";
  for (int i = 0; i < 32; ++i) {
    const int a = 2 * i + 1, b = a + 1, c = a + 3, d = a + 2;
    obj << "f " << a << "/" << a << " " << b << "/" << b << " " << c << "/" << c << "\n";
    obj << "f " << a << "/" << a << " " << c << "/" << c << " " << d << "/" << d << "\n";
  }
  const std::string in = write("half_ring.obj", obj.str());
  auto cut = [&](const std::string& extra) {
    const std::string out = dir() + "/half_ring_out.obj", rep = dir() + "/half_ring.json";
    const Run r = run("cut -q " + in + " --uv-seams --pack-splits 0 -o " + out + " --report " + rep + " " + extra);
    INFO(r.err);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(slurp(rep));
    const Run e = run("eval --json " + out);
    REQUIRE(e.code == 0);
    const auto m = nlohmann::json::parse(e.out)["metrics"];
    CHECK(m["validity"]["valid"] == true);
    CHECK(m["charts"] == 1);
    return std::pair{j["atlas"]["straightened_strips"].get<int>(), m["comb_charts"].get<int>()};
  };
  CHECK(cut("") == std::pair{1, 0});                       // straight: no comb
  CHECK(cut("--straighten-strips 0") == std::pair{0, 1});  // the arc: a comb by eval's measure
  CHECK(run("cut -q " + in + " -o " + dir() + "/half_ring_2.obj --straighten-strips 2").code == 2);  // 0 or 1
}

TEST_CASE("seamgen cut --texel-density: one density for every asset, or a clear error", "[cli][cut][packing]") {
  const std::string rep = dir() + "/density_report.json", obj = dir() + "/density.obj";
  Run r = run("cut -q " + kExample + " --report " + rep + " -o " + obj + " --resolution 1024 --texel-density 20");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(rep));
  CHECK(j["atlas"]["uv_scale"].get<double>() == 20.0 / 1024);
  CHECK(j["atlas"]["max_uv_scale"].get<double>() > 20.0 / 1024);
  // Half the density: the same charts at half the size, a quarter of the UV area.
  const std::string obj10 = dir() + "/density10.obj";
  REQUIRE(run("cut -q " + kExample + " -o " + obj10 + " --resolution 1024 --texel-density 10").code == 0);
  const Run e20 = run("eval " + obj + " --json"), e10 = run("eval " + obj10 + " --json");
  REQUIRE(e20.code == 0);
  REQUIRE(e10.code == 0);
  const nlohmann::json m20 = nlohmann::json::parse(e20.out)["metrics"], m10 = nlohmann::json::parse(e10.out)["metrics"];
  CHECK(m20["validity"]["valid"] == true);
  CHECK(m10["validity"]["valid"] == true);
  CHECK(m20["charts"] == m10["charts"]);
  CHECK(m20["uv_area"].get<double>() / m10["uv_area"].get<double>() == Approx(4.0).epsilon(1e-4));
  // Too dense for the texture: one line of error, exit 1, nothing written.
  const std::string too = dir() + "/too_dense.obj";
  check_one_line_error(run("cut -q " + kExample + " -o " + too + " --resolution 1024 --texel-density 5000"),
                       "do not fit in the square");
  CHECK(!fs::exists(too));
  CHECK(run("cut -q " + kExample + " -o " + too + " --texel-density 20").code == 2);  // needs --resolution
}
