/* seamgen from C: cut a unit cube built in code with the embedded model,
 * print its charts and seams, then show what a bad mesh gives.
 *
 *   cc example.c -lseamgen -o example && ./example
 *
 * Exits 0 when the cut succeeded with a valid atlas and the bad mesh was
 * refused with SEAMGEN_ERROR_INVALID_MESH. */
#include <stdio.h>
#include <string.h>

#include "seamgen/seamgen_c.h"

static const float kCubePositions[8 * 3] = {
    0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, /* z = 0 */
    0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, /* z = 1 */
};
/* Counter-clockwise seen from outside. */
static const uint32_t kCubeTriangles[12 * 3] = {
    0, 2, 1, 0, 3, 2, /* z = 0 */
    4, 5, 6, 4, 6, 7, /* z = 1 */
    0, 1, 5, 0, 5, 4, /* y = 0 */
    3, 7, 6, 3, 6, 2, /* y = 1 */
    0, 4, 7, 0, 7, 3, /* x = 0 */
    1, 2, 6, 1, 6, 5, /* x = 1 */
};

static int count_lines = 0;
static void on_log(void* user, seamgen_log_level level, const char* message) {
  (void)user;
  (void)level;
  (void)message;
  ++count_lines; /* a pipeline would forward these to its own log */
}

static int on_progress(void* user, seamgen_stage stage, double percent) {
  double* last = (double*)user;
  (void)stage;
  *last = percent;
  return 1; /* 0 would cancel */
}

int main(void) {
  seamgen_engine* engine = NULL;
  seamgen_mesh mesh;
  seamgen_options options;
  seamgen_result* result = NULL;
  seamgen_metrics metrics;
  const uint32_t* seams;
  const int32_t* charts;
  const double* uv;
  size_t n_seams, i;
  double last_percent = -1;
  uint32_t bad[3] = {0, 1, 99};
  seamgen_status st;
  int ok = 1;

  printf("seamgen %s\n", seamgen_version());
  if (seamgen_engine_create(NULL, &engine) != SEAMGEN_OK) {
    printf("engine: %s\n", seamgen_last_error());
    return 1;
  }
  printf("model: %s\n", seamgen_engine_summary(engine));

  seamgen_mesh_init(&mesh);
  mesh.positions = kCubePositions;
  mesh.vertex_count = 8;
  mesh.indices = kCubeTriangles;
  mesh.triangle_count = 12;
  seamgen_options_init(&options);
  options.seed = 1;
  options.log = on_log;
  options.progress = on_progress;
  options.progress_user = &last_percent;

  st = seamgen_cut(engine, &mesh, &options, &result);
  if (st != SEAMGEN_OK) {
    printf("cut: %s: %s\n", seamgen_status_string(st), seamgen_last_error());
    seamgen_engine_destroy(engine);
    return 1;
  }
  seamgen_result_metrics(result, &metrics);
  seams = seamgen_result_seam_edges(result, &n_seams);
  charts = seamgen_result_triangle_charts(result);
  uv = seamgen_result_corner_uvs(result);
  printf("triangles: %zu\n", seamgen_result_triangle_count(result));
  printf("charts: %d\n", seamgen_result_chart_count(result));
  printf("chart per triangle:");
  for (i = 0; i < seamgen_result_triangle_count(result); ++i) printf(" %d", (int)charts[i]);
  printf("\nseam edges: %zu\n", n_seams);
  for (i = 0; i < n_seams; ++i) printf("  %u-%u\n", (unsigned)seams[2 * i], (unsigned)seams[2 * i + 1]);
  printf("triangle 0 uv: (%.4f, %.4f) (%.4f, %.4f) (%.4f, %.4f)\n", uv[0], uv[1], uv[2], uv[3], uv[4], uv[5]);
  printf("valid: %d, distortion %.3f, progress reached %.0f%%, %d log lines\n", metrics.valid, metrics.distortion,
         last_percent, count_lines);
  ok = ok && metrics.valid && seamgen_result_chart_count(result) >= 1 && last_percent == 100.0;
  seamgen_result_destroy(result);

  /* A triangle naming a vertex that does not exist: refused, nothing returned. */
  result = NULL;
  mesh.indices = bad;
  mesh.triangle_count = 1;
  st = seamgen_cut(engine, &mesh, NULL, &result);
  printf("bad mesh: %s: %s\n", seamgen_status_string(st), seamgen_last_error());
  ok = ok && st == SEAMGEN_ERROR_INVALID_MESH && result == NULL;

  seamgen_engine_destroy(engine);
  printf("%s\n", ok ? "example: ok" : "example: FAILED");
  return ok ? 0 : 1;
}
