/* seamgen — the C API: the C++ API (seamgen/seamgen.h) behind opaque
 * handles, for C and for any language with a C FFI.
 *
 *   seamgen_engine* eng;
 *   if (seamgen_engine_create(NULL, &eng) != SEAMGEN_OK) { puts(seamgen_last_error()); ... }
 *   seamgen_mesh m;  seamgen_mesh_init(&m);
 *   m.positions = xyz;  m.vertex_count = nv;  m.indices = tri;  m.triangle_count = nt;
 *   seamgen_options o;  seamgen_options_init(&o);
 *   seamgen_result* r;
 *   if (seamgen_cut(eng, &m, &o, &r) == SEAMGEN_OK) {
 *     const double* uv = seamgen_result_corner_uvs(r);   // 6 per input triangle
 *     ...
 *     seamgen_result_destroy(r);
 *   }
 *   seamgen_engine_destroy(eng);
 *
 * Every function that can fail returns a seamgen_status; the message of the
 * last failure on the calling thread is seamgen_last_error(). Outputs are
 * written only on success. Arrays a result returns stay valid until
 * seamgen_result_destroy. The library never prints.
 */
#ifndef SEAMGEN_SEAMGEN_C_H_
#define SEAMGEN_SEAMGEN_C_H_

#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__) && !defined(_WIN32)
#define SEAMGEN_C_API __attribute__((visibility("default")))
#else
#define SEAMGEN_C_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Same values as seamgen::api::Status. */
typedef enum seamgen_status {
  SEAMGEN_OK = 0,
  SEAMGEN_ERROR_INVALID_ARGUMENT = 1, /* a bad option, stride, null pointer or seam edge */
  SEAMGEN_ERROR_INVALID_MESH = 2,     /* out-of-range index, non-finite position, no usable face */
  SEAMGEN_ERROR_IO = 3,               /* weights file missing or unreadable */
  SEAMGEN_ERROR_FORMAT = 4,           /* weights file malformed */
  SEAMGEN_ERROR_CANCELLED = 5,        /* the progress callback returned 0 */
  SEAMGEN_ERROR_INTERNAL = 6
} seamgen_status;

typedef enum seamgen_real_type { SEAMGEN_FLOAT32 = 0, SEAMGEN_FLOAT64 = 1 } seamgen_real_type;
typedef enum seamgen_index_type {
  SEAMGEN_UINT32 = 0,
  SEAMGEN_INT32 = 1,
  SEAMGEN_UINT16 = 2,
  SEAMGEN_INT64 = 3
} seamgen_index_type;
typedef enum seamgen_uv_layout {
  SEAMGEN_UV_NONE = 0,
  SEAMGEN_UV_PER_VERTEX = 1,
  SEAMGEN_UV_PER_CORNER = 2
} seamgen_uv_layout;
typedef enum seamgen_stage {
  SEAMGEN_STAGE_PREPARE = 0,
  SEAMGEN_STAGE_SEAMS = 1,
  SEAMGEN_STAGE_ATLAS = 2,
  SEAMGEN_STAGE_METRICS = 3,
  SEAMGEN_STAGE_DONE = 4
} seamgen_stage;
typedef enum seamgen_log_level {
  SEAMGEN_LOG_DEBUG = 0,
  SEAMGEN_LOG_INFO = 1,
  SEAMGEN_LOG_WARNING = 2
} seamgen_log_level;
typedef enum seamgen_seam_source {
  SEAMGEN_SEAMS_MODEL = 0,
  SEAMGEN_SEAMS_INPUT_UVS = 1,
  SEAMGEN_SEAMS_EDGES = 2
} seamgen_seam_source;

/* Progress (stage, percent of the whole call 0-100): return 0 to cancel.
 * May be called from any thread, never from two at once. */
typedef int (*seamgen_progress_fn)(void* user, seamgen_stage stage, double percent);
/* A log line (no newline); from any thread, never from two at once. */
typedef void (*seamgen_log_fn)(void* user, seamgen_log_level level, const char* message);

/* The caller's arrays (see seamgen::api::MeshInput): strides in bytes, 0 =
 * packed; copied during seamgen_cut, not kept. */
typedef struct seamgen_mesh {
  const void* positions;        /* x, y, z per vertex; default NULL */
  int position_type;            /* seamgen_real_type; default SEAMGEN_FLOAT32 */
  size_t position_stride;       /* default 0 = 3 x element */
  size_t vertex_count;          /* default 0 */
  const void* indices;          /* 3 vertex ids per triangle; default NULL */
  int index_type;               /* seamgen_index_type; default SEAMGEN_UINT32 */
  size_t triangle_stride;       /* default 0 = 3 x index */
  size_t triangle_count;        /* default 0 */
  const void* uvs;              /* optional; default NULL */
  int uv_type;                  /* seamgen_real_type; default SEAMGEN_FLOAT32 */
  size_t uv_stride;             /* default 0 = 2 x element */
  int uv_layout;                /* seamgen_uv_layout; default SEAMGEN_UV_NONE */
} seamgen_mesh;

/* Options (see seamgen::api::CutOptions for each field's meaning); fill
 * with seamgen_options_init, then change what you need. */
typedef struct seamgen_options {
  int seams;                    /* seamgen_seam_source; default SEAMGEN_SEAMS_MODEL */
  const uint32_t* seam_edges;   /* SEAMGEN_SEAMS_EDGES: 2 input vertex ids per edge; default NULL */
  size_t seam_edge_count;       /* default 0 */
  int reuse_valid_uvs;          /* default 0 */
  uint64_t seed;                /* default 0 */
  double temperature;           /* default 0.1 */
  int greedy;                   /* default 0 */
  int threads;                  /* default 0 = all cores */
  double weld_tolerance;        /* default 1e-6 */
  double area_tolerance;        /* default 1e-7 */
  double uv_tolerance;          /* default 1e-5 */
  double margin;                /* default 0.005 */
  double max_stretch;           /* default 2 */
  int flatten_iterations;       /* default 20 */
  int keep_holes;               /* default 1 */
  int rotate_charts;            /* default 1 */
  int compute_metrics;          /* default 1 */
  seamgen_progress_fn progress; /* default NULL */
  void* progress_user;          /* default NULL */
  seamgen_log_fn log;           /* default NULL: messages dropped */
  void* log_user;               /* default NULL */
  int max_patch_tris;           /* default 2000: bigger parts are decoded in patches; 0 = never divide */
  const uint32_t* keep_seams;   /* 2 input vertex ids per edge: always seams; default NULL */
  size_t keep_seam_count;       /* default 0 */
  const uint32_t* forbid_seams; /* 2 input vertex ids per edge: never cut unless forced; default NULL */
  size_t forbid_seam_count;     /* default 0 */
  double keep_sharp_degrees;    /* default 0 = off: edges sharper than this are kept seams */
  int keep_uv_seams;            /* default 0: 1 = the input UVs' seams are kept seams */
  double merge_slivers;         /* default 0 = off: join charts less compact than this to a neighbour */
  double uv_scale;              /* default 0 = largest that fits: UV units per unit of mesh length */
  int candidates;               /* default 1 = off: best of K sampled seam sets per part (at most 16) */
  int pack_splits;              /* default 3: rounds of splitting charts that span the square to pack larger; 0 = off */
  int merge_tiny;               /* default 1: join charts of at most this many triangles to a neighbour; 0 = off */
  int straighten_strips;        /* default 1: bent strips laid out straight; 0 = off */
} seamgen_options;

/* Engine options (see seamgen::api::EngineOptions); fill with
 * seamgen_engine_options_init, then change what you need. */
typedef struct seamgen_engine_options {
  const char* weights_path;     /* default NULL = the embedded default model */
  int bf16_encoder;             /* default 1: bf16 encoder products; 0 = f32 (the reference numerics) */
} seamgen_engine_options;

typedef struct seamgen_metrics {
  int charts;
  double distortion;
  double angle_preservation;
  double compactness;
  double convexity;
  double seam_length_per_sqrt_area;
  double jaggedness;
  double utilisation;
  int faces_without_uv;
  int zero_area_uv;
  int flipped;
  int overlap_pairs;
  int non_disk_charts;
  int valid; /* 1: every face mapped, none flipped or zero-area, no overlap */
} seamgen_metrics;

/* What the engine repaired on the way in (see seamgen::api::RepairSummary). */
typedef struct seamgen_repairs {
  size_t unreferenced_vertices;
  size_t welded_vertices;
  size_t degenerate_triangles;   /* dropped, still mapped */
  size_t duplicate_triangles;    /* dropped, still mapped */
  size_t double_sided_triangles; /* dropped, still mapped */
  size_t flipped_triangles;
  size_t nonmanifold_edges;
  size_t split_vertices;
  size_t triangles;              /* triangles the engine worked on */
} seamgen_repairs;

typedef struct seamgen_engine seamgen_engine;
typedef struct seamgen_result seamgen_result;

SEAMGEN_C_API const char* seamgen_version(void);
SEAMGEN_C_API const char* seamgen_status_string(seamgen_status status);
SEAMGEN_C_API const char* seamgen_stage_string(seamgen_stage stage);
/* The message of the last failed call on this thread ("" if none). */
SEAMGEN_C_API const char* seamgen_last_error(void);

SEAMGEN_C_API void seamgen_mesh_init(seamgen_mesh* mesh);
SEAMGEN_C_API void seamgen_options_init(seamgen_options* options);

SEAMGEN_C_API void seamgen_engine_options_init(seamgen_engine_options* options);

/* weights_path NULL or "" = the embedded default model. */
SEAMGEN_C_API seamgen_status seamgen_engine_create(const char* weights_path, seamgen_engine** out);
/* options NULL = defaults (as seamgen_engine_create(NULL, out)). */
SEAMGEN_C_API seamgen_status seamgen_engine_create_with(const seamgen_engine_options* options,
                                                        seamgen_engine** out);
/* One line: the engine's model source and architecture (as the C++
 * Engine::model_summary); valid until seamgen_engine_destroy. */
SEAMGEN_C_API const char* seamgen_engine_summary(const seamgen_engine* engine);
SEAMGEN_C_API void seamgen_engine_destroy(seamgen_engine* engine); /* NULL is fine */

/* options NULL = defaults. *out is set only on success. */
SEAMGEN_C_API seamgen_status seamgen_cut(const seamgen_engine* engine, const seamgen_mesh* mesh,
                                         const seamgen_options* options, seamgen_result** out);
SEAMGEN_C_API void seamgen_result_destroy(seamgen_result* result); /* NULL is fine */

SEAMGEN_C_API size_t seamgen_result_triangle_count(const seamgen_result* r);
/* 6 per input triangle: u, v of corners 0, 1, 2. */
SEAMGEN_C_API const double* seamgen_result_corner_uvs(const seamgen_result* r);
/* Chart per input triangle. */
SEAMGEN_C_API const int32_t* seamgen_result_triangle_charts(const seamgen_result* r);
SEAMGEN_C_API int seamgen_result_chart_count(const seamgen_result* r);
/* Final seams: 2 input vertex ids per edge (a < b), sorted; count edges. */
SEAMGEN_C_API const uint32_t* seamgen_result_seam_edges(const seamgen_result* r, size_t* count);
/* Per input corner 3t+k: 1 if the edge corner k -> (k+1)%3 of triangle t is a seam. */
SEAMGEN_C_API const uint8_t* seamgen_result_corner_edge_seams(const seamgen_result* r);
/* The seams before the atlas added cuts (model, UVs or given edges). */
SEAMGEN_C_API const uint32_t* seamgen_result_source_seam_edges(const seamgen_result* r, size_t* count);
SEAMGEN_C_API int seamgen_result_reused_input_uvs(const seamgen_result* r);
SEAMGEN_C_API void seamgen_result_metrics(const seamgen_result* r, seamgen_metrics* out);
SEAMGEN_C_API void seamgen_result_repairs(const seamgen_result* r, seamgen_repairs* out);
/* Edge-connected parts of the repaired mesh; cuts the atlas added; wall time of the call. */
SEAMGEN_C_API int seamgen_result_components(const seamgen_result* r);
SEAMGEN_C_API int seamgen_result_added_edges(const seamgen_result* r);
/* Forbidden edges the atlas still had to cut (2 input vertex ids each; NULL when none). */
SEAMGEN_C_API const uint32_t* seamgen_result_forced_edges(const seamgen_result* r, size_t* count);
SEAMGEN_C_API double seamgen_result_seconds(const seamgen_result* r);

#ifdef __cplusplus
}
#endif

#endif /* SEAMGEN_SEAMGEN_C_H_ */
