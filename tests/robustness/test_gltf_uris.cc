// A glTF's external buffer URIs are confined to the asset's own folder: no
// path trick reads a file outside it, the working directory is never
// searched, only regular files are read, and the error says nothing about a
// refused file (whether it exists, how large it is).
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "../gltf/gltf_fixture.h"
#include "base/error.h"
#include "io/gltf_io.h"

namespace fs = std::filesystem;
using namespace gltf_test;
using seamgen::GltfAsset;

namespace {

struct Dirs {
  fs::path top, asset, outside;
  Dirs() {
    std::string t = (fs::temp_directory_path() / "seamgen-uris-XXXXXX").string();
    top = mkdtemp(t.data());
    asset = top / "asset";
    outside = top / "outside";
    fs::create_directories(asset / "sub");
    fs::create_directories(outside);
  }
  ~Dirs() {
    std::error_code ec;
    fs::remove_all(top, ec);
  }
};

void put(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }
std::string bytes_of(const std::vector<uint8_t>& b) { return std::string(b.begin(), b.end()); }

// The test scene as a .gltf whose one buffer is the external file `uri`.
std::string with_uri(const Builder& b, const std::string& uri) {
  json j = json::parse(b.gltf());
  j["buffers"][0]["uri"] = uri;
  return j.dump();
}

std::string read_error(const fs::path& gltf) {
  try {
    GltfAsset::read(gltf.string());
  } catch (const seamgen::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("glTF buffer URIs: files inside the asset's folder are read", "[robust][gltf][uri]") {
  Dirs d;
  const Builder b = test_scene(kUShort);
  put(d.asset / "buf.bin", bytes_of(b.bin));
  put(d.asset / "sub" / "my buf.bin", bytes_of(b.bin));
  for (const std::string uri : {"buf.bin", "./buf.bin", "sub/my%20buf.bin", "sub/../buf.bin", "sub/./my buf.bin"}) {
    INFO(uri);
    put(d.asset / "a.gltf", with_uri(b, uri));
    const GltfAsset a = GltfAsset::read((d.asset / "a.gltf").string());
    CHECK(a.meshes().size() == 3);
  }
}

TEST_CASE("glTF buffer URIs: nothing outside the asset's folder is read", "[robust][gltf][uri]") {
  Dirs d;
  const Builder b = test_scene(kUShort);
  // A file outside with exactly the bytes the buffer wants: reading it would
  // succeed, so only the confinement stops it.
  put(d.outside / "secret.bin", bytes_of(b.bin));
  fs::create_symlink(d.outside / "secret.bin", d.asset / "link.bin");
  fs::create_directory_symlink(d.outside, d.asset / "linkdir");
  const std::string abs = (d.outside / "secret.bin").string();
  for (const std::string& uri : {std::string("../outside/secret.bin"), std::string("%2e%2e/outside/secret.bin"),
                                std::string("%2E%2E%2Foutside%2Fsecret.bin"), std::string("sub/../../outside/secret.bin"),
                                abs, "file://" + abs, std::string("link.bin"), std::string("linkdir/secret.bin"),
                                std::string("~/../../") + abs.substr(1)}) {
    INFO(uri);
    put(d.asset / "a.gltf", with_uri(b, uri));
    const std::string msg = read_error(d.asset / "a.gltf");
    REQUIRE_FALSE(msg.empty());
    CHECK(msg.find("a.gltf") != std::string::npos);
    CHECK(msg.find("inside the asset's folder") != std::string::npos);
    CHECK(msg.find(std::to_string(b.bin.size())) == std::string::npos);  // no size of the refused file
    CHECK(msg.find('\n') == std::string::npos);
  }
}

TEST_CASE("glTF buffer URIs: a refused file's existence is not revealed", "[robust][gltf][uri]") {
  Dirs d;
  const Builder b = test_scene(kUShort);
  put(d.outside / "there.bin", "x");  // wrong size: tinygltf itself would report "but got 1"
  put(d.asset / "a.gltf", with_uri(b, "../outside/there.bin"));
  std::string exists = read_error(d.asset / "a.gltf");
  put(d.asset / "a.gltf", with_uri(b, "../outside/gone.bin"));
  std::string missing = read_error(d.asset / "a.gltf");
  REQUIRE_FALSE(exists.empty());
  CHECK(exists.find("got") == std::string::npos);
  // The two messages differ only in the name.
  exists.replace(exists.find("there.bin"), 9, "NAME");
  missing.replace(missing.find("gone.bin"), 8, "NAME");
  CHECK(exists == missing);
}

TEST_CASE("glTF buffer URIs: the working directory is never searched", "[robust][gltf][uri]") {
  Dirs d;
  const Builder b = test_scene(kUShort);
  put(d.outside / "only_here.bin", bytes_of(b.bin));
  put(d.asset / "a.gltf", with_uri(b, "only_here.bin"));
  const fs::path cwd = fs::current_path();
  fs::current_path(d.outside);
  const std::string msg = read_error(d.asset / "a.gltf");
  fs::current_path(cwd);
  CHECK(msg.find("only_here.bin") != std::string::npos);
  CHECK(msg.find("inside the asset's folder") != std::string::npos);
}

TEST_CASE("glTF buffer URIs: only regular files, never a FIFO or a device", "[robust][gltf][uri]") {
  Dirs d;
  const Builder b = test_scene(kUShort);
  REQUIRE(mkfifo((d.asset / "pipe.bin").c_str(), 0600) == 0);  // opening it would block for ever
  fs::create_directory(d.asset / "dir.bin");
  fs::create_symlink("/dev/zero", d.asset / "zero.bin");
  for (const std::string uri : {"pipe.bin", "dir.bin", "zero.bin"}) {
    INFO(uri);
    put(d.asset / "a.gltf", with_uri(b, uri));
    CHECK(read_error(d.asset / "a.gltf").find("inside the asset's folder") != std::string::npos);
  }
}
