// `seamgen cut IN -o OUT.obj [...]`: seams → a valid UV atlas → the mesh
// written back with UVs, plus optional seams JSON, report JSON (repairs,
// atlas report, metrics of the result), loop-induced parts and a preview.
//
// Seams come from the learned model (the embedded default, or --weights),
// decoded per part with --seed / --temperature / --greedy; or from
// --seams-from (the JSON `seamgen seams` writes, or {"chains": [[v, ...]]}),
// in the input file's vertex ids; or, with --uv-seams, from the mesh's own
// UVs.
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "commands.h"
#include "heap.h"
#include "pipeline.h"
#include "seamgen/seamgen.h"
#include "seamgen/seamgen_io.h"

namespace seamgen::cli {

namespace {

using nlohmann::json;

// Seam edges (pairs of the input file's vertex ids) from a seams JSON:
// {"seam_edges": [[a, b], ...]} or {"chains": [[v, ...], ...]}. Whether each
// pair is an edge of the repaired mesh is checked by the cut.
std::vector<std::array<uint32_t, 2>> read_seams(const std::string& path, const api::MeshFile& file) {
  std::ifstream f(path, std::ios::binary);
  if (!f)
    throw std::runtime_error(path + (std::filesystem::exists(path) ? ": cannot open for reading" : ": no such file"));
  json j;
  try {
    j = json::parse(f);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not valid JSON (" + std::string(e.what()).substr(0, 120) + ")");
  }
  auto id = [&](const json& v) {
    if (!v.is_number_integer()) throw std::runtime_error(path + ": vertex ids must be integers");
    const long long x = v.get<long long>();
    if (x < 0 || static_cast<size_t>(x) >= file.vertex_count())
      throw std::runtime_error(path + ": vertex " + std::to_string(x) + " is not a vertex of " + file.path +
                               " (it has " + std::to_string(file.vertex_count()) + ")");
    return static_cast<uint32_t>(x);
  };
  std::vector<std::array<uint32_t, 2>> edges;
  auto add = [&](const json& a, const json& b) {
    const uint32_t x = id(a);
    edges.push_back({x, id(b)});
  };
  if (j.is_object() && j.contains("seam_edges")) {
    if (!j["seam_edges"].is_array()) throw std::runtime_error(path + ": \"seam_edges\" must be an array");
    for (const auto& e : j["seam_edges"]) {
      if (!e.is_array() || e.size() != 2) throw std::runtime_error(path + ": a seam edge must be [a, b]");
      add(e[0], e[1]);
    }
  } else if (j.is_object() && j.contains("chains")) {
    if (!j["chains"].is_array()) throw std::runtime_error(path + ": \"chains\" must be an array");
    for (const auto& c : j["chains"]) {
      if (!c.is_array()) throw std::runtime_error(path + ": a chain must be an array of vertex ids");
      for (size_t i = 0; i + 1 < c.size(); ++i) add(c[i], c[i + 1]);
    }
  } else {
    throw std::runtime_error(path + ": expected {\"seam_edges\": [[a,b],...]} or {\"chains\": [[v,...],...]}");
  }
  return edges;
}

// The folder an output file goes to ("." for a bare name; "" without one).
std::string output_folder(const std::string& output) {
  if (output.empty() || output == "-") return "";
  const std::filesystem::path dir = std::filesystem::path(output).parent_path();
  return dir.empty() ? "." : dir.string();
}

// The cut options of CutArgs (OBJ and glTF paths alike); the seam source is
// set by the caller.
api::CutOptions cut_options(const CutArgs& a) {
  api::CutOptions o;
  o.seed = a.seed;
  o.temperature = a.temperature;
  o.greedy = a.greedy;
  o.threads = a.threads;
  o.max_patch_tris = a.max_patch_tris;
  o.margin = a.margin;
  o.rotate_charts = a.rotate_charts;
  o.uv_scale = a.uv_scale;
  o.weld_tolerance = a.weld;
  o.uv_tolerance = a.uv_tol;
  o.keep_sharp_degrees = a.keep_sharp;
  o.keep_uv_seams = a.keep_uv_seams;
  o.merge_slivers = a.merge_slivers;
  o.merge_tiny = a.merge_tiny;
  o.pack_splits = a.pack_splits;
  o.straighten_strips = a.straighten_strips;
  o.candidates = a.candidates;
  o.flatten_iterations = a.flatten_iterations;
  o.max_stretch = a.max_stretch;
  if (!a.quiet) {  // the library's warnings (margin reduced, token limit hit, ...) on stderr
    const std::string input = a.input;
    o.log = [input](api::LogLevel level, std::string_view message) {
      if (level != api::LogLevel::kWarning) return;
      static std::mutex mu;
      std::lock_guard<std::mutex> lock(mu);
      std::cerr << "seamgen: warning: " << input << ": " << message << "\n";
    };
  }
  return o;
}

// The engine of --weights ("" = the embedded model) and --f32-encoder:
// created once per pair for the process and shared by every thread (an
// Engine is immutable).
const api::Engine& engine_for(const CutArgs& a) {
  static std::mutex mu;
  static std::map<std::pair<std::string, bool>, std::unique_ptr<api::Engine>> engines;
  std::lock_guard<std::mutex> lock(mu);
  std::unique_ptr<api::Engine>& e = engines[{a.weights, a.bf16_encoder}];
  if (!e) {
    // The embedded weights a cut reads, on huge pages (heap.h) before the
    // first read of them.
    if (a.weights.empty() && a.bf16_encoder) {
      const api::ByteRange r = api::default_model_read_bytes();
      keep_on_huge_pages(r.data, r.size);
    }
    api::EngineOptions eo;
    eo.weights_path = a.weights;
    eo.bf16_encoder = a.bf16_encoder;
    std::unique_ptr<api::Engine> made;
    throw_if_failed(api::Engine::create(eo, &made));
    e = std::move(made);
  }
  return *e;
}

// The bytes one of the cut's output functions makes (fn(&bytes)).
template <class Fn>
std::string bytes_of(Fn&& fn) {
  std::string bytes;
  throw_if_failed(fn(&bytes));
  return bytes;
}

// glTF input: one atlas per glTF mesh, or per group of meshes that share a
// material (unless --atlas-per-mesh), written back into the asset as
// TEXCOORD_<uv_set>; the output keeps everything else of the input.
CutResult cut_pipeline_gltf(const CutArgs& a) {
  if (!a.seams_out.empty() || !a.parts_out.empty() || !a.preview_out.empty() || !a.seams_from.empty() ||
      !a.keep_seams.empty() || !a.forbid_seams.empty())
    throw std::runtime_error(a.input + ": --seams, --parts, --preview, --seams-from, --keep-seams and --forbid-seams "
                                       "take one mesh (OBJ, PLY, OFF, STL), not a glTF asset");
  if (!a.output.empty() && !api::is_gltf_path(a.output))
    throw std::runtime_error(a.output + ": a glTF input is written as .gltf or .glb");
  api::GltfCutOptions o;
  o.cut = cut_options(a);
  o.cut.seams = a.uv_seams ? api::SeamSource::kInputUvs : api::SeamSource::kModel;
  o.uv_set = a.uv_set;
  o.shared_atlas = a.shared_atlas;
  o.binary = api::is_glb_path(a.output);
  o.output_dir = output_folder(a.output);
  std::unique_ptr<api::GltfCut> cut;
  throw_if_failed(api::GltfCut::run(a.uv_seams ? nullptr : &engine_for(a), a.input, o, &cut), a.input);
  CutResult res;
  res.summary = cut->summary();
  if (!a.output.empty()) res.outputs.push_back({a.output, cut->asset()});
  if (!a.report_out.empty()) {
    res.outputs.push_back({a.report_out, bytes_of([&](std::string* b) { return cut->report_json(a.output, b); })});
  }
  return res;
}

}  // namespace

CutResult cut_pipeline(const CutArgs& a) {
  if (api::is_gltf_path(a.input)) return cut_pipeline_gltf(a);
  if (api::is_gltf_path(a.output))
    throw std::runtime_error(a.output + ": glTF output needs a glTF input (.gltf or .glb)");
  api::MeshFile file;
  throw_if_failed(api::load_mesh_file(a.input, &file));
  api::FileCutOptions o;
  o.cut = cut_options(a);
  o.output_dir = output_folder(a.output);
  o.preview_up_axis = a.up_axis;
  if (!a.seams_from.empty()) {
    o.cut.seams = api::SeamSource::kEdges;
    o.cut.seam_edges = read_seams(a.seams_from, file);
    o.seams_name = a.seams_from;
  } else if (a.uv_seams) {
    o.cut.seams = api::SeamSource::kInputUvs;
  } else {
    o.cut.seams = api::SeamSource::kModel;
  }
  if (!a.keep_seams.empty()) {
    o.cut.keep_seams = read_seams(a.keep_seams, file);
    o.keep_name = a.keep_seams;
  }
  if (!a.forbid_seams.empty()) {
    o.cut.forbid_seams = read_seams(a.forbid_seams, file);
    o.forbid_name = a.forbid_seams;
  }
  const api::Engine* engine = o.cut.seams == api::SeamSource::kModel ? &engine_for(a) : nullptr;
  std::unique_ptr<api::FileCut> cut;
  throw_if_failed(api::FileCut::run(engine, file, o, &cut), a.input);

  // Everything is computed before anything is written.
  CutResult res;
  res.summary = cut->summary();
  std::vector<std::pair<std::string, std::string>>& outputs = res.outputs;
  const api::FileCut& c = *cut;
  if (!a.output.empty()) outputs.push_back({a.output, bytes_of([&](std::string* b) { return c.obj(b); })});
  if (!a.seams_out.empty())
    outputs.push_back({a.seams_out, bytes_of([&](std::string* b) { return c.seams_json(b); })});
  if (!a.parts_out.empty())
    outputs.push_back({a.parts_out, bytes_of([&](std::string* b) { return c.parts_json(b); })});
  if (!a.report_out.empty())
    outputs.push_back({a.report_out, bytes_of([&](std::string* b) { return c.report_json(a.output, b); })});
  if (!a.preview_out.empty())
    outputs.push_back({a.preview_out, bytes_of([&](std::string* b) { return c.preview_png(b); })});
  return res;
}

void add_packing_options(CLI::App* cmd, CutArgs& a) {
  cmd->add_option("--resolution", a.resolution, "Texture size in texels (PX x PX), for --padding")
      ->check(CLI::Range(1, 1 << 16));
  cmd->add_option("--padding", a.padding,
                  "Gap between charts and to the border in texels of a --resolution texture (so mip-maps do not "
                  "bleed); instead of --margin")
      ->check(CLI::Range(0, 1 << 14));
  cmd->add_option("--texel-density", a.texel_density,
                  "Texels per unit of mesh length in a --resolution texture, the same for every asset (default: "
                  "the charts fill the square)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("!--no-rotate", a.rotate_charts,
                "No 90 degree turns while packing (each chart stays in the orientation of its smallest box)");
}

void resolve_packing_options(CLI::App* cmd, CutArgs& a) {
  if (a.texel_density > 0) {
    if (a.resolution <= 0) throw CLI::ValidationError("--texel-density", "needs --resolution (the texture size)");
    a.uv_scale = a.texel_density / a.resolution;
  }
  if (a.padding < 0) {
    if (a.resolution > 0 && a.texel_density <= 0)
      throw CLI::ValidationError("--resolution", "needs --padding or --texel-density");
    return;
  }
  if (a.resolution <= 0) throw CLI::ValidationError("--padding", "needs --resolution (the texture size in texels)");
  if (cmd->count("--margin") > 0) throw CLI::ValidationError("--padding", "give either --padding or --margin");
  a.margin = static_cast<double>(a.padding) / a.resolution;
  if (a.margin > 0.2)
    throw CLI::ValidationError("--padding", std::to_string(a.padding) + " texels of " + std::to_string(a.resolution) +
                                                " is more than the largest margin (0.2 of the square)");
}

void check_cut_outputs(const CutArgs& a) {
  check_outputs({{"input file", a.input},
                 {"--seams-from file", a.seams_from},
                 {"--keep-seams file", a.keep_seams},
                 {"--forbid-seams file", a.forbid_seams},
                 {"--weights file", a.weights}},
                {{"-o", a.output}, {"--seams", a.seams_out}, {"--report", a.report_out},
                 {"--preview", a.preview_out}, {"--parts", a.parts_out}});
}

void write_cut_outputs(const CutResult& r) {
  for (const auto& [path, text] : r.outputs) {  // a missing folder fails before anything is written
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (path != "-" && !dir.empty() && !std::filesystem::is_directory(dir, ec))
      throw std::runtime_error(path + ": folder " + dir.string() + " does not exist");
  }
  for (const auto& [path, text] : r.outputs) write_output(path, text);
}

namespace {

void run_cut(const CutArgs& a) {
  check_cut_outputs(a);
  const CutResult r = cut_pipeline(a);
  write_cut_outputs(r);
  if (!a.quiet) {
    const api::FileCutSummary& s = r.summary;
    std::cerr << "seamgen: " << a.input << ": " << s.repairs << "\n";
    std::cerr << "seamgen: " << s.source_seam_edges << " seam edges (" << s.seams_from << ") -> " << s.charts
              << " charts, " << s.added_edges << " edges added; distortion " << s.distortion
              << ", angle preservation " << s.angle_preservation << "; " << s.validity << " -> "
              << r.outputs.front().first << "\n";
    if (s.kept_edges || s.forbidden_edges)
      std::cerr << "seamgen: " << s.kept_edges << " kept and " << s.forbidden_edges << " forbidden seam edges"
                << (s.forced_edges ? "; " + std::to_string(s.forced_edges) +
                                         " forbidden edges had to be cut (a chart could not be flattened without "
                                         "them; the report lists them)"
                                   : std::string())
                << "\n";
  }
}

}  // namespace

void register_cut(CLI::App& root, Action& run) {
  auto args = std::make_shared<CutArgs>();
  CLI::App* cmd = root.add_subcommand(
      "cut", "Cut seams and build a UV atlas: writes the mesh with UVs (OBJ), optionally seams, report, parts and "
             "a preview PNG");
  cmd->add_option("input", args->input, "Mesh (.obj, .ply, .off, .stl) or glTF asset (.gltf, .glb)")->required();
  cmd->add_option("-o,--output", args->output, "Output OBJ with UVs (.gltf / .glb for a glTF input)");
  cmd->add_option("--uv-set", args->uv_set,
                  "glTF: the TEXCOORD set the UVs go to (0 replaces TEXCOORD_0; 1 keeps it and adds TEXCOORD_1, "
                  "for lightmaps)")
      ->capture_default_str()
      ->check(CLI::Range(0, 31));
  cmd->add_flag("!--atlas-per-mesh", args->shared_atlas,
                "glTF: one atlas per mesh, each filling [0,1]^2 (default: meshes that share a material share one "
                "atlas, so their UVs do not overlap in the shared texture)");
  cmd->add_option("--seams", args->seams_out, "Write the final seams (input + added) as seams JSON");
  cmd->add_option("--report", args->report_out, "Write a JSON report: repairs, atlas, metrics of the result");
  cmd->add_option("--preview", args->preview_out, "Write a preview PNG (four views with seams, UV layout)");
  add_up_option(cmd, args->up_axis);
  cmd->add_option("--parts", args->parts_out, "Write the loop-induced part segmentation (part id per input face)");
  cmd->add_option("--seams-from", args->seams_from,
                  "Use these seams (JSON of `seamgen seams`: seam_edges or chains, input vertex ids) instead of "
                  "the model's");
  cmd->add_flag("--uv-seams", args->uv_seams, "Use the mesh's own UV seams instead of the model's");
  cmd->add_option("--keep-seams", args->keep_seams,
                  "Seams to keep (seams JSON: seam_edges or chains, input vertex ids): always seams; the model "
                  "continues around them");
  cmd->add_option("--forbid-seams", args->forbid_seams,
                  "Edges never to cut (seams JSON): the model cannot choose them and the atlas cuts one only where "
                  "a chart cannot be flattened otherwise (the report lists those)");
  cmd->add_option("--keep-sharp", args->keep_sharp,
                  "Edges whose faces' normals differ by more than DEG degrees are kept seams (0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 180.0));
  cmd->add_flag("--keep-uv-seams", args->keep_uv_seams,
                "Keep the mesh's own UV seams and let the model add to them");
  cmd->add_option("--merge-slivers", args->merge_slivers,
                  "Join charts less compact than C (4 pi area / perimeter^2; 0.1 = slivers and combs) to a "
                  "neighbour when the union is a disk that flattens (0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--merge-tiny", args->merge_tiny,
                  "Join charts of at most N triangles (confetti the model's seams cut out of a surface) to a "
                  "neighbour when the union is a disk that flattens; not for given seams (0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  cmd->add_option("--pack-splits", args->pack_splits,
                  "Rounds of splitting the charts that span the square in two when that packs them larger "
                  "(10% more UV area per added chart; 0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 16));
  cmd->add_option("--straighten-strips", args->straighten_strips,
                  "Lay out bent strips (a ring or a strap flattened into an arc) straight when that keeps the "
                  "stretch bound and a mean conformal distortion of at most 1.25 (0 = off)")
      ->capture_default_str()
      ->check(CLI::IsMember({"0", "1"}));
  cmd->add_option("--flatten-iterations", args->flatten_iterations,
                  "Distortion-lowering (ARAP) steps after the conformal LSCM map of each chart (0 = LSCM only)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--max-stretch", args->max_stretch,
                  "Split a chart further while its largest triangle area stretch stays above S")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e6));
  cmd->add_option("--weights", args->weights, "Model weights file (default: the model embedded in seamgen)");
  cmd->add_option("--seed", args->seed, "Sampling seed (part c uses a seed derived from it)")
      ->capture_default_str()
      ->check(whole_number);
  cmd->add_option("--temperature", args->temperature, "Sampling temperature")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 10.0));
  cmd->add_flag("--greedy", args->greedy, "Greedy decoding (no sampling)");
  cmd->add_option("--candidates", args->candidates,
                  "Decode K sampled seam sets per part side by side, flatten each and keep the best (lowest rank "
                  "sum over distortion, angle distortion, charts, seam length, compactness, jaggedness; the "
                  "report lists every candidate's scores); 1 = off")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  cmd->add_flag("!--f32-encoder", args->bf16_encoder,
                "f32 products in the per-part encoder: the reference numerics (the same seams as the trainer's "
                "sampler); the default is bf16 products, faster, the same seam quality");
  cmd->add_flag("--bf16-encoder", args->bf16_encoder, "bf16 products in the per-part encoder (the default)")->group("");
  cmd->add_option("--threads", args->threads, "Parts decoded in parallel (0 = all cores)")->capture_default_str();
  cmd->add_option("--max-patch-tris", args->max_patch_tris,
                  "Parts with more triangles are decoded in patches of at most this many (0 = whole parts)")
      ->check(CLI::Range(0, 1 << 30))
      ->capture_default_str();
  cmd->add_option("--margin", args->margin, "Gap between charts in the [0,1] square")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.2));
  add_packing_options(cmd, *args);
  cmd->add_option("--weld-tolerance", args->weld,
                  "Merge vertices closer than this fraction of the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_option("--uv-tolerance", args->uv_tol, "UVs closer than this (relative to the UV extent) are equal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  cmd->callback([cmd, args, &run] {
    resolve_packing_options(cmd, *args);
    if (args->output.empty() && args->seams_out.empty() && args->report_out.empty() && args->preview_out.empty() &&
        args->parts_out.empty())
      throw CLI::ValidationError("cut", "give at least one output: -o OUT.obj, --seams, --report, --preview or --parts");
    if (!args->seams_from.empty() && args->uv_seams)
      throw CLI::ValidationError("cut", "--seams-from and --uv-seams exclude each other");
    if (args->keep_uv_seams && args->uv_seams)
      throw CLI::ValidationError("cut", "--keep-uv-seams adds to the model's seams; --uv-seams uses the UV seams alone");
    run = [args] { run_cut(*args); };
  });
}

}  // namespace seamgen::cli
