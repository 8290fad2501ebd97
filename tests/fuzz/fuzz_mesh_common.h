// Shared body of the mesh fuzz targets: the input bytes are written to a
// temporary file with the given extension (load_mesh reads files by path and
// picks the reader by extension), then loaded and built. seamgen::Error is the
// expected outcome for bad input; anything else (a crash, a sanitizer report,
// another exception, a hang) is a bug.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "base/error.h"
#include "mesh/mesh.h"

namespace seamgen_fuzz {

inline std::string temp_path(const char* ext) {
  // One file per process and extension, rewritten on every input.
  const char* dir = std::getenv("TMPDIR");
  std::string d = dir && *dir ? dir : "/tmp";
  return d + "/seamgen-fuzz-" + std::to_string(::getpid()) + ext;
}

inline void load_and_build(const uint8_t* data, size_t size, const char* ext) {
  const std::string path = temp_path(ext);
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    seamgen::InputMesh in = seamgen::load_mesh(path);
    seamgen::RepairReport rep;
    seamgen::Mesh m = seamgen::build_mesh(in, seamgen::BuildOptions{}, &rep);
    (void)rep.summary();
    // Every triangle must refer to a vertex of the result.
    for (const auto& t : m.tris)
      for (int v : t)
        if (v < 0 || static_cast<size_t>(v) >= m.num_vertices()) std::abort();
  } catch (const seamgen::Error&) {
  }
}

}  // namespace seamgen_fuzz
