// Outputs never destroy inputs: every output path of a seamgen run that
// names an input or another output is refused before anything is written
// (by device and inode, not by spelling); batch never writes over an input
// and gives every input its own outputs; devices and symbolic links survive
// an output written to them; a long legal output name is accepted.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "../apps/cli_util.h"

namespace fs = std::filesystem;
using namespace seamgen_cli_test;

namespace {

// A fresh folder with a copy of the bundled capsule as `name`.
std::string fresh(const std::string& sub, const std::string& name = "a.obj") {
  const fs::path d = fs::path(dir()) / sub;
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy_file(kExample, d / name);
  return d.string();
}

std::string q(const std::string& p) { return "'" + p + "'"; }

}  // namespace

TEST_CASE("an output that names the input is refused, the input untouched", "[robust][outputs]") {
  const std::string d = fresh("same");
  const std::string in = d + "/a.obj";
  const std::string before = slurp(in);
  fs::create_hard_link(in, d + "/hard.obj");
  fs::create_symlink(in, d + "/soft.obj");
  for (const std::string& opts :
       {"-o " + q(in), "-o " + q(d + "/./a.obj"), "-o " + q(d + "/hard.obj"), "-o " + q(d + "/soft.obj"),
        "--seams " + q(in), "--report " + q(in), "--preview " + q(in), "--parts " + q(in),
        "--seams " + q(d + "/s.json") + " -o " + q(d + "/../same/a.obj")}) {
    INFO(opts);
    const Run r = run("cut " + q(in) + " " + opts + " -q");
    check_one_line_error(r, "refusing to overwrite an input");
    CHECK(slurp(in) == before);
    CHECK_FALSE(fs::exists(d + "/s.json"));
  }
  // seams and eval: their -o and --parts.
  check_one_line_error(run("seams " + q(in) + " -o " + q(d + "/hard.obj")), "refusing to overwrite an input");
  check_one_line_error(run("seams " + q(in) + " --parts " + q(in)), "refusing to overwrite an input");
  check_one_line_error(run("eval " + q(in) + " -o " + q(d + "/soft.obj")), "refusing to overwrite an input");
  CHECK(slurp(in) == before);
  // --seams-from is an input too.
  REQUIRE(run("seams " + q(in) + " -o " + q(d + "/given.json")).code == 0);
  const Run r = run("cut " + q(in) + " --seams-from " + q(d + "/given.json") + " --seams " + q(d + "/given.json") +
                    " -o " + q(d + "/out.obj") + " -q");
  check_one_line_error(r, "--seams-from file");
  CHECK_FALSE(fs::exists(d + "/out.obj"));
}

TEST_CASE("two outputs of one run naming one file are refused", "[robust][outputs]") {
  const std::string d = fresh("twice");
  const std::string in = d + "/a.obj";
  const Run r = run("cut " + q(in) + " -o " + q(d + "/x.obj") + " --report " + q(d + "/./x.obj") + " -q");
  check_one_line_error(r, "named by both -o and --report");
  CHECK_FALSE(fs::exists(d + "/x.obj"));
  fs::create_symlink(d + "/r.json", d + "/link.json");
  const Run r2 = run("cut " + q(in) + " --seams " + q(d + "/r.json") + " --report " + q(d + "/link.json") + " -q");
  check_one_line_error(r2, "named by both --seams and --report");
}

TEST_CASE("outputs to a device or through a symbolic link keep the device and the link", "[robust][outputs]") {
  const std::string d = fresh("dev");
  const std::string in = d + "/a.obj";
  // A character device is written through (as root, replacing /dev/null
  // with a regular file would break the machine): a link to it stands in.
  fs::create_symlink("/dev/null", d + "/null.obj");
  REQUIRE(run("cut " + q(in) + " -o " + q(d + "/null.obj") + " -q").code == 0);
  CHECK(fs::is_symlink(d + "/null.obj"));
  CHECK(fs::is_character_file("/dev/null"));
  // A symbolic link to a regular file stays a link; the file it names gets the output.
  std::ofstream(d + "/target.json") << "old";
  fs::create_symlink(d + "/target.json", d + "/via.json");
  REQUIRE(run("cut " + q(in) + " --seams " + q(d + "/via.json") + " -q").code == 0);
  CHECK(fs::is_symlink(d + "/via.json"));
  CHECK(slurp(d + "/target.json").find("seam_edges") != std::string::npos);
  // A FIFO is written through, not replaced by a file.
  REQUIRE(mkfifo((d + "/pipe.json").c_str(), 0600) == 0);
  const int st = std::system(("cat " + q(d + "/pipe.json") + " > " + q(d + "/from_pipe.json") + " &").c_str());
  REQUIRE(st == 0);
  REQUIRE(run("cut " + q(in) + " --seams " + q(d + "/pipe.json") + " -q").code == 0);
  CHECK(fs::is_fifo(d + "/pipe.json"));
}

TEST_CASE("a legal output name of 250 bytes is written", "[robust][outputs]") {
  const std::string d = fresh("long");
  const std::string name = std::string(246, 'n') + ".obj";
  const Run r = run("cut " + q(d + "/a.obj") + " -o " + q(d + "/" + name) + " -q");
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(fs::is_regular_file(d + "/" + name));
}

TEST_CASE("stdout write errors fail the run", "[robust][outputs]") {
  if (!fs::exists("/dev/full")) return;
  const std::string d = fresh("full");
  const std::string in = d + "/a.obj";
  for (const std::string& cmd : {"seams " + q(in), "eval " + q(in) + " --json", "cut " + q(in) + " -o - -q"}) {
    INFO(cmd);
    const int st = std::system((kBin + " " + cmd + " > /dev/full 2>/dev/null").c_str());
    CHECK(WIFEXITED(st));
    CHECK(WEXITSTATUS(st) == 1);
  }
}

TEST_CASE("batch never writes over an input and gives each input its own outputs", "[robust][outputs][batch]") {
  SECTION("--out is the input folder") {
    const std::string d = fresh("batch_same");
    const std::string before = slurp(d + "/a.obj");
    const Run r = run("batch " + q(d) + " --out " + q(d) + " -q");
    CHECK(r.code == 1);
    CHECK(r.err.find("would overwrite an input") != std::string::npos);
    CHECK(slurp(d + "/a.obj") == before);
  }
  SECTION("a.obj, a.off and a.obj.obj get distinct outputs") {
    // a.obj and a.off share the stem "a", so they keep their extensions
    // (a.obj.obj, a.off.obj): the first is also what a.obj.obj would write.
    const std::string d = fresh("batch_names");
    fs::copy_file(d + "/a.obj", d + "/a.obj.obj");
    fs::copy_file(d + "/a.obj", d + "/b.obj");
    std::ofstream(d + "/a.off") << "OFF\n8 12 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                   "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n"
                                   "3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";
    const std::string out = fs::path(dir()) / "batch_names_out";
    fs::remove_all(out);
    const Run r = run("batch " + q(d) + " --out " + q(out) + " -q --jobs 1");
    INFO(r.err);
    REQUIRE(r.code == 0);
    std::set<std::string> objs;
    size_t lines = 0;
    std::ifstream log(out + "/batch.jsonl");
    for (std::string line; std::getline(log, line); ++lines) {
      const auto j = nlohmann::json::parse(line);
      CHECK(j["status"] == "ok");
      objs.insert(j["outputs"]["obj"].get<std::string>());
    }
    CHECK(lines == 4);
    CHECK(objs.size() == 4);  // four inputs, four different meshes written
    for (const std::string& o : objs) CHECK(fs::is_regular_file(o));
  }
}
