// libFuzzer target: arbitrary bytes as a glTF asset (.glb when they start with
// the GLB magic "glTF", else .gltf JSON) through GltfAsset::read, build_mesh on
// every mesh it found, new UVs on every corner and GltfAsset::write in both
// containers. seamgen::Error is the expected outcome for bad input; anything
// else (a crash, a sanitizer report, another exception, a hang) is a bug.
//
// The asset lies in a folder of its own beside a "secret" file: a buffer URI
// may name the folder's buf.bin (128 bytes, read) but nothing outside it
// (../secret.bin, %2e%2e/secret.bin, an absolute path, ...). Should the
// secret's bytes ever show up in what is written (an image's bufferView into
// such a buffer is carried through), the target aborts: a confinement hole.
#include <sys/stat.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "fuzz_mesh_common.h"
#include "io/gltf_io.h"

namespace {

constexpr char kSecret[] = "SEAMGEN-FUZZ-SECRET-BYTES-OUTSIDE-THE-ASSET-FOLDER";

void put(const std::string& path, const std::string& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::abort();
  std::fclose(f);
}

// <tmp>/seamgen-fuzz-PID.d/{secret.bin, asset/buf.bin}; returns the asset folder.
const std::string& asset_dir() {
  static const std::string dir = [] {
    const std::string root = seamgen_fuzz::temp_path(".d");
    ::mkdir(root.c_str(), 0700);
    ::mkdir((root + "/asset").c_str(), 0700);
    std::string secret;
    while (secret.size() < 128) secret += kSecret;
    secret.resize(128);
    put(root + "/secret.bin", secret);
    put(root + "/asset/buf.bin", std::string(128, '\x01'));
    return root + "/asset";
  }();
  return dir;
}

bool leaks_secret(const std::string& bytes) {
  const size_t n = 24;  // any 24 bytes of the pattern
  return std::search(bytes.begin(), bytes.end(), kSecret, kSecret + n) != bytes.end();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = asset_dir() + (glb ? "/asset.glb" : "/asset.gltf");
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    seamgen::GltfAsset asset = seamgen::GltfAsset::read(path);
    for (size_t i = 0; i < asset.meshes().size(); ++i) {
      const seamgen::GltfMesh& gm = asset.meshes()[i];
      try {
        seamgen::RepairReport rep;
        seamgen::Mesh m = seamgen::build_mesh(gm.soup, seamgen::BuildOptions{}, &rep);
        for (const auto& t : m.tris)
          for (int v : t)
            if (v < 0 || static_cast<size_t>(v) >= m.num_vertices()) std::abort();
      } catch (const seamgen::Error&) {
      }
      // One UV per soup corner; a different value per face, so every shared
      // vertex splits on write.
      std::vector<seamgen::Vec2> uv;
      for (size_t k = 0; k < gm.soup.num_faces(); ++k)
        for (uint32_t c = gm.soup.face_offsets[k]; c < gm.soup.face_offsets[k + 1]; ++c)
          uv.push_back({static_cast<double>(k % 7) / 7.0,
                        static_cast<double>(c - gm.soup.face_offsets[k]) / 3.0});
      try {
        asset.set_uvs(i, std::move(uv));
      } catch (const seamgen::Error&) {
      }
    }
    seamgen::GltfWriteOptions wo;
    for (int uv_set = 0; uv_set < 2; ++uv_set) {
      wo.uv_set = uv_set;
      for (bool binary : {false, true}) {
        wo.binary = binary;
        try {
          seamgen::GltfWriteReport rep;
          std::string bytes = asset.write(wo, &rep);
          if (rep.bytes != bytes.size()) std::abort();
          if (leaks_secret(bytes)) std::abort();
        } catch (const seamgen::Error&) {
        }
      }
    }
  } catch (const seamgen::Error&) {
  }
  return 0;
}
