// seamgen — the public file API over seamgen.h: mesh files and glTF assets
// in, the files the `seamgen` command writes out, as bytes.
//
//   seamgen::api::MeshFile f;
//   if (auto e = seamgen::api::load_mesh_file("chair.obj", &f)) fail(e.message);
//   std::unique_ptr<seamgen::api::Engine> engine;
//   seamgen::api::Engine::create({}, &engine);
//   std::unique_ptr<seamgen::api::FileCut> cut;
//   if (auto e = seamgen::api::FileCut::run(engine.get(), f, {}, &cut)) fail(e.message);
//   std::string obj;
//   cut->obj(&obj);  // chair.obj with the new UVs, line for line
//
// Like seamgen.h, only C++ standard-library types appear here, nothing is
// printed, and every function reports failure through Error (its message
// names the file and the problem). Nothing is written to disk: outputs come
// back as bytes for the caller to store.
//
// Formats read: OBJ (per-corner vt), PLY (per-vertex texcoords), OFF, STL
// (load_mesh_file) and glTF 2.0 .gltf / .glb (GltfCut, evaluate_file).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "seamgen/seamgen.h"

namespace seamgen::api {

// True for a path ending in .gltf or .glb (any letter case).
SEAMGEN_API bool is_gltf_path(const std::string& path);
// True for a path ending in .glb (any letter case).
SEAMGEN_API bool is_glb_path(const std::string& path);

// ─── mesh files ────────────────────────────────────────────────────────────

// A mesh file as read: every face and vertex of the file, in file order,
// nothing merged or dropped (cutting repairs, as cut() does).
struct SEAMGEN_API MeshFile {
  std::string path;                    // default "": the file read
  // Vertex i: positions[3i], [3i + 1], [3i + 2]. Default empty.
  std::vector<double> positions;
  // Face f has the corners face_offsets[f] .. face_offsets[f + 1] − 1
  // (3 or more; polygons stay polygons). Default empty (no faces).
  std::vector<uint32_t> face_offsets;
  // Vertex id of each corner, as the file names it (not range-checked).
  // Default empty.
  std::vector<int64_t> corner_vertex;
  // UV of corner c: corner_uvs[2c], [2c + 1], valid where corner_has_uv[c]
  // is 1 ((0, 0) elsewhere). Both default empty (no UVs).
  std::vector<double> corner_uvs;
  std::vector<uint8_t> corner_has_uv;
  bool has_uvs = false;                // default false: true when any corner has a UV
  // Face records with fewer than three distinct vertices the reader could
  // not hand over (counted as degenerate faces when cutting). Default 0.
  size_t reader_skipped_faces = 0;
  // The faces as triangles (each polygon fanned from its first corner):
  // triangle t is triangles[3t], [3t + 1], [3t + 2], with the UVs
  // triangle_uvs[6t .. 6t + 5] when has_uvs ((0, 0) where a corner has
  // none). Default empty. Filled by load_mesh_file; input() views them.
  std::vector<int64_t> triangles;
  std::vector<double> triangle_uvs;

  size_t vertex_count() const { return positions.size() / 3; }
  size_t face_count() const { return face_offsets.empty() ? 0 : face_offsets.size() - 1; }
  // The triangles as a MeshInput for cut() (float64 positions, int64
  // indices, per-corner UVs when has_uvs); valid while this object lives.
  MeshInput input() const;
};

// Reads an OBJ, PLY, OFF or STL file (by its extension, any letter case)
// into *out. Errors: kIo (missing or unreadable file), kFormat (unsupported
// extension, malformed file or a file without faces). Safe to call from
// several threads at once (the readers are serialised inside). *out is
// written only on success.
SEAMGEN_API Error load_mesh_file(const std::string& path, MeshFile* out);

// ─── cutting a mesh file ───────────────────────────────────────────────────

struct FileCutOptions {
  // Seams, decoding, repair and atlas, as for cut() (CutOptions' defaults);
  // reuse_valid_uvs is not used here, and compute_metrics = false leaves the
  // summary's and the report's metrics zero. Default CutOptions{}.
  CutOptions cut;
  // With SeamSource::kEdges: the file the seam edges came from, named in
  // error messages and as the seams JSON's and report's "seams_from".
  // Default "" ("edges").
  std::string seams_name;
  // The files CutOptions::keep_seams and forbid_seams came from, named in
  // error messages. Default "" (edges named by their index).
  std::string keep_name, forbid_name;
  // The up axis of preview_png()'s views (PreviewFileOptions::up_axis).
  // Default -1: by the file's format.
  int preview_up_axis = -1;
  // The folder the OBJ will be written to. Default "" = the input's own
  // folder. When it is another folder, every relative `mtllib` path is
  // rewritten to resolve from there, so the materials and their textures
  // are found.
  std::string output_dir;
};

// What a cut of a mesh file made, in numbers.
struct FileCutSummary {
  std::string repairs;            // default "": one line of what the repair changed ("no repairs needed" ...)
  std::string seams_from;         // default "": "model", "uv" or FileCutOptions::seams_name
  size_t source_seam_edges = 0;   // default 0: seams the atlas started from
  size_t seam_edges = 0;          // default 0: after the atlas added its cuts
  int charts = 0;                 // default 0
  int added_edges = 0;            // default 0: cuts the atlas added
  size_t kept_edges = 0;          // default 0: CutOptions' kept seams (keep_seams, sharp, UV seams), as mesh edges
  size_t forbidden_edges = 0;     // default 0: CutOptions::forbid_seams as mesh edges
  size_t forced_edges = 0;        // default 0: forbidden edges the atlas had to cut (the report lists them)
  size_t triangles = 0;           // default 0: of the repaired mesh
  double distortion = 0;          // default 0: mean area distortion of the result, 1 = ideal
  double angle_preservation = 0;  // default 0: 1 = conformal
  bool valid = false;             // default false: every face mapped, none flipped or zero-area, no overlap
  std::string validity;           // default "": "valid", "valid (2 charts keep holes)" or "not valid: 2 flipped, ..."
};

// One mesh file cut: repair → seams → atlas → metrics (the pipeline of
// cut()), kept so that each output can be made from it.
class SEAMGEN_API FileCut {
 public:
  // Cuts `file`. `engine` gives the model for SeamSource::kModel and may be
  // null for the other sources. Errors as for cut(); with kInputUvs a mesh
  // without UVs is kInvalidMesh ("FILE: --uv-seams, but the mesh has no
  // UVs"). *out is set only on success.
  static Error run(const Engine* engine, const MeshFile& file, const FileCutOptions& options,
                   std::unique_ptr<FileCut>* out);

  const FileCutSummary& summary() const;

  // The file with the new UVs, as OBJ text: an OBJ input is copied line by
  // line with its vt and f lines replaced; other formats are written anew.
  Error obj(std::string* out) const;
  // The final seams (source + added) as seams JSON: seam_edges, chains and
  // loops in the file's vertex ids, mesh, seams_from and, for the model, model.
  Error seams_json(std::string* out) const;
  // The loop-induced parts of the source seams: a part id per file face.
  Error parts_json(std::string* out) const;
  // The report: input, output (`output_path`, as named by the caller),
  // seams_from, model, repairs, atlas, obj, metrics (pretty-printed JSON).
  Error report_json(const std::string& output_path, std::string* out) const;
  // A preview PNG: four views of the mesh with its seams and the UV layout.
  Error preview_png(std::string* out) const;

  ~FileCut();
  FileCut(const FileCut&) = delete;
  FileCut& operator=(const FileCut&) = delete;

  struct Impl;

 private:
  explicit FileCut(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// ─── cutting a glTF asset ──────────────────────────────────────────────────

struct GltfCutOptions {
  // As for FileCut; seams come from the model (kModel) or each mesh's
  // TEXCOORD_0 (kInputUvs); kEdges is an error. Default CutOptions{}.
  CutOptions cut;
  // TEXCOORD set the new UVs go to: 0 replaces TEXCOORD_0, 1 keeps it and
  // adds TEXCOORD_1 (e.g. for lightmaps); a set must not leave a gap.
  // Default 0.
  int uv_set = 0;
  bool binary = false;  // default false: the asset as .gltf JSON; true = .glb
  // The folder the asset will be written to. Default "" = the input's own
  // folder. When it is another folder, relative image URIs are rewritten to
  // resolve from there (buffers are always written into the asset).
  std::string output_dir;
  // Meshes whose triangle primitives share a material (and so a texture)
  // share one atlas: their charts are packed together into [0,1]², at one
  // texel density, instead of each mesh filling the square and overlapping
  // the others in the shared texture. Meshes linked through a chain of
  // shared materials form one atlas. Default true; false = one atlas per
  // mesh.
  bool shared_atlas = true;
};

// One atlas per glTF mesh, or per group of meshes that share a material
// (GltfCutOptions::shared_atlas; their triangle primitives together, each
// mesh in the world space of its first node), written back into the asset
// as TEXCOORD_<uv_set>; the new asset keeps everything else of the input.
class SEAMGEN_API GltfCut {
 public:
  // Reads and cuts the asset at `path`. `engine` as for FileCut::run.
  // Errors: kIo / kFormat (unreadable asset), kInvalidMesh (no mesh with
  // triangles; kInputUvs and a mesh without TEXCOORD_0), kInvalidArgument
  // (a uv_set that leaves a gap). *out is set only on success.
  static Error run(const Engine* engine, const std::string& path, const GltfCutOptions& options,
                   std::unique_ptr<GltfCut>* out);

  // Totals over the meshes (distortion and angle preservation are
  // triangle-weighted means; validity starts "N meshes, ").
  const FileCutSummary& summary() const;
  // The new asset's bytes (.gltf JSON or .glb, as GltfCutOptions::binary).
  const std::string& asset() const;
  // The report: input, output (`output_path`), seams_from, repairs (totals),
  // meshes (per glTF mesh), gltf (the writer's counts); pretty-printed JSON.
  Error report_json(const std::string& output_path, std::string* out) const;

  ~GltfCut();
  GltfCut(const GltfCut&) = delete;
  GltfCut& operator=(const GltfCut&) = delete;

  struct Impl;

 private:
  explicit GltfCut(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// ─── seams of existing UVs ─────────────────────────────────────────────────

struct UvSeamsOptions {
  double weld_tolerance = 1e-6;  // default 1e-6, as CutOptions
  double uv_tolerance = 1e-5;    // default 1e-5, as CutOptions
  bool parts = false;            // default false; true also makes UvSeams::parts_json
};

struct UvSeams {
  std::string seams_json;  // default "": seam_edges, chains, loops (file vertex ids) and mesh, one line
  std::string parts_json;  // default "": the loop-induced parts with their chains (when asked for)
  std::string repairs;     // default "": one line of what the repair changed
  size_t seam_edges = 0;   // default 0
  size_t chains = 0;       // default 0
  size_t loops = 0;        // default 0: chains that close on themselves
};

// The seams of a mesh file's own UVs (edges whose two faces disagree on a
// UV) as chains in canonical order. Errors as load_mesh_file, and
// kInvalidMesh when the mesh has no UVs ("FILE: the mesh has no texture
// coordinates"). *out is written only on success.
SEAMGEN_API Error uv_seams_file(const std::string& path, const UvSeamsOptions& options, UvSeams* out);

// ─── metrics of existing UVs ───────────────────────────────────────────────

struct EvalOptions {
  double weld_tolerance = 1e-6;  // default 1e-6, as CutOptions
  double uv_tolerance = 1e-5;    // default 1e-5, as CutOptions
  bool overlaps = true;          // default true; false skips the UV overlap test
  bool json = false;             // default false: a table; true = pretty-printed JSON
  bool per_chart = false;        // default false; with json, adds every chart's metrics
  int uv_set = 0;                // default 0: glTF input, the TEXCOORD set measured
};

// The UV metrics (distortion, angle preservation, charts, compactness,
// convexity, seam length, jaggedness, validity) of a mesh file or glTF asset
// with UVs, as text. Errors as load_mesh_file, and kInvalidMesh when no
// mesh has UVs. *out is written only on success.
SEAMGEN_API Error evaluate_file(const std::string& path, const EvalOptions& options, std::string* out);

struct PreviewFileOptions {
  double weld_tolerance = 1e-6;  // default 1e-6, as CutOptions
  double uv_tolerance = 1e-5;    // default 1e-5, as CutOptions
  int uv_set = 0;                // default 0: glTF input, the TEXCOORD set shown
  // Which way is up in the views: 0 = +x, 1 = +y, 2 = +z; default -1 = by
  // the file's format: +z for STL (the 3D-printing and CAD convention), +y
  // for glTF (its spec) and the others (Blender's and most DCC tools' OBJ,
  // PLY and OFF export).
  int up_axis = -1;
};

// A preview PNG of any mesh file or glTF asset with UVs (ours, an artist's,
// another tool's), as `seamgen cut --preview` draws seamgen's own: four
// views with the seams (edges whose two faces disagree on a UV) and the UV
// layout with its charts. A glTF asset's meshes are drawn together. Errors
// as evaluate_file. *png is written only on success.
SEAMGEN_API Error preview_file(const std::string& path, const PreviewFileOptions& options, std::string* png);

// ─── weights files ─────────────────────────────────────────────────────────

// A model weights file's (.sgw) metadata and tensor table as text, without
// reading tensor data; verify = true also reads every tensor and checks the
// checksum. Errors: kFormat (missing, unreadable or malformed file).
SEAMGEN_API Error describe_weights(const std::string& path, bool verify, std::string* out);

}  // namespace seamgen::api
