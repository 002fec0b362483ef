/* cli/cmd_analyze.c -- granwave analyze profile|bulk|front|fit|model.
 *
 * profile, bulk and front stream a trajectory one frame at a time: memory holds one frame
 * plus what the output needs (a result row per frame for front, whose speeds need the
 * whole series; an accumulator per shake for ensembles).  fit and model read the small
 * CSV tables the others write.  Each subcommand computes only what it is asked for.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cli.h"
#include "gw_analyze.h"

/* ------------------------------------------------------------ shared pieces */

/* Where frames come from. */
typedef struct frame_source {
  const char *in;
  gw_read_opts ro;
  long *idx; /* selected frame indices, NULL for all */
  long nidx;
  int quiet;
} frame_source;

/* Called for every selected frame with its index in the file. */
typedef gw_status (*frame_visit)(const gw_frame *f, long index, void *ctx);

/* A data error is the input's fault, not the command line's: exit 1, not 2. */
static int runtime_fail(const gw_cmd_info *cmd)
{
  fprintf(stderr, "granwave %s: %s\n", cmd->name, gw_error_message());
  return GW_EXIT_RUNTIME;
}

/* prefix the current error message with the frame it came from */
static gw_status frame_error(gw_status st, const char *in, long index)
{
  char why[512];
  snprintf(why, sizeof why, "%s", gw_error_message());
  return gw_error(st, "%s: frame %ld: %s", in, index, why);
}

/* read every selected frame of src and hand it to fn */
static gw_status stream_frames(const frame_source *src, const char *label, frame_visit fn,
                               void *ctx, long *nframes)
{
  gw_reader *r = NULL;
  gw_status st = gw_reader_open(src->in, &src->ro, &r);
  gw_frame *f = st == GW_OK ? gw_frame_alloc() : NULL;
  if (st == GW_OK && !f) {
    st = GW_ERR_NOMEM;
  }
  gw_progress p;
  gw_progress_begin(&p, label, src->idx ? (double)src->nidx : 0, src->quiet);
  long k = 0;
  *nframes = 0;
  while (st == GW_OK && (!src->idx || k < src->nidx)) {
    long at = gw_reader_index(r);
    int take = !src->idx || src->idx[k] == at;
    st = take ? gw_reader_next(r, f) : gw_reader_skip(r, f);
    if (st == GW_OK && take) {
      st = fn(f, at, ctx);
      if (st != GW_OK) {
        st = frame_error(st, src->in, at);
      }
      k++;
      gw_progress_update(&p, (double)++*nframes);
    }
  }
  gw_progress_end(&p);
  gw_frame_free(f);
  gw_reader_close(r);
  if (st == GW_END) {
    st = GW_OK;
  }
  if (st == GW_OK && *nframes == 0) {
    st = gw_error(GW_ERR_RANGE, "%s: the selection matched no frames", src->in);
  }
  return st;
}

/* --in FILE or one positional FILE, read and selection options */
static int source_from_opts(const gw_cmd_info *cmd, gw_opt *opts, int npos, char **pos,
                            frame_source *src)
{
  memset(src, 0, sizeof *src);
  const char *in = gw_cli_str(opts, "in");
  if ((in && npos > 0) || (!in && npos != 1)) {
    return gw_cli_usage_error(cmd, "give exactly one input trajectory (--in FILE or FILE)");
  }
  src->in = in ? in : pos[0];
  src->quiet = gw_cli_flag(opts, "quiet");
  int rc = gw_cli_read_opts(cmd, opts, &src->ro);
  if (rc >= 0) {
    return rc;
  }
  gw_select sel;
  if ((rc = gw_cli_select(cmd, opts, &sel)) >= 0) {
    gw_select_free(&sel);
    return rc;
  }
  gw_status st = GW_OK;
  if (!gw_select_is_all(&sel)) {
    st = gw_select_resolve(&sel, src->in, &src->ro, &src->idx, &src->nidx);
  }
  gw_select_free(&sel);
  return st == GW_OK ? -1 : runtime_fail(cmd);
}

/* time of a frame: its shake, or its index when the file records none */
static long long frame_time(const gw_frame *f, long index)
{
  return (f->meta.set & GW_META_SHAKE) ? f->meta.shake : (long long)index;
}

/* realization of a frame (0 when not recorded) */
static long long frame_realization(const gw_frame *f)
{
  return (f->meta.set & GW_META_REALIZATION) ? f->meta.realization : 0;
}

/* the three leading cells of every per-frame row */
static void write_frame_cells(FILE *fp, const gw_frame *f, long index)
{
  gw_csv_int(fp, index, 1);
  gw_csv_int(fp, frame_time(f, index), 0);
  gw_csv_int(fp, frame_realization(f), 0);
}

/* write a JSON document atomically */
static gw_status write_json(const char *path, cJSON *root)
{
  char *text = cJSON_Print(root);
  if (!text) {
    return gw_error(GW_ERR_NOMEM, "out of memory printing JSON");
  }
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st == GW_OK) {
    fputs(text, af.fp);
    fputc('\n', af.fp);
    st = gw_afile_commit(&af);
  }
  free(text);
  return st;
}

/* add a number that may be NaN (JSON has no NaN: null instead) */
static void json_num(cJSON *o, const char *key, double x)
{
  if (isfinite(x)) {
    cJSON_AddNumberToObject(o, key, x);
  } else {
    cJSON_AddNullToObject(o, key);
  }
}

/* the start of every streaming command's JSON summary */
static cJSON *summary_begin(const char *command, const frame_source *src, long nframes)
{
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "command", command);
  cJSON_AddStringToObject(o, "input", src->in);
  cJSON_AddStringToObject(o, "version", gw_version());
  cJSON_AddNumberToObject(o, "frames", (double)nframes);
  return o;
}

/* write the summary o to the --json path if one was given, and free it */
static gw_status summary_finish(gw_opt *opts, cJSON *o)
{
  const char *path = gw_cli_str(opts, "json");
  gw_status st = path ? write_json(path, o) : GW_OK;
  cJSON_Delete(o);
  return st;
}

/* parse an option that must be a positive number */
static int opt_positive(const gw_cmd_info *cmd, gw_opt *opts, const char *name, double *x)
{
  if (gw_cli_double(cmd, opts, name, x) >= 0) {
    return GW_EXIT_USAGE;
  }
  if (!(*x > 0.0)) {
    return gw_cli_usage_error(cmd, "--%s must be positive, got %g", name, *x);
  }
  return -1;
}

/* the options every streaming subcommand shares */
#define STREAM_OPTS                                                                         \
  {"in", 'i', "FILE", NULL, "input trajectory (or give it as an argument)", NULL},          \
  {"out", 'o', "FILE", NULL, "output CSV table ('-' for stdout)", NULL}, GW_CLI_READ_OPTS,  \
  GW_CLI_SELECT_OPTS, {"quiet", 'q', NULL, NULL, "no progress line", NULL}

/* ------------------------------------------------------------------- profile */

static const gw_cmd_info profile_cmd = {
    "analyze profile", "[options] --in FILE -o profile.csv",
    "Layer packing fractions phi(z) of every selected frame from exact sphere-slab\n"
    "intersection volumes (spherical caps), with the number of centres per layer.",
    "One row per (frame, layer): frame,shake,realization,layer,z_lo,z_hi,z_mid,phi,count.\n"
    "Layers run from --zbase up to the highest sphere top of each frame."};

typedef struct profile_ctx {
  gw_profile *pr;
  FILE *fp;
  size_t max_layers; /* most layers of any frame */
} profile_ctx;

static gw_status profile_visit(const gw_frame *f, long index, void *ctx)
{
  profile_ctx *c = ctx;
  gw_status st = gw_profile_compute(c->pr, f);
  c->max_layers = c->pr->nlayer > c->max_layers ? c->pr->nlayer : c->max_layers;
  for (size_t k = 0; st == GW_OK && k < c->pr->nlayer; k++) {
    double lo = gw_profile_zlo(c->pr, k), hi = gw_profile_zlo(c->pr, k + 1);
    write_frame_cells(c->fp, f, index);
    gw_csv_int(c->fp, (long long)k, 0);
    gw_csv_num(c->fp, lo, 0);
    gw_csv_num(c->fp, hi, 0);
    gw_csv_num(c->fp, 0.5 * (lo + hi), 0);
    gw_csv_num(c->fp, c->pr->phi[k], 0);
    gw_csv_int(c->fp, c->pr->count[k], 0);
    fputc('\n', c->fp);
  }
  return st;
}

static int profile_main(int argc, char **argv)
{
  gw_opt opts[] = {STREAM_OPTS,
                   {"dz", 0, "DZ", "0.5", "layer thickness in diameters", NULL},
                   {"zbase", 0, "Z", "0", "bottom of the first layer", NULL},
                   {"json", 0, "FILE", NULL, "write a JSON summary", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&profile_cmd, opts, argc, argv, &npos, pos);
  gw_profile_params pp = gw_profile_params_default();
  frame_source src;
  if (rc >= 0 || (rc = opt_positive(&profile_cmd, opts, "dz", &pp.dz)) >= 0 ||
      (rc = gw_cli_double(&profile_cmd, opts, "zbase", &pp.zbase)) >= 0) {
    return rc;
  }
  const char *out = gw_cli_str(opts, "out");
  if (!out) {
    return gw_cli_usage_error(&profile_cmd, "missing -o OUT");
  }
  if ((rc = source_from_opts(&profile_cmd, opts, npos, pos, &src)) >= 0) {
    return rc;
  }
  profile_ctx c = {0};
  gw_afile af = {0};
  gw_status st = gw_profile_alloc(&pp, &c.pr);
  if (st == GW_OK) {
    st = gw_afile_open(out, &af);
  }
  long nframes = 0;
  if (st == GW_OK) {
    static const char *const head[] = {"frame", "shake", "realization", "layer", "z_lo",
                                       "z_hi",  "z_mid", "phi",         "count"};
    c.fp = af.fp;
    gw_csv_header(c.fp, 9, head);
    st = stream_frames(&src, "profile", profile_visit, &c, &nframes);
  }
  if (st == GW_OK) {
    cJSON *o = summary_begin("analyze profile", &src, nframes);
    cJSON_AddNumberToObject(o, "dz", pp.dz);
    cJSON_AddNumberToObject(o, "zbase", pp.zbase);
    cJSON_AddNumberToObject(o, "layers_max", (double)c.max_layers);
    st = summary_finish(opts, o);
  }
  st = st == GW_OK ? gw_afile_commit(&af) : (gw_afile_abort(&af), st);
  gw_profile_free(c.pr);
  free(src.idx);
  return st == GW_OK ? GW_EXIT_OK : runtime_fail(&profile_cmd);
}

/* ---------------------------------------------------------------------- bulk */

static const gw_cmd_info bulk_cmd = {
    "analyze bulk", "[options] --in FILE -o bulk.csv [--ensemble ens.csv]",
    "Per frame: the mean centre height Z, the top surface (highest sphere top), the exact\n"
    "packing fraction of the central zone 0.2Z-1.8Z and the product phi*Z.  With\n"
    "--ensemble, also the mean and standard error over realizations grouped by shake, and\n"
    "the product normalised by its late-time value (the mean over the last K shakes).",
    "Frame rows: frame,shake,realization,A,branch,ramp,n,Z,top,h0,h1,phi,phiZ.\n"
    "Ensemble rows: shake,A,branch,ramp,count, then NAME_mean,NAME_stderr for Z, top, phi\n"
    "and phiZ, then product_norm,product_norm_stderr.  An ensemble needs the same N in\n"
    "every frame; a standard error needs two realizations (else it is left empty).  Frames\n"
    "without a shake number are grouped by their index in the file."};

enum { BULK_Z, BULK_TOP, BULK_PHI, BULK_PHIZ, BULK_A, BULK_NVAR };

typedef struct bulk_ctx {
  gw_bulk_params par;
  FILE *fp;
  gw_ensemble *ens; /* NULL without --ensemble */
  size_t n;         /* spheres of the first frame */
  gw_box box;
} bulk_ctx;

static void bulk_write_row(FILE *fp, const gw_frame *f, long index, const gw_bulk *b)
{
  write_frame_cells(fp, f, index);
  gw_csv_num(fp, (f->meta.set & GW_META_A) ? f->meta.amplitude : NAN, 0);
  gw_csv_str(fp, (f->meta.set & GW_META_BRANCH) ? f->meta.branch : "", 0);
  gw_csv_str(fp, (f->meta.set & GW_META_RAMP) ? f->meta.ramp : "", 0);
  gw_csv_int(fp, (long long)b->n, 0);
  const double v[] = {b->Z, b->top, b->h0, b->h1, b->phi, b->phiZ};
  for (size_t k = 0; k < sizeof v / sizeof *v; k++) {
    gw_csv_num(fp, v[k], 0);
  }
  fputc('\n', fp);
}

static gw_status bulk_visit(const gw_frame *f, long index, void *ctx)
{
  bulk_ctx *c = ctx;
  gw_bulk b;
  gw_status st = gw_bulk_compute(&c->par, f, &b);
  if (st != GW_OK) {
    return st;
  }
  if (c->n == 0) {
    c->n = f->n;
    c->box = f->box;
  }
  bulk_write_row(c->fp, f, index, &b);
  if (!c->ens) {
    return GW_OK;
  }
  st = gw_ensemble_require_n(c->ens, f->n, index);
  double x[BULK_NVAR] = {b.Z, b.top, b.phi, b.phiZ,
                         (f->meta.set & GW_META_A) ? f->meta.amplitude : NAN};
  const char *tags[GW_ENS_TAGS] = {f->meta.branch, f->meta.ramp};
  return st == GW_OK ? gw_ensemble_add(c->ens, frame_time(f, index), x, tags) : st;
}

/* the ensemble table, normalising phiZ by the mean of its last k groups */
static gw_status bulk_write_ensemble(const gw_ensemble *e, size_t k, FILE *fp, double *late,
                                     double *lerr)
{
  gw_status st = gw_ensemble_late(e, BULK_PHIZ, k, late, lerr);
  if (st != GW_OK) {
    return st;
  }
  static const char *const head[] = {
      "shake",      "A",         "branch",   "ramp",       "count",        "Z_mean",
      "Z_stderr",   "top_mean",  "top_stderr", "phi_mean", "phi_stderr",   "phiZ_mean",
      "phiZ_stderr", "product_norm", "product_norm_stderr"};
  gw_csv_header(fp, 15, head);
  for (size_t g = 0; g < e->ngroup; g++) {
    gw_csv_int(fp, e->key[g], 1);
    gw_csv_num(fp, gw_ensemble_mean(e, g, BULK_A), 0);
    gw_csv_str(fp, gw_ensemble_tag(e, g, 0), 0);
    gw_csv_str(fp, gw_ensemble_tag(e, g, 1), 0);
    gw_csv_int(fp, e->count[g], 0);
    for (int v = BULK_Z; v <= BULK_PHIZ; v++) {
      gw_csv_num(fp, gw_ensemble_mean(e, g, v), 0);
      gw_csv_num(fp, gw_ensemble_stderr(e, g, v), 0);
    }
    // errors of a ratio, the group's and the late value's taken as independent
    double m = gw_ensemble_mean(e, g, BULK_PHIZ), se = gw_ensemble_stderr(e, g, BULK_PHIZ);
    double p = m / *late;
    double rel = sqrt(pow(se / m, 2) + pow(*lerr / *late, 2));
    gw_csv_num(fp, p, 0);
    gw_csv_num(fp, fabs(p) * rel, 0);
    fputc('\n', fp);
  }
  return GW_OK;
}

/* the JSON summary of a bulk run */
static cJSON *bulk_summary(const bulk_ctx *c, const frame_source *src, long nframes,
                           long long late_k, double late, double lerr)
{
  cJSON *o = summary_begin("analyze bulk", src, nframes);
  cJSON_AddNumberToObject(o, "n", (double)c->n);
  cJSON *box = cJSON_AddObjectToObject(o, "box");
  cJSON_AddNumberToObject(box, "lx", c->box.lx);
  cJSON_AddNumberToObject(box, "ly", c->box.ly);
  cJSON *zone = cJSON_AddObjectToObject(o, "zone");
  cJSON_AddNumberToObject(zone, "lo", c->par.zone_lo);
  cJSON_AddNumberToObject(zone, "hi", c->par.zone_hi);
  if (c->ens) {
    cJSON_AddNumberToObject(o, "shakes", (double)c->ens->ngroup);
    cJSON_AddNumberToObject(o, "late_window", (double)late_k);
    json_num(o, "phiZ_late", late);
    json_num(o, "phiZ_late_stderr", lerr);
  }
  return o;
}

/* the options of bulk, checked */
static int bulk_options(gw_opt *opts, bulk_ctx *c, long long *late_k)
{
  c->par = gw_bulk_params_default();
  int rc;
  if ((rc = gw_cli_double(&bulk_cmd, opts, "zone-lo", &c->par.zone_lo)) >= 0 ||
      (rc = gw_cli_double(&bulk_cmd, opts, "zone-hi", &c->par.zone_hi)) >= 0 ||
      (rc = gw_cli_long(&bulk_cmd, opts, "late", 1, 1000000000, late_k)) >= 0) {
    return rc;
  }
  if (!(c->par.zone_lo >= 0.0 && c->par.zone_hi > c->par.zone_lo)) {
    return gw_cli_usage_error(&bulk_cmd, "need 0 <= --zone-lo < --zone-hi");
  }
  if (!gw_cli_str(opts, "out")) {
    return gw_cli_usage_error(&bulk_cmd, "missing -o OUT");
  }
  return -1;
}

/* run the stream and write the ensemble and summary once it has succeeded */
static gw_status bulk_run(bulk_ctx *c, const frame_source *src, gw_opt *opts,
                          long long late_k)
{
  const char *ens_path = gw_cli_str(opts, "ensemble");
  gw_afile af = {0}, ef = {0};
  gw_status st = gw_afile_open(gw_cli_str(opts, "out"), &af);
  if (st == GW_OK && ens_path) {
    st = gw_ensemble_alloc(BULK_NVAR, &c->ens);
  }
  if (st == GW_OK && ens_path) {
    st = gw_afile_open(ens_path, &ef);
  }
  long nframes = 0;
  double late = NAN, lerr = NAN;
  if (st == GW_OK) {
    static const char *const head[] = {"frame", "shake", "realization", "A",  "branch",
                                       "ramp",  "n",     "Z",           "top", "h0",
                                       "h1",    "phi",   "phiZ"};
    c->fp = af.fp;
    gw_csv_header(c->fp, 13, head);
    st = stream_frames(src, "bulk", bulk_visit, c, &nframes);
  }
  if (st == GW_OK && c->ens) {
    st = bulk_write_ensemble(c->ens, (size_t)late_k, ef.fp, &late, &lerr);
  }
  if (st == GW_OK) {
    st = summary_finish(opts, bulk_summary(c, src, nframes, late_k, late, lerr));
  }
  if (st == GW_OK && c->ens) {
    st = gw_afile_commit(&ef);
  }
  st = st == GW_OK ? gw_afile_commit(&af) : (gw_afile_abort(&af), st);
  if (st != GW_OK && ef.fp) {
    gw_afile_abort(&ef);
  }
  return st;
}

static int bulk_main(int argc, char **argv)
{
  gw_opt opts[] = {STREAM_OPTS,
                   {"ensemble", 'e', "FILE", NULL, "also write the ensemble table by shake", NULL},
                   {"late", 0, "K", "10", "late-time value: mean over the last K shakes", NULL},
                   {"zone-lo", 0, "F", "0.2", "lower plane of the central zone, F * Z", NULL},
                   {"zone-hi", 0, "F", "1.8", "upper plane of the central zone, F * Z", NULL},
                   {"json", 0, "FILE", NULL, "write a JSON summary", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&bulk_cmd, opts, argc, argv, &npos, pos);
  bulk_ctx c = {0};
  long long late_k = 10;
  frame_source src;
  if (rc >= 0 || (rc = bulk_options(opts, &c, &late_k)) >= 0 ||
      (rc = source_from_opts(&bulk_cmd, opts, npos, pos, &src)) >= 0) {
    return rc;
  }
  gw_status st = bulk_run(&c, &src, opts, late_k);
  gw_ensemble_free(c.ens);
  free(src.idx);
  return st == GW_OK ? GW_EXIT_OK : runtime_fail(&bulk_cmd);
}

/* --------------------------------------------------------------------- front */

static const gw_cmd_info front_cmd = {
    "analyze front", "[options] --in FILE -o front.csv",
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
    "no resolvable front has fit_ok 0, empty numbers and the reason in note."};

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
  double zmax;       /* --zmax, 0 for automatic */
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
  return gw_front_find(&c->par, nl, c->z, c->y, weighted ? c->s : NULL, row->surface,
                       &row->fr);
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
  front_row row = {.frame = index, .shake = frame_time(f, index),
                   .realization = frame_realization(f), .count = 1, .Z = b.Z};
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
  return gw_ensemble_add(c->ens, frame_time(f, index), c->y, NULL);
}

/* ensemble mode, after the stream: one fit per shake on the mean profile */
static gw_status front_fit_groups(front_ctx *c)
{
  size_t nl = c->pr->par.nfixed;
  gw_status st = GW_OK;
  for (size_t g = 0; st == GW_OK && c->ens && g < c->ens->ngroup; g++) {
    int weighted = c->ens->count[g] >= 2;
    for (size_t k = 0; k < nl; k++) {
      c->z[k] = gw_profile_zlo(c->pr, k) + 0.5 * c->pp.dz;
      c->y[k] = gw_ensemble_mean(c->ens, g, (int)k + 1);
      c->s[k] = gw_ensemble_stderr(c->ens, g, (int)k + 1);
      // an empty layer has no scatter; give it the smallest error seen, not zero
      weighted = weighted && isfinite(c->s[k]);
    }
    double smin = INFINITY;
    for (size_t k = 0; weighted && k < nl; k++) {
      smin = c->s[k] > 0.0 ? fmin(smin, c->s[k]) : smin;
    }
    for (size_t k = 0; weighted && k < nl; k++) {
      c->s[k] = c->s[k] > 0.0 ? c->s[k] : smin;
    }
    weighted = weighted && isfinite(smin);
    front_row row = {.frame = -1, .shake = c->ens->key[g], .realization = -1,
                     .count = c->ens->count[g], .Z = gw_ensemble_mean(c->ens, g, 0)};
    st = front_fit(c, nl, weighted, &row);
    if (st == GW_OK) {
      st = front_push(c, &row);
    }
  }
  return st;
}

/* speeds along each realization's series (rows of one realization keep file order) */
static gw_status front_speeds(front_ctx *c, double half_window)
{
  size_t n = c->nrow;
  double *buf = malloc(5 * (n ? n : 1) * sizeof *buf);
  size_t *which = malloc((n ? n : 1) * sizeof *which);
  gw_status st = buf && which ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory for speeds");
  char *done = st == GW_OK ? calloc(n ? n : 1, 1) : NULL;
  if (st == GW_OK && !done) {
    st = gw_error(GW_ERR_NOMEM, "out of memory for speeds");
  }
  for (size_t i = 0; st == GW_OK && i < n; i++) {
    if (done[i]) {
      continue;
    }
    size_t m = 0;
    for (size_t j = i; j < n; j++) {
      if (!done[j] && c->rows[j].realization == c->rows[i].realization) {
        const front_row *r = &c->rows[j];
        which[m] = j;
        done[j] = 1;
        buf[m] = (double)r->shake;
        buf[n + m] = r->fr.fit_ok ? r->fr.fit.h : NAN;
        buf[2 * n + m++] = r->fr.fit_ok ? r->fr.fit.h_err : NAN;
      }
    }
    st = gw_front_speed(m, buf, buf + n, buf + 2 * n, half_window, buf + 3 * n, buf + 4 * n);
    for (size_t k = 0; st == GW_OK && k < m; k++) {
      c->rows[which[k]].speed = buf[3 * n + k];
      c->rows[which[k]].speed_err = buf[4 * n + k];
    }
  }
  free(buf);
  free(which);
  free(done);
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
      "frame",   "shake",     "realization",   "count",     "Z",
      "surface", "z_lo",      "z_hi",          "fit_ok",    "h",
      "h_err",   "w",         "w_err",         "w_fixed",   "phi_below",
      "phi_below_err", "phi_above", "phi_above_err", "chi2_red", "h_mid",
      "speed",   "speed_err", "note"};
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

/* the JSON summary of a front run: its settings and how many fronts were found */
static cJSON *front_summary(const front_ctx *c, const frame_source *src, long nframes,
                            int ens, double window)
{
  cJSON *o = summary_begin("analyze front", src, nframes);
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
  if ((rc = opt_positive(&front_cmd, opts, "dz", &c->pp.dz)) >= 0 ||
      (rc = gw_cli_double(&front_cmd, opts, "base-skip", &c->par.base_skip)) >= 0 ||
      (rc = gw_cli_double(&front_cmd, opts, "top-skip", &c->par.top_skip)) >= 0 ||
      (rc = gw_cli_double(&front_cmd, opts, "smooth", &c->par.smooth)) >= 0 ||
      (rc = opt_positive(&front_cmd, opts, "speed-window", window)) >= 0 ||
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

static int front_main(int argc, char **argv)
{
  gw_opt opts[] = {STREAM_OPTS,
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
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&front_cmd, opts, argc, argv, &npos, pos);
  front_ctx c = {0};
  double window = 50.0;
  frame_source src;
  if (rc >= 0 || (rc = front_options(opts, &c, &window)) >= 0 ||
      (rc = source_from_opts(&front_cmd, opts, npos, pos, &src)) >= 0) {
    return rc;
  }
  int ens = gw_cli_flag(opts, "ensemble");
  long nframes = 0;
  gw_status st = gw_profile_alloc(&c.pp, &c.pr);
  if (st == GW_OK) {
    st = stream_frames(&src, "front", ens ? front_visit_ensemble : front_visit, &c, &nframes);
  }
  if (st == GW_OK && ens) {
    st = front_fit_groups(&c);
  }
  if (st == GW_OK) {
    st = front_speeds(&c, window);
  }
  if (st == GW_OK) {
    st = summary_finish(opts, front_summary(&c, &src, nframes, ens, window));
  }
  if (st == GW_OK) {
    st = front_write(&c, gw_cli_str(opts, "out"));
  }
  gw_profile_free(c.pr);
  gw_ensemble_free(c.ens);
  free(c.rows);
  free(c.z);
  free(src.idx);
  return st == GW_OK ? GW_EXIT_OK : runtime_fail(&front_cmd);
}

/* ----------------------------------------------------------------------- fit */

static const gw_cmd_info fit_cmd = {
    "analyze fit", "[options] --in TABLE.csv -o fit.json",
    "Fit compaction laws to phi(t) from a table: the inverse-logarithmic law of Knight et\n"
    "al. (1995), phi_f - dphi / (1 + B ln(1 + t/tau)), and the stretched exponential\n"
    "phi_inf - (phi_inf - phi_0) exp(-(t/tau)^beta), with 1-sigma errors (covariance\n"
    "scaled by chi2/dof), reduced chi2, AICc, BIC and Akaike weights.",
    "Rows whose x, y (or sigma) are empty are left out.  A law that does not converge is\n"
    "reported in the JSON with converged=false and the reason; the command fails only if\n"
    "no law could be fitted."};

/* x, y and sigma of the usable rows */
typedef struct fit_data {
  size_t n;
  double *t, *y, *s; /* s NULL when unweighted */
} fit_data;

/* the column named by option name, or a usage error */
static int fit_column(const gw_table *tab, const char *path, const char *name, int *col)
{
  *col = gw_table_col(tab, name);
  if (*col < 0) {
    gw_error(GW_ERR_FORMAT, "%s has no column \"%s\"", path, name);
    return 0;
  }
  return 1;
}

/* pick the rows with finite values inside [tmin, tmax] */
static gw_status fit_load(const char *path, gw_opt *opts, double tmin, double tmax,
                          fit_data *d)
{
  gw_table *tab;
  gw_status st = gw_table_read(path, &tab);
  if (st != GW_OK) {
    return st;
  }
  const char *sname = gw_cli_str(opts, "sigma");
  int cx, cy, cs = -1;
  if (!fit_column(tab, path, gw_cli_str(opts, "x"), &cx) ||
      !fit_column(tab, path, gw_cli_str(opts, "y"), &cy) ||
      (sname && !fit_column(tab, path, sname, &cs))) {
    gw_table_free(tab);
    return GW_ERR_FORMAT;
  }
  d->t = malloc(3 * (tab->nrow + 1) * sizeof *d->t);
  if (!d->t) {
    gw_table_free(tab);
    return gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
  }
  d->y = d->t + tab->nrow + 1;
  d->s = cs >= 0 ? d->y + tab->nrow + 1 : NULL;
  d->n = 0;
  for (size_t r = 0; r < tab->nrow; r++) {
    double t = gw_table_num(tab, r, cx), y = gw_table_num(tab, r, cy);
    double s = cs >= 0 ? gw_table_num(tab, r, cs) : 1.0;
    if (isfinite(t) && isfinite(y) && isfinite(s) && s > 0.0 && t >= tmin && t <= tmax) {
      d->t[d->n] = t;
      d->y[d->n] = y;
      if (d->s) {
        d->s[d->n] = s;
      }
      d->n++;
    }
  }
  gw_table_free(tab);
  return GW_OK;
}

/* one law's result as JSON */
static cJSON *fit_json_law(gw_law law, gw_status st, const char *why, const gw_law_fit *f,
                           double weight)
{
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "law", gw_law_name(law));
  cJSON_AddBoolToObject(o, "converged", st == GW_OK);
  if (st != GW_OK) {
    cJSON_AddStringToObject(o, "error", why);
    return o;
  }
  cJSON *p = cJSON_AddObjectToObject(o, "parameters");
  for (int k = 0; k < GW_LAW_NP; k++) {
    cJSON *q = cJSON_AddObjectToObject(p, gw_law_param_name(law, k));
    json_num(q, "value", f->p[k]);
    json_num(q, "error", f->err[k]);
  }
  cJSON *cov = cJSON_AddArrayToObject(o, "covariance");
  for (int a = 0; a < GW_LAW_NP; a++) {
    cJSON_AddItemToArray(cov, cJSON_CreateDoubleArray(f->cov + a * GW_LAW_NP, GW_LAW_NP));
  }
  json_num(o, "chi2", f->chi2);
  cJSON_AddNumberToObject(o, "dof", f->dof);
  json_num(o, "chi2_red", f->chi2_red);
  json_num(o, "aicc", f->aic);
  json_num(o, "bic", f->bic);
  json_num(o, "akaike_weight", weight);
  cJSON_AddNumberToObject(o, "iterations", f->iter);
  return o;
}

/* which laws --law names */
static int fit_laws(gw_opt *opts, gw_law *laws, int *nlaw)
{
  const char *l = gw_cli_str(opts, "law");
  *nlaw = 0;
  if (!strcmp(l, "knight") || !strcmp(l, "both")) {
    laws[(*nlaw)++] = GW_LAW_KNIGHT;
  }
  if (!strcmp(l, "kww") || !strcmp(l, "both")) {
    laws[(*nlaw)++] = GW_LAW_KWW;
  }
  if (*nlaw == 0) {
    return gw_cli_usage_error(&fit_cmd, "--law must be knight, kww or both, got \"%s\"", l);
  }
  return -1;
}

/* the fitted curves at the data times, one row per time */
static gw_status fit_write_curve(const char *path, const fit_data *d, int nlaw,
                                 const gw_law *laws, const gw_law_fit *fits,
                                 const gw_status *sts)
{
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st != GW_OK) {
    return st;
  }
  fputs("t,y", af.fp);
  for (int k = 0; k < nlaw; k++) {
    fprintf(af.fp, ",%s", gw_law_name(laws[k]));
  }
  fputc('\n', af.fp);
  for (size_t i = 0; i < d->n; i++) {
    gw_csv_num(af.fp, d->t[i], 1);
    gw_csv_num(af.fp, d->y[i], 0);
    for (int k = 0; k < nlaw; k++) {
      gw_csv_num(af.fp, sts[k] == GW_OK ? gw_law_eval(laws[k], fits[k].p, d->t[i]) : NAN, 0);
    }
    fputc('\n', af.fp);
  }
  return gw_afile_commit(&af);
}

/* fit every law, report each, and write the JSON (and curves) */
static gw_status fit_run(const fit_data *d, gw_opt *opts, int nlaw, const gw_law *laws)
{
  gw_law_fit fits[2];
  gw_status sts[2];
  char why[2][512];
  int nok = 0;
  for (int k = 0; k < nlaw; k++) {
    sts[k] = gw_law_fit_run(laws[k], d->n, d->t, d->y, d->s, &fits[k]);
    snprintf(why[k], sizeof why[k], "%s", sts[k] == GW_OK ? "" : gw_error_message());
    nok += sts[k] == GW_OK;
    if (sts[k] != GW_OK) {
      fprintf(stderr, "granwave analyze fit: %s\n", why[k]);
    }
  }
  if (nok == 0) {
    return gw_error(sts[0], "no law could be fitted: %s", why[0]);
  }
  // Akaike weights over the laws that converged
  gw_law_fit okfits[2];
  double w[2], wk[2] = {NAN, NAN};
  for (int k = 0, j = 0; k < nlaw; k++) {
    if (sts[k] == GW_OK) {
      okfits[j++] = fits[k];
    }
  }
  gw_law_akaike_weights(nok, okfits, w);
  for (int k = 0, j = 0; k < nlaw; k++) {
    wk[k] = sts[k] == GW_OK ? w[j++] : NAN;
  }
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "command", "analyze fit");
  cJSON_AddStringToObject(o, "input", gw_cli_str(opts, "in"));
  cJSON_AddStringToObject(o, "x", gw_cli_str(opts, "x"));
  cJSON_AddStringToObject(o, "y", gw_cli_str(opts, "y"));
  if (d->s) {
    cJSON_AddStringToObject(o, "sigma", gw_cli_str(opts, "sigma"));
  }
  cJSON_AddNumberToObject(o, "points", (double)d->n);
  cJSON *arr = cJSON_AddArrayToObject(o, "fits");
  int best = -1;
  for (int k = 0; k < nlaw; k++) {
    cJSON_AddItemToArray(arr, fit_json_law(laws[k], sts[k], why[k], &fits[k], wk[k]));
    best = sts[k] == GW_OK && (best < 0 || wk[k] > wk[best]) ? k : best;
  }
  cJSON_AddStringToObject(o, "preferred", gw_law_name(laws[best]));
  gw_status st = write_json(gw_cli_str(opts, "out"), o);
  cJSON_Delete(o);
  const char *curve = gw_cli_str(opts, "curve");
  if (st == GW_OK && curve) {
    st = fit_write_curve(curve, d, nlaw, laws, fits, sts);
  }
  return st;
}

static int fit_main(int argc, char **argv)
{
  gw_opt opts[] = {{"in", 'i', "FILE", NULL, "input CSV table (from analyze bulk)", NULL},
                   {"out", 'o', "FILE", NULL, "output JSON ('-' for stdout)", NULL},
                   {"x", 0, "COL", "shake", "time column", NULL},
                   {"y", 0, "COL", "phi_mean", "packing-fraction column", NULL},
                   {"sigma", 0, "COL", NULL, "column of 1-sigma errors (default: unweighted)", NULL},
                   {"law", 0, "L", "both", "knight, kww or both", NULL},
                   {"tmin", 0, "T", NULL, "use rows with t >= T", NULL},
                   {"tmax", 0, "T", NULL, "use rows with t <= T", NULL},
                   {"curve", 0, "FILE", NULL, "also write the fitted curves as CSV", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, nlaw, rc = gw_cli_parse(&fit_cmd, opts, argc, argv, &npos, pos);
  double tmin = -INFINITY, tmax = INFINITY;
  gw_law laws[2];
  if (rc >= 0 || (rc = gw_cli_double(&fit_cmd, opts, "tmin", &tmin)) >= 0 ||
      (rc = gw_cli_double(&fit_cmd, opts, "tmax", &tmax)) >= 0 ||
      (rc = fit_laws(opts, laws, &nlaw)) >= 0) {
    return rc;
  }
  if (!gw_cli_str(opts, "in") || !gw_cli_str(opts, "out") || npos > 0) {
    return gw_cli_usage_error(&fit_cmd, "need --in TABLE and -o OUT (and no other arguments)");
  }
  fit_data d = {0};
  gw_status st = fit_load(gw_cli_str(opts, "in"), opts, tmin, tmax, &d);
  if (st == GW_OK) {
    st = fit_run(&d, opts, nlaw, laws);
  }
  free(d.t);
  return st == GW_OK ? GW_EXIT_OK : runtime_fail(&fit_cmd);
}

/* --------------------------------------------------------------------- model */

static const gw_cmd_info model_cmd = {
    "analyze model",
    "[options] (--sim ENS.csv | --phi0 P --phimax P --z00 H) (--speed V | --front F.csv | "
    "--fit-speed)",
    "The consolidation-wave model (seed eqs. 1-7, eq. 8 with its first term squared): a\n"
    "front at z_max(t) with phimax below and phi0 above.  Predicts Z(t), the central-zone\n"
    "phi(t) over 0.2Z-1.8Z and the normalised product phi Z / (phimax Z(inf)), and, with\n"
    "--sim, sets them beside a simulation's ensemble table and reports the differences.",
    "The front starts at the base at t = 0 and moves at constant --speed (diameters per\n"
    "shake), or at the speed that best fits the simulation's phi(t) (--fit-speed, weighted\n"
    "by phi_stderr, its error where chi2 rises by chi2/dof), or follows a measured front\n"
    "table (the h column of analyze front averaged per shake, linear in between, from 0\n"
    "at t = 0, continued with the mean speed of its last points).  It stops where it meets\n"
    "the surface.  From --sim, phi0 defaults to the first phi, z00 to 2 Z(0) and phimax\n"
    "to the mean phi of the last --late rows.  phimax = phi0 is allowed (the bed then does\n"
    "not change).  Rows: shake,z_max,z0,Z,phi,product,regime, and with --sim also\n"
    "Z_sim,Z_sim_err,phi_sim,phi_sim_err,product_sim,product_sim_err."};

/* A front trajectory: measured points (t, h) or a constant speed. */
typedef struct front_path {
  double speed; /* used when n == 0 */
  size_t n;
  double *t, *h;
  double tail_speed; /* beyond the last point */
} front_path;

/* the simulation columns the model compares with */
typedef struct sim_cols {
  gw_table *tab;
  int t, Z, Ze, phi, phie, prod, prode;
} sim_cols;

static double front_at(const front_path *fp, double t)
{
  if (fp->n == 0) {
    return fp->speed * fmax(t, 0.0);
  }
  if (t <= fp->t[0]) {
    return fp->t[0] > 0.0 ? fp->h[0] * fmax(t, 0.0) / fp->t[0] : fp->h[0];
  }
  for (size_t i = 1; i < fp->n; i++) {
    if (t <= fp->t[i]) {
      double a = (t - fp->t[i - 1]) / (fp->t[i] - fp->t[i - 1]);
      return fp->h[i - 1] + a * (fp->h[i] - fp->h[i - 1]);
    }
  }
  return fp->h[fp->n - 1] + fp->tail_speed * (t - fp->t[fp->n - 1]);
}

/* a measured front: fitted heights averaged per shake, in shake order */
static gw_status front_path_load(const char *path, front_path *fp)
{
  gw_table *tab;
  gw_status st = gw_table_read(path, &tab);
  if (st != GW_OK) {
    return st;
  }
  int cs = gw_table_col(tab, "shake"), ch = gw_table_col(tab, "h");
  if (cs < 0 || ch < 0) {
    gw_table_free(tab);
    return gw_error(GW_ERR_FORMAT, "%s needs columns shake and h (from analyze front)", path);
  }
  gw_ensemble *e;
  st = gw_ensemble_alloc(1, &e);
  for (size_t r = 0; st == GW_OK && r < tab->nrow; r++) {
    double h = gw_table_num(tab, r, ch), t = gw_table_num(tab, r, cs);
    if (isfinite(h) && isfinite(t)) {
      st = gw_ensemble_add(e, (long long)t, &h, NULL);
    }
  }
  gw_table_free(tab);
  if (st == GW_OK && e->ngroup == 0) {
    st = gw_error(GW_ERR_FORMAT, "%s holds no fitted front heights", path);
  }
  fp->t = st == GW_OK ? malloc(2 * e->ngroup * sizeof *fp->t) : NULL;
  if (st == GW_OK && !fp->t) {
    st = gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
  }
  if (st == GW_OK) {
    fp->h = fp->t + e->ngroup;
    fp->n = e->ngroup;
  }
  for (size_t g = 0; st == GW_OK && g < e->ngroup; g++) {
    fp->t[g] = (double)e->key[g];
    fp->h[g] = gw_ensemble_mean(e, g, 0);
  }
  // continue past the data with the mean speed of the last third of the points
  if (st == GW_OK && fp->n >= 2) {
    size_t i0 = fp->n - 1 - (fp->n - 1) / 3 - 1;
    double dt = fp->t[fp->n - 1] - fp->t[i0];
    fp->tail_speed = dt > 0.0 ? fmax(0.0, (fp->h[fp->n - 1] - fp->h[i0]) / dt) : 0.0;
  }
  gw_ensemble_free(e);
  return st;
}

/* find the simulation columns, ensemble names first, per-frame names second */
static gw_status sim_load(const char *path, sim_cols *s)
{
  gw_status st = gw_table_read(path, &s->tab);
  if (st != GW_OK) {
    return st;
  }
  const gw_table *t = s->tab;
  s->t = gw_table_col(t, "shake");
  s->Z = gw_table_col(t, "Z_mean") >= 0 ? gw_table_col(t, "Z_mean") : gw_table_col(t, "Z");
  s->phi = gw_table_col(t, "phi_mean") >= 0 ? gw_table_col(t, "phi_mean")
                                            : gw_table_col(t, "phi");
  s->Ze = gw_table_col(t, "Z_stderr");
  s->phie = gw_table_col(t, "phi_stderr");
  s->prod = gw_table_col(t, "product_norm");
  s->prode = gw_table_col(t, "product_norm_stderr");
  if (s->t < 0 || s->Z < 0 || s->phi < 0 || t->nrow == 0) {
    return gw_error(GW_ERR_FORMAT, "%s needs rows with shake, Z (or Z_mean) and phi (or "
                    "phi_mean): a table from analyze bulk", path);
  }
  return GW_OK;
}

/* a simulation cell, NaN when the column is absent */
static double sim_num(const sim_cols *s, size_t r, int c)
{
  return c >= 0 ? gw_table_num(s->tab, r, c) : NAN;
}

/* defaults of phi0, z00 and phimax from the simulation */
static gw_status model_defaults(const sim_cols *s, gw_opt *opts, long long late,
                                gw_wave_params *wp)
{
  size_t n = s->tab->nrow, k = (size_t)late < n ? (size_t)late : n;
  if (!gw_cli_str(opts, "phi0")) {
    wp->phi0 = sim_num(s, 0, s->phi);
  }
  if (!gw_cli_str(opts, "z00")) {
    wp->z00 = 2.0 * sim_num(s, 0, s->Z);
  }
  if (!gw_cli_str(opts, "phimax")) {
    double sum = 0.0;
    for (size_t r = n - k; r < n; r++) {
      sum += sim_num(s, r, s->phi);
    }
    wp->phimax = sum / (double)k;
  }
  return gw_wave_check(wp);
}

/* accumulated squared differences model - simulation */
typedef struct model_diff {
  double phi2, Z2, prod2;
  size_t n, nprod;
  double dip_model, dip_sim;
} model_diff;

/* one output row; with a simulation also its columns and the differences */
static void model_row(FILE *fp, double t, const gw_wave_state *w, const sim_cols *s,
                      size_t r, double late_phiZ, model_diff *d)
{
  gw_csv_num(fp, t, 1);
  const double v[] = {w->zmax, w->z0, w->Z, w->phi, w->product};
  for (int k = 0; k < 5; k++) {
    gw_csv_num(fp, v[k], 0);
  }
  gw_csv_int(fp, w->regime, 0);
  d->dip_model = fmin(d->dip_model, w->product);
  if (s) {
    double Z = sim_num(s, r, s->Z), phi = sim_num(s, r, s->phi);
    double prod = s->prod >= 0 ? sim_num(s, r, s->prod) : phi * Z / late_phiZ;
    const double u[] = {Z, sim_num(s, r, s->Ze), phi, sim_num(s, r, s->phie), prod,
                        sim_num(s, r, s->prode)};
    for (int k = 0; k < 6; k++) {
      gw_csv_num(fp, u[k], 0);
    }
    d->Z2 += (w->Z - Z) * (w->Z - Z);
    d->phi2 += (w->phi - phi) * (w->phi - phi);
    d->n++;
    if (isfinite(prod)) {
      d->prod2 += (w->product - prod) * (w->product - prod);
      d->nprod++;
      d->dip_sim = fmin(d->dip_sim, prod);
    }
  }
  fputc('\n', fp);
}

/* the late-time phi Z of a per-frame table (mean over its last rows) */
static double sim_late_phiZ(const sim_cols *s, long long late)
{
  size_t n = s->tab->nrow, k = (size_t)late < n ? (size_t)late : n;
  double sum = 0.0;
  for (size_t r = n - k; r < n; r++) {
    sum += sim_num(s, r, s->phi) * sim_num(s, r, s->Z);
  }
  return sum / (double)k;
}

/* fit the constant front speed to the simulation's phi (weighted by its errors if all
 * rows have them) */
static gw_status model_fit_speed(const sim_cols *s, const gw_wave_params *wp,
                                 gw_wave_speed_fit *f)
{
  size_t n = s->tab->nrow, m = 0;
  double *buf = malloc(3 * n * sizeof *buf);
  if (!buf) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a speed fit");
  }
  int weighted = s->phie >= 0;
  for (size_t r = 0; r < n; r++) {
    double t = sim_num(s, r, s->t), phi = sim_num(s, r, s->phi), e = sim_num(s, r, s->phie);
    if (isfinite(t) && isfinite(phi)) {
      buf[m] = t;
      buf[n + m] = phi;
      buf[2 * n + m++] = e;
      weighted = weighted && e > 0.0;
    }
  }
  gw_status st = gw_wave_fit_speed(wp, m, buf, buf + n, weighted ? buf + 2 * n : NULL, f);
  free(buf);
  return st;
}

/* the model summary */
static cJSON *model_summary(const gw_wave_params *wp, const front_path *fp,
                            const model_diff *d, int with_sim, const gw_wave_speed_fit *sf)
{
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "command", "analyze model");
  cJSON_AddNumberToObject(o, "phi0", wp->phi0);
  cJSON_AddNumberToObject(o, "phimax", wp->phimax);
  cJSON_AddNumberToObject(o, "z00", wp->z00);
  cJSON_AddNumberToObject(o, "zone_lo", wp->zone_lo);
  cJSON_AddNumberToObject(o, "zone_hi", wp->zone_hi);
  cJSON_AddNumberToObject(o, "z_final", gw_wave_zfinal(wp));
  if (fp->n) {
    cJSON_AddNumberToObject(o, "front_points", (double)fp->n);
  } else {
    cJSON_AddNumberToObject(o, "speed", fp->speed);
  }
  if (sf) {
    cJSON *f = cJSON_AddObjectToObject(o, "speed_fit");
    json_num(f, "speed", sf->v);
    json_num(f, "error", sf->v_err);
    json_num(f, "chi2", sf->chi2);
    cJSON_AddNumberToObject(f, "dof", sf->dof);
    json_num(f, "chi2_red", sf->chi2_red);
  }
  json_num(o, "product_min_model", d->dip_model);
  if (with_sim && d->n) {
    json_num(o, "product_min_sim", d->dip_sim);
    json_num(o, "rms_phi", sqrt(d->phi2 / (double)d->n));
    json_num(o, "rms_Z", sqrt(d->Z2 / (double)d->n));
    json_num(o, "rms_product", d->nprod ? sqrt(d->prod2 / (double)d->nprod) : NAN);
  }
  return o;
}

/* evaluate at the simulation's times, or on a grid, and write the table */
static gw_status model_write(const char *out, const gw_wave_params *wp, const front_path *fp,
                             const sim_cols *s, double t_end, double dt, long long late,
                             model_diff *d)
{
  gw_afile af;
  gw_status st = gw_afile_open(out, &af);
  if (st != GW_OK) {
    return st;
  }
  static const char *const head[] = {"shake",     "z_max",   "z0",          "Z",
                                     "phi",       "product", "regime",      "Z_sim",
                                     "Z_sim_err", "phi_sim", "phi_sim_err", "product_sim",
                                     "product_sim_err"};
  gw_csv_header(af.fp, s ? 13 : 7, head);
  d->dip_model = d->dip_sim = INFINITY;
  double late_phiZ = s ? sim_late_phiZ(s, late) : NAN;
  size_t n = s ? s->tab->nrow : (size_t)floor(t_end / dt + 1e-9) + 1;
  for (size_t r = 0; r < n; r++) {
    double t = s ? sim_num(s, r, s->t) : (double)r * dt;
    gw_wave_state w;
    gw_wave_eval(wp, front_at(fp, t), &w);
    model_row(af.fp, t, &w, s, r, late_phiZ, d);
  }
  return gw_afile_commit(&af);
}

/* the model's numeric options */
static int model_options(gw_opt *opts, gw_wave_params *wp, front_path *fp, double *t_end,
                         double *dt, long long *late)
{
  int rc;
  if ((rc = gw_cli_double(&model_cmd, opts, "phi0", &wp->phi0)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "phimax", &wp->phimax)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "z00", &wp->z00)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "zone-lo", &wp->zone_lo)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "zone-hi", &wp->zone_hi)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "speed", &fp->speed)) >= 0 ||
      (rc = opt_positive(&model_cmd, opts, "t-end", t_end)) >= 0 ||
      (rc = opt_positive(&model_cmd, opts, "dt", dt)) >= 0 ||
      (rc = gw_cli_long(&model_cmd, opts, "late", 1, 1000000000, late)) >= 0) {
    return rc;
  }
  int have_speed = gw_cli_str(opts, "speed") != NULL, have_front = !!gw_cli_str(opts, "front");
  int fit = gw_cli_flag(opts, "fit-speed");
  if (have_speed + have_front + fit != 1) {
    return gw_cli_usage_error(&model_cmd,
                              "give exactly one of --speed V, --front FILE and --fit-speed");
  }
  if (fit && !gw_cli_str(opts, "sim")) {
    return gw_cli_usage_error(&model_cmd, "--fit-speed needs --sim");
  }
  if (have_speed && !(fp->speed >= 0.0)) {
    return gw_cli_usage_error(&model_cmd, "--speed must be >= 0");
  }
  int sim = gw_cli_str(opts, "sim") != NULL;
  if (!sim && (!gw_cli_str(opts, "phi0") || !gw_cli_str(opts, "phimax") ||
               !gw_cli_str(opts, "z00"))) {
    return gw_cli_usage_error(&model_cmd, "without --sim, give --phi0, --phimax and --z00");
  }
  if (!gw_cli_str(opts, "out")) {
    return gw_cli_usage_error(&model_cmd, "missing -o OUT");
  }
  return -1;
}

static int model_main(int argc, char **argv)
{
  gw_opt opts[] = {{"out", 'o', "FILE", NULL, "output CSV table ('-' for stdout)", NULL},
                   {"sim", 0, "FILE", NULL, "simulation table from analyze bulk (--ensemble)", NULL},
                   {"phi0", 0, "P", NULL, "initial packing fraction (default: first sim phi)", NULL},
                   {"phimax", 0, "P", NULL, "consolidated packing fraction (default: late sim phi)", NULL},
                   {"z00", 0, "H", NULL, "initial surface height z0(0) (default: 2 Z(0))", NULL},
                   {"speed", 0, "V", NULL, "constant front speed, diameters per shake", NULL},
                   {"front", 0, "FILE", NULL, "measured front table from analyze front", NULL},
                   {"fit-speed", 0, NULL, NULL, "fit the constant front speed to the sim's phi(t)", NULL},
                   {"late", 0, "K", "10", "phimax default: mean phi of the last K sim rows", NULL},
                   {"t-end", 0, "T", "1000", "without --sim: last time of the grid", NULL},
                   {"dt", 0, "T", "1", "without --sim: time step of the grid", NULL},
                   {"zone-lo", 0, "F", "0.2", "lower zone plane, F * Z", NULL},
                   {"zone-hi", 0, "F", "1.8", "upper zone plane, F * Z", NULL},
                   {"json", 0, "FILE", NULL, "write a JSON summary", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&model_cmd, opts, argc, argv, &npos, pos);
  gw_wave_params wp = gw_wave_params_make(NAN, NAN, NAN);
  front_path fp = {0};
  double t_end = 1000.0, dt = 1.0;
  long long late = 10;
  if (rc >= 0 || (rc = model_options(opts, &wp, &fp, &t_end, &dt, &late)) >= 0) {
    return rc;
  }
  if (npos > 0) {
    return gw_cli_usage_error(&model_cmd, "unexpected argument \"%s\"", pos[0]);
  }
  sim_cols s = {0};
  const char *sim = gw_cli_str(opts, "sim"), *front = gw_cli_str(opts, "front");
  gw_status st = sim ? sim_load(sim, &s) : GW_OK;
  if (st == GW_OK) {
    st = sim ? model_defaults(&s, opts, late, &wp) : gw_wave_check(&wp);
  }
  if (st == GW_OK && front) {
    st = front_path_load(front, &fp);
  }
  gw_wave_speed_fit sf;
  int fit = gw_cli_flag(opts, "fit-speed");
  if (st == GW_OK && fit) {
    st = model_fit_speed(&s, &wp, &sf);
    fp.speed = sf.v;
  }
  model_diff d = {0};
  if (st == GW_OK) {
    st = model_write(gw_cli_str(opts, "out"), &wp, &fp, sim ? &s : NULL, t_end, dt, late, &d);
  }
  const char *json = gw_cli_str(opts, "json");
  if (st == GW_OK && json) {
    cJSON *o = model_summary(&wp, &fp, &d, sim != NULL, fit ? &sf : NULL);
    st = write_json(json, o);
    cJSON_Delete(o);
  }
  gw_table_free(s.tab);
  free(fp.t);
  return st == GW_OK ? GW_EXIT_OK : runtime_fail(&model_cmd);
}

/* ------------------------------------------------------------------ dispatch */

typedef struct analyze_sub {
  const char *name;
  int (*run)(int argc, char **argv);
  const char *summary;
} analyze_sub;

static const analyze_sub subs[] = {
    {"profile", profile_main, "layer packing fractions phi(z) from exact cap volumes"},
    {"bulk", bulk_main, "Z, top, central-zone phi, phi*Z; ensemble means by shake"},
    {"front", front_main, "consolidation-front height, width, errors and speed"},
    {"fit", fit_main, "Knight inverse-log law and stretched exponential fits"},
    {"model", model_main, "the consolidation-wave model against a simulation"},
};
enum { NSUBS = sizeof subs / sizeof subs[0] };

static void analyze_usage(FILE *fp)
{
  fprintf(fp, "usage: granwave analyze SUBCOMMAND [options]\n\nMeasure trajectories and "
              "their tables.\n\nsubcommands:\n");
  for (int k = 0; k < NSUBS; k++) {
    fprintf(fp, "  %-8s %s\n", subs[k].name, subs[k].summary);
  }
  fprintf(fp, "\nRun 'granwave analyze SUBCOMMAND --help' for its options.\n"
              "Exit status: 0 success, 1 runtime error, 2 usage error.\n");
}

int gw_cmd_analyze_main(int argc, char **argv)
{
  if (argc < 2) {
    analyze_usage(stderr);
    return GW_EXIT_USAGE;
  }
  if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
    analyze_usage(stdout);
    return GW_EXIT_OK;
  }
  for (int k = 0; k < NSUBS; k++) {
    if (!strcmp(argv[1], subs[k].name)) {
      return subs[k].run(argc - 1, argv + 1);
    }
  }
  fprintf(stderr, "granwave analyze: unknown subcommand '%s' (valid: profile bulk front fit "
                  "model); see 'granwave analyze --help'\n", argv[1]);
  return GW_EXIT_USAGE;
}
