/* cli/cmd_analyze_front.c -- granwave analyze front: the consolidation front of every frame
 * (or ensemble shake) from its layer profile, a fitted smooth step, and its speed.  Rows are
 * kept in memory, since the speeds need the whole series. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cli.h"
#include "gw_analyze.h"

static const gw_cmd_info front_cmd = {
    "analyze front", "[options] --in FILE|--sweep PREFIX.csv -o front.csv",
    "The consolidation-front height of every frame from its layer profile: a smooth step\n"
    "(tanh or erf) fitted by nonlinear least squares, with height, width and 1-sigma\n"
    "errors, the model-free midpoint crossing of the smoothed profile as a cross-check,\n"
    "and the front speed from a linear fit over a window of shakes.",
    "The fit window leaves out the base layering (--base-skip) and the free surface\n"
    "(--top-skip below 2Z, the seed's surface height).  Errors are scaled by chi2/dof and\n"
    "widened for the correlation between neighbouring layers.  A step smaller than\n"
    "--min-signif errors, or denser above than below, is no front.  With --ensemble the\n"
    "profiles of all realizations are averaged per shake first and the fit is weighted by\n"
    "their standard errors.  Rows: frame,shake,realization,count,Z,surface,z_lo,z_hi,\n"
    "fit_ok,h,h_err,w,w_err,w_fixed,phi_below,phi_below_err,phi_above,phi_above_err,\n"
    "chi2_red,h_mid,speed,speed_err,note (frame is -1 for ensemble rows).  A frame with\n"
    "no resolvable front has fit_ok 0, empty numbers and the reason in note.  With --sweep,\n"
    "every point of a sweep's table in turn, one table with the point as its first column."};

/* One output row. */
typedef struct front_row {
  long frame;
  long long shake, realization;
  long count;
  double Z, surface;
  gw_front fr;
  double speed, speed_err;
} front_row;

typedef struct front_ctx {
  gw_front_params par;
  gw_profile_params pp;
  gw_profile *pr;
  gw_bulk_params bp;
  front_row *rows;
  size_t nrow, cap;
  gw_ensemble *ens;  /* --ensemble: Z then one value per layer */
  double *z, *y, *s; /* layer centres, values and errors, nlayer each */
  size_t zcap;
  double zmax; /* --zmax, 0 for automatic */
} front_ctx;

/* make room for n layers in the work arrays */
static gw_status front_reserve_layers(front_ctx *c, size_t n)
{
  if (n <= c->zcap) {
    return GW_OK;
  }
  double *buf = realloc(c->z, 3 * n * sizeof *buf);
  if (!buf) {
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu layers", n);
  }
  c->z = buf;
  c->y = buf + n;
  c->s = buf + 2 * n;
  c->zcap = n;
  return GW_OK;
}

/* append a row */
static gw_status front_push(front_ctx *c, const front_row *row)
{
  if (c->nrow == c->cap) {
    size_t cap = c->cap ? 2 * c->cap : 256;
    front_row *r = realloc(c->rows, cap * sizeof *r);
    if (!r) {
      return gw_error(GW_ERR_NOMEM, "out of memory for %zu front rows", cap);
    }
    c->rows = r;
    c->cap = cap;
  }
  c->rows[c->nrow++] = *row;
  return GW_OK;
}

/* fit the front of one profile (nl layers in c->z, c->y, c->s or no errors) */
static gw_status front_fit(front_ctx *c, size_t nl, int weighted, front_row *row)
{
  row->surface = 2.0 * row->Z;
  row->speed = row->speed_err = NAN;
  return gw_front_find(&c->par, nl, c->z, c->y, weighted ? c->s : NULL, row->surface, &row->fr);
}

/* per-frame mode: profile, Z, fit, row */
static gw_status front_visit(const gw_frame *f, long index, void *ctx)
{
  front_ctx *c = ctx;
  gw_bulk b;
  gw_status st = gw_bulk_compute(&c->bp, f, &b);
  if (st == GW_OK) {
    st = gw_profile_compute(c->pr, f);
  }
  if (st == GW_OK) {
    st = front_reserve_layers(c, c->pr->nlayer);
  }
  if (st != GW_OK) {
    return st;
  }
  for (size_t k = 0; k < c->pr->nlayer; k++) {
    c->z[k] = gw_profile_zlo(c->pr, k) + 0.5 * c->pp.dz;
    c->y[k] = c->pr->phi[k];
  }
  front_row row = {.frame = index,
                   .shake = gw_cli_frame_time(f, index),
                   .realization = gw_cli_frame_realization(f),
                   .count = 1,
                   .Z = b.Z};
  st = front_fit(c, c->pr->nlayer, 0, &row);
  return st == GW_OK ? front_push(c, &row) : st;
}

/* ensemble mode: fix the layer range on the first frame, then accumulate profiles */
static gw_status front_visit_ensemble(const gw_frame *f, long index, void *ctx)
{
  front_ctx *c = ctx;
  gw_bulk b;
  gw_status st = gw_bulk_compute(&c->bp, f, &b);
  if (st == GW_OK && !c->ens) {
    // room for the bed to dilate by half again above its first top
    double zmax = c->zmax > 0.0 ? c->zmax : 1.5 * b.top + 2.0;
    c->pr->par.nfixed = (size_t)ceil((zmax - c->pp.zbase) / c->pp.dz);
    st = gw_ensemble_alloc(1 + (int)c->pr->par.nfixed, &c->ens);
    if (st == GW_OK) {
      st = front_reserve_layers(c, c->pr->par.nfixed + 1);
    }
  }
  if (st == GW_OK) {
    st = gw_ensemble_require_n(c->ens, f->n, index);
  }
  if (st == GW_OK) {
    st = gw_profile_compute(c->pr, f);
  }
  if (st == GW_OK && c->pr->lost) {
    st = gw_error(GW_ERR_RANGE, "%zu spheres reach above the profile range %g; raise --zmax",
                  c->pr->lost, gw_profile_zlo(c->pr, c->pr->nlayer));
  }
  if (st != GW_OK) {
    return st;
  }
  c->y[0] = b.Z;
  memcpy(c->y + 1, c->pr->phi, c->pr->nlayer * sizeof *c->y);
  return gw_ensemble_add(c->ens, gw_cli_frame_time(f, index), c->y, NULL);
}

/* ensemble mode, after the stream: one fit per shake on the mean profile */
static gw_status front_fit_groups(front_ctx *c)
{
  size_t nl = c->pr->par.nfixed;
  gw_status st = GW_OK;
  for (size_t k = 0; k < nl; k++) {
    c->z[k] = gw_profile_zlo(c->pr, k) + 0.5 * c->pp.dz;
  }
  for (size_t g = 0; st == GW_OK && c->ens && g < c->ens->ngroup; g++) {
    front_row row = {.frame = -1,
                     .shake = c->ens->key[g],
                     .realization = -1,
                     .count = c->ens->count[g],
                     .Z = gw_ensemble_mean(c->ens, g, 0)};
    row.surface = 2.0 * row.Z;
    row.speed = row.speed_err = NAN;
    st = gw_front_find_mean(&c->par, c->ens, g, 1, nl, c->z, row.surface, &row.fr);
    if (st == GW_OK) {
      st = front_push(c, &row);
    }
  }
  return st;
}

/* speeds along each realization's series (gw_front_speeds) */
static gw_status front_speeds(front_ctx *c, double half_window)
{
  size_t n = c->nrow, m = n ? n : 1;
  double *buf = malloc(5 * m * sizeof *buf);
  long long *real = malloc(m * sizeof *real);
  gw_status st = buf && real ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory for speeds");
  for (size_t i = 0; st == GW_OK && i < n; i++) {
    const front_row *r = &c->rows[i];
    real[i] = r->realization;
    buf[i] = (double)r->shake;
    buf[m + i] = r->fr.fit_ok ? r->fr.fit.h : NAN;
    buf[2 * m + i] = r->fr.fit_ok ? r->fr.fit.h_err : NAN;
  }
  if (st == GW_OK) {
    st = gw_front_speeds(n, real, buf, buf + m, buf + 2 * m, half_window, buf + 3 * m, buf + 4 * m);
  }
  for (size_t i = 0; st == GW_OK && i < n; i++) {
    c->rows[i].speed = buf[3 * m + i];
    c->rows[i].speed_err = buf[4 * m + i];
  }
  free(buf);
  free(real);
  return st;
}

/* one row of front.csv */
static void front_write_row(FILE *fp, const front_row *r)
{
  const gw_front *f = &r->fr;
  int ok = f->fit_ok;
  gw_csv_int(fp, r->frame, 1);
  gw_csv_int(fp, r->shake, 0);
  gw_csv_int(fp, r->realization, 0);
  gw_csv_int(fp, r->count, 0);
  gw_csv_num(fp, r->Z, 0);
  gw_csv_num(fp, r->surface, 0);
  gw_csv_num(fp, f->z_lo, 0);
  gw_csv_num(fp, f->z_hi, 0);
  gw_csv_int(fp, ok, 0);
  const double v[] = {f->fit.h, f->fit.h_err, f->fit.w, f->fit.w_err};
  for (int k = 0; k < 4; k++) {
    gw_csv_num(fp, ok ? v[k] : NAN, 0);
  }
  gw_csv_int(fp, ok ? f->fit.w_fixed : 0, 0);
  const double u[] = {f->fit.lo, f->fit.lo_err, f->fit.hi, f->fit.hi_err, f->fit.chi2_red};
  for (int k = 0; k < 5; k++) {
    gw_csv_num(fp, ok ? u[k] : NAN, 0);
  }
  gw_csv_num(fp, f->mid_ok ? f->h_mid : NAN, 0);
  gw_csv_num(fp, r->speed, 0);
  gw_csv_num(fp, r->speed_err, 0);
  gw_csv_str(fp, f->why, 0);
  fputc('\n', fp);
}

static gw_status front_write(const front_ctx *c, const char *out)
{
  static const char *const head[] = {
      "frame",         "shake",     "realization",   "count",    "Z",
      "surface",       "z_lo",      "z_hi",          "fit_ok",   "h",
      "h_err",         "w",         "w_err",         "w_fixed",  "phi_below",
      "phi_below_err", "phi_above", "phi_above_err", "chi2_red", "h_mid",
      "speed",         "speed_err", "note"};
  gw_afile af;
  gw_status st = gw_afile_open(out, &af);
  if (st != GW_OK) {
    return st;
  }
  gw_csv_header(af.fp, 23, head);
  for (size_t i = 0; i < c->nrow; i++) {
    front_write_row(af.fp, &c->rows[i]);
  }
  return gw_afile_commit(&af);
}

/* a row's measures for the JSON summary: null where the fit or the estimate failed */
static void front_row_json(cJSON *rows, const front_row *r)
{
  const gw_front *f = &r->fr;
  int ok = f->fit_ok;
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "frame", (double)r->frame);
  cJSON_AddNumberToObject(o, "shake", (double)r->shake);
  cJSON_AddNumberToObject(o, "realization", (double)r->realization);
  gw_cli_json_num(o, "Z", r->Z);
  gw_cli_json_num(o, "surface", r->surface);
  cJSON_AddBoolToObject(o, "fit_ok", ok);
  gw_cli_json_num(o, "h", ok ? f->fit.h : NAN);
  gw_cli_json_num(o, "h_err", ok ? f->fit.h_err : NAN);
  gw_cli_json_num(o, "w", ok ? f->fit.w : NAN);
  gw_cli_json_num(o, "phi_below", ok ? f->fit.lo : NAN);
  gw_cli_json_num(o, "phi_above", ok ? f->fit.hi : NAN);
  gw_cli_json_num(o, "h_mid", f->mid_ok ? f->h_mid : NAN);
  gw_cli_json_num(o, "speed", r->speed);
  gw_cli_json_num(o, "speed_err", r->speed_err);
  cJSON_AddItemToArray(rows, o);
}

/* the JSON summary of a front run: its settings, how many fronts were found and each */
static cJSON *front_summary(const front_ctx *c, const gw_cli_source *src, long nframes, int ens,
                            double window)
{
  cJSON *o = gw_cli_summary_begin("analyze front", src, nframes);
  cJSON_AddBoolToObject(o, "ensemble", ens);
  cJSON_AddNumberToObject(o, "dz", c->pp.dz);
  cJSON_AddStringToObject(o, "shape", c->par.step.shape == GW_STEP_ERF ? "erf" : "tanh");
  cJSON_AddNumberToObject(o, "base_skip", c->par.base_skip);
  cJSON_AddNumberToObject(o, "top_skip", c->par.top_skip);
  cJSON_AddNumberToObject(o, "min_signif", c->par.min_signif);
  cJSON_AddNumberToObject(o, "speed_window", window);
  size_t fitted = 0;
  for (size_t i = 0; i < c->nrow; i++) {
    fitted += (size_t)c->rows[i].fr.fit_ok;
  }
  cJSON_AddNumberToObject(o, "rows", (double)c->nrow);
  cJSON_AddNumberToObject(o, "fronts_fitted", (double)fitted);
  cJSON *rows = cJSON_AddArrayToObject(o, "per_row");
  for (size_t i = 0; i < c->nrow; i++) {
    front_row_json(rows, &c->rows[i]);
  }
  return o;
}

/* the fit options of front */
static int front_options(gw_opt *opts, front_ctx *c, double *window)
{
  c->par = gw_front_params_default();
  c->pp = gw_profile_params_default();
  c->bp = gw_bulk_params_default();
  const char *shape = gw_cli_str(opts, "shape");
  int rc;
  if ((rc = gw_cli_positive(&front_cmd, opts, "dz", &c->pp.dz)) >= 0 ||
      (rc = gw_cli_double(&front_cmd, opts, "base-skip", &c->par.base_skip)) >= 0 ||
      (rc = gw_cli_double(&front_cmd, opts, "top-skip", &c->par.top_skip)) >= 0 ||
      (rc = gw_cli_double(&front_cmd, opts, "smooth", &c->par.smooth)) >= 0 ||
      (rc = gw_cli_positive(&front_cmd, opts, "speed-window", window)) >= 0 ||
      (rc = gw_cli_double(&front_cmd, opts, "zmax", &c->zmax)) >= 0 ||
      (rc = gw_cli_double(&front_cmd, opts, "min-signif", &c->par.min_signif)) >= 0) {
    return rc;
  }
  if (!strcmp(shape, "erf")) {
    c->par.step.shape = GW_STEP_ERF;
  } else if (strcmp(shape, "tanh")) {
    return gw_cli_usage_error(&front_cmd, "--shape must be tanh or erf, got \"%s\"", shape);
  }
  if (!(c->par.base_skip >= 0.0 && c->par.top_skip >= 0.0 && c->par.smooth >= 0.0)) {
    return gw_cli_usage_error(&front_cmd, "--base-skip, --top-skip and --smooth must be >= 0");
  }
  if (!gw_cli_str(opts, "out")) {
    return gw_cli_usage_error(&front_cmd, "missing -o OUT");
  }
  return -1;
}

/* front on one trajectory, the options parsed */
static int front_one(gw_opt *opts, int npos, char **pos)
{
  front_ctx c = {0};
  double window = 50.0;
  gw_cli_source src;
  int rc;
  if ((rc = front_options(opts, &c, &window)) >= 0 ||
      (rc = gw_cli_source_open(&front_cmd, opts, npos, pos, &src)) >= 0) {
    return rc;
  }
  int ens = gw_cli_flag(opts, "ensemble");
  long nframes = 0;
  double t0 = gw_clock();
  gw_status st = gw_profile_alloc(&c.pp, &c.pr);
  if (st == GW_OK) {
    st = gw_cli_stream(&src, "granwave analyze front", ens ? front_visit_ensemble : front_visit, &c,
                       &nframes);
  }
  if (st == GW_OK && ens) {
    st = front_fit_groups(&c);
  }
  if (st == GW_OK) {
    st = front_speeds(&c, window);
  }
  if (st == GW_OK && gw_cli_str(opts, "json")) {
    st = gw_cli_summary_finish(opts, front_summary(&c, &src, nframes, ens, window));
  }
  if (st == GW_OK) {
    st = front_write(&c, gw_cli_str(opts, "out"));
  }
  size_t fitted = 0;
  for (size_t i = 0; i < c.nrow; i++) {
    fitted += (size_t)c.rows[i].fr.fit_ok;
  }
  gw_profile_free(c.pr);
  gw_ensemble_free(c.ens);
  free(c.rows);
  free(c.z);
  free(src.idx);
  if (st != GW_OK) {
    return gw_cli_runtime_fail(&front_cmd);
  }
  static const char *const written[] = {"out", "json", NULL};
  gw_cli_wrote_outputs(&front_cmd, opts, written, t0, "%zu row%s, %zu front%s fitted", c.nrow,
                       c.nrow == 1 ? "" : "s", fitted, fitted == 1 ? "" : "s");
  return GW_EXIT_OK;
}

int gw_cmd_analyze_front_main(int argc, char **argv)
{
  gw_opt opts[] = {
      GW_CLI_STREAM_OPTS,
      {"dz", 0, "DZ", "0.5", "layer thickness in diameters", NULL},
      {"shape", 0, "S", "tanh", "smooth step: tanh or erf", NULL},
      {"base-skip", 0, "Z", "1", "leave out layers centred below Z", NULL},
      {"top-skip", 0, "D", "1.5", "leave out layers within D of the surface 2Z", NULL},
      {"smooth", 0, "L", "1", "smoothing length of the midpoint estimate", NULL},
      {"speed-window", 0, "T", "50", "speed: linear fit over shakes t +- T", NULL},
      {"min-signif", 0, "S", "5", "a front's step must exceed S times its error", NULL},
      {"ensemble", 0, NULL, NULL, "average profiles over realizations per shake", NULL},
      {"zmax", 0, "Z", NULL, "with --ensemble: top of the profile (default 1.5 top + 2)", NULL},
      {"json", 0, "FILE", NULL, "write a JSON summary", NULL},
      GW_CLI_SWEEP_OPT,
      {0}};
  static const char *const outputs[] = {"out", "json", NULL};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&front_cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0) {
    return rc;
  }
  return gw_cli_str(opts, "sweep") ? gw_cli_sweep_run(&front_cmd, opts, npos, front_one, outputs)
                                   : front_one(opts, npos, pos);
}
