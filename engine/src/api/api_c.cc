// The C API (seamgen/seamgen_c.h): opaque handles over seamgen::api.
#include "seamgen/seamgen_c.h"

#include <memory>
#include <new>
#include <string>

#include "seamgen/seamgen.h"

namespace api = seamgen::api;

struct seamgen_engine {
  std::unique_ptr<api::Engine> engine;
  std::string summary;  // model_summary(), kept for seamgen_engine_summary
};

struct seamgen_result {
  api::CutResult r;
};

namespace {

thread_local std::string g_last_error;

seamgen_status finish(const api::Error& e) {
  if (e) g_last_error = e.message;
  return static_cast<seamgen_status>(e.status);
}

seamgen_status fail(seamgen_status s, const char* msg) {
  g_last_error = msg;
  return s;
}

}  // namespace

extern "C" {

const char* seamgen_version(void) { return api::version(); }

const char* seamgen_status_string(seamgen_status status) {
  return api::status_string(static_cast<api::Status>(status));
}

const char* seamgen_stage_string(seamgen_stage stage) { return api::stage_string(static_cast<api::Stage>(stage)); }

const char* seamgen_last_error(void) { return g_last_error.c_str(); }

void seamgen_mesh_init(seamgen_mesh* m) {
  if (!m) return;
  const api::MeshInput d;
  m->positions = d.positions;
  m->position_type = static_cast<int>(d.position_type);
  m->position_stride = d.position_stride;
  m->vertex_count = d.vertex_count;
  m->indices = d.indices;
  m->index_type = static_cast<int>(d.index_type);
  m->triangle_stride = d.triangle_stride;
  m->triangle_count = d.triangle_count;
  m->uvs = d.uvs;
  m->uv_type = static_cast<int>(d.uv_type);
  m->uv_stride = d.uv_stride;
  m->uv_layout = static_cast<int>(d.uv_layout);
}

void seamgen_options_init(seamgen_options* o) {
  if (!o) return;
  const api::CutOptions d;
  o->seams = static_cast<int>(d.seams);
  o->seam_edges = nullptr;
  o->seam_edge_count = 0;
  o->reuse_valid_uvs = d.reuse_valid_uvs;
  o->seed = d.seed;
  o->temperature = d.temperature;
  o->greedy = d.greedy;
  o->threads = d.threads;
  o->weld_tolerance = d.weld_tolerance;
  o->area_tolerance = d.area_tolerance;
  o->uv_tolerance = d.uv_tolerance;
  o->margin = d.margin;
  o->max_stretch = d.max_stretch;
  o->flatten_iterations = d.flatten_iterations;
  o->keep_holes = d.keep_holes;
  o->rotate_charts = d.rotate_charts;
  o->compute_metrics = d.compute_metrics;
  o->progress = nullptr;
  o->progress_user = nullptr;
  o->log = nullptr;
  o->log_user = nullptr;
  o->max_patch_tris = d.max_patch_tris;
  o->keep_seams = nullptr;
  o->keep_seam_count = 0;
  o->forbid_seams = nullptr;
  o->forbid_seam_count = 0;
  o->keep_sharp_degrees = d.keep_sharp_degrees;
  o->keep_uv_seams = d.keep_uv_seams;
  o->merge_slivers = d.merge_slivers;
  o->uv_scale = d.uv_scale;
  o->candidates = d.candidates;
  o->pack_splits = d.pack_splits;
  o->merge_tiny = d.merge_tiny;
  o->straighten_strips = d.straighten_strips;
}

void seamgen_engine_options_init(seamgen_engine_options* o) {
  if (!o) return;
  const api::EngineOptions d;
  o->weights_path = nullptr;
  o->bf16_encoder = d.bf16_encoder;
}

seamgen_status seamgen_engine_create(const char* weights_path, seamgen_engine** out) {
  seamgen_engine_options o;
  seamgen_engine_options_init(&o);
  o.weights_path = weights_path;
  return seamgen_engine_create_with(&o, out);
}

seamgen_status seamgen_engine_create_with(const seamgen_engine_options* options, seamgen_engine** out) {
  if (!out) return fail(SEAMGEN_ERROR_INVALID_ARGUMENT, "out is NULL");
  try {
    api::EngineOptions eo;
    if (options) {
      if (options->weights_path) eo.weights_path = options->weights_path;
      eo.bf16_encoder = options->bf16_encoder != 0;
    }
    auto h = std::make_unique<seamgen_engine>();
    const api::Error e = api::Engine::create(eo, &h->engine);
    if (e) return finish(e);
    h->summary = h->engine->model_summary();
    *out = h.release();
    return SEAMGEN_OK;
  } catch (const std::bad_alloc&) {
    return fail(SEAMGEN_ERROR_INTERNAL, "out of memory");
  }
}

const char* seamgen_engine_summary(const seamgen_engine* engine) { return engine ? engine->summary.c_str() : ""; }

void seamgen_engine_destroy(seamgen_engine* engine) { delete engine; }

seamgen_status seamgen_cut(const seamgen_engine* engine, const seamgen_mesh* mesh, const seamgen_options* options,
                           seamgen_result** out) {
  if (!engine) return fail(SEAMGEN_ERROR_INVALID_ARGUMENT, "engine is NULL");
  if (!mesh) return fail(SEAMGEN_ERROR_INVALID_ARGUMENT, "mesh is NULL");
  if (!out) return fail(SEAMGEN_ERROR_INVALID_ARGUMENT, "out is NULL");
  seamgen_options defaults;
  if (!options) {
    seamgen_options_init(&defaults);
    options = &defaults;
  }
  try {
    api::MeshInput in;
    in.positions = mesh->positions;
    in.position_type = static_cast<api::RealType>(mesh->position_type);
    in.position_stride = mesh->position_stride;
    in.vertex_count = mesh->vertex_count;
    in.indices = mesh->indices;
    in.index_type = static_cast<api::IndexType>(mesh->index_type);
    in.triangle_stride = mesh->triangle_stride;
    in.triangle_count = mesh->triangle_count;
    in.uvs = mesh->uvs;
    in.uv_type = static_cast<api::RealType>(mesh->uv_type);
    in.uv_stride = mesh->uv_stride;
    in.uv_layout = static_cast<api::UvLayout>(mesh->uv_layout);

    api::CutOptions o;
    o.seams = static_cast<api::SeamSource>(options->seams);
    if (options->seam_edge_count > 0) {
      if (!options->seam_edges) return fail(SEAMGEN_ERROR_INVALID_ARGUMENT, "seam_edges is NULL");
      o.seam_edges.resize(options->seam_edge_count);
      for (size_t i = 0; i < options->seam_edge_count; ++i)
        o.seam_edges[i] = {options->seam_edges[2 * i], options->seam_edges[2 * i + 1]};
    }
    auto pairs = [](const uint32_t* ids, size_t n, std::vector<std::array<uint32_t, 2>>& to) {
      if (n == 0) return true;
      if (!ids) return false;
      to.resize(n);
      for (size_t i = 0; i < n; ++i) to[i] = {ids[2 * i], ids[2 * i + 1]};
      return true;
    };
    if (!pairs(options->keep_seams, options->keep_seam_count, o.keep_seams))
      return fail(SEAMGEN_ERROR_INVALID_ARGUMENT, "keep_seams is NULL");
    if (!pairs(options->forbid_seams, options->forbid_seam_count, o.forbid_seams))
      return fail(SEAMGEN_ERROR_INVALID_ARGUMENT, "forbid_seams is NULL");
    o.keep_sharp_degrees = options->keep_sharp_degrees;
    o.keep_uv_seams = options->keep_uv_seams != 0;
    o.merge_slivers = options->merge_slivers;
    o.uv_scale = options->uv_scale;
    o.candidates = options->candidates;
    o.pack_splits = options->pack_splits;
    o.merge_tiny = options->merge_tiny;
    o.straighten_strips = options->straighten_strips != 0;
    o.reuse_valid_uvs = options->reuse_valid_uvs != 0;
    o.seed = options->seed;
    o.temperature = options->temperature;
    o.greedy = options->greedy != 0;
    o.threads = options->threads;
    o.weld_tolerance = options->weld_tolerance;
    o.area_tolerance = options->area_tolerance;
    o.uv_tolerance = options->uv_tolerance;
    o.margin = options->margin;
    o.max_stretch = options->max_stretch;
    o.flatten_iterations = options->flatten_iterations;
    o.keep_holes = options->keep_holes != 0;
    o.rotate_charts = options->rotate_charts != 0;
    o.compute_metrics = options->compute_metrics != 0;
    o.max_patch_tris = options->max_patch_tris;
    if (options->progress) {
      const seamgen_progress_fn fn = options->progress;
      void* user = options->progress_user;
      o.progress = [fn, user](api::Stage s, double pct) {
        return fn(user, static_cast<seamgen_stage>(s), pct) != 0;
      };
    }
    if (options->log) {
      const seamgen_log_fn fn = options->log;
      void* user = options->log_user;
      o.log = [fn, user](api::LogLevel level, std::string_view msg) {
        const std::string s(msg);
        fn(user, static_cast<seamgen_log_level>(level), s.c_str());
      };
    }
    auto h = std::make_unique<seamgen_result>();
    const api::Error e = engine->engine->cut(in, o, &h->r);
    if (e) return finish(e);
    *out = h.release();
    return SEAMGEN_OK;
  } catch (const std::bad_alloc&) {
    return fail(SEAMGEN_ERROR_INTERNAL, "out of memory");
  }
}

void seamgen_result_destroy(seamgen_result* result) { delete result; }

size_t seamgen_result_triangle_count(const seamgen_result* r) { return r ? r->r.triangle_count : 0; }

const double* seamgen_result_corner_uvs(const seamgen_result* r) { return r ? r->r.corner_uvs.data() : nullptr; }

const int32_t* seamgen_result_triangle_charts(const seamgen_result* r) {
  return r ? r->r.triangle_chart.data() : nullptr;
}

int seamgen_result_chart_count(const seamgen_result* r) { return r ? r->r.chart_count : 0; }

const uint32_t* seamgen_result_seam_edges(const seamgen_result* r, size_t* count) {
  if (count) *count = r ? r->r.seam_edges.size() / 2 : 0;
  return r ? r->r.seam_edges.data() : nullptr;
}

const uint8_t* seamgen_result_corner_edge_seams(const seamgen_result* r) {
  return r ? r->r.corner_edge_seam.data() : nullptr;
}

const uint32_t* seamgen_result_source_seam_edges(const seamgen_result* r, size_t* count) {
  if (count) *count = r ? r->r.source_seam_edges.size() / 2 : 0;
  return r ? r->r.source_seam_edges.data() : nullptr;
}

int seamgen_result_reused_input_uvs(const seamgen_result* r) { return r && r->r.reused_input_uvs ? 1 : 0; }

void seamgen_result_metrics(const seamgen_result* r, seamgen_metrics* out) {
  if (!out) return;
  const api::Metrics m = r ? r->r.metrics : api::Metrics{};
  out->charts = m.charts;
  out->distortion = m.distortion;
  out->angle_preservation = m.angle_preservation;
  out->compactness = m.compactness;
  out->convexity = m.convexity;
  out->seam_length_per_sqrt_area = m.seam_length_per_sqrt_area;
  out->jaggedness = m.jaggedness;
  out->utilisation = m.utilisation;
  out->faces_without_uv = m.faces_without_uv;
  out->zero_area_uv = m.zero_area_uv;
  out->flipped = m.flipped;
  out->overlap_pairs = m.overlap_pairs;
  out->non_disk_charts = m.non_disk_charts;
  out->valid = m.valid ? 1 : 0;
}

void seamgen_result_repairs(const seamgen_result* r, seamgen_repairs* out) {
  if (!out) return;
  const api::RepairSummary x = r ? r->r.repairs : api::RepairSummary{};
  out->unreferenced_vertices = x.unreferenced_vertices;
  out->welded_vertices = x.welded_vertices;
  out->degenerate_triangles = x.degenerate_triangles;
  out->duplicate_triangles = x.duplicate_triangles;
  out->double_sided_triangles = x.double_sided_triangles;
  out->flipped_triangles = x.flipped_triangles;
  out->nonmanifold_edges = x.nonmanifold_edges;
  out->split_vertices = x.split_vertices;
  out->triangles = x.triangles;
}

int seamgen_result_components(const seamgen_result* r) { return r ? r->r.components : 0; }
int seamgen_result_added_edges(const seamgen_result* r) { return r ? r->r.added_edges : 0; }
const uint32_t* seamgen_result_forced_edges(const seamgen_result* r, size_t* count) {
  if (count) *count = r ? r->r.forced_edges.size() / 2 : 0;
  return r && !r->r.forced_edges.empty() ? r->r.forced_edges.data() : nullptr;
}
double seamgen_result_seconds(const seamgen_result* r) { return r ? r->r.seconds : 0.0; }

}  // extern "C"
