/* cli/cmd_analyze.c -- granwave analyze profile|bulk|front|fit|model.
 *
 * profile, bulk and front stream a trajectory one frame at a time: memory holds one frame
 * plus what the output needs (a result row per frame for front, whose speeds need the
 * whole series; an accumulator per shake for ensembles).  fit and model read the small
 * CSV tables the others write (cmd_analyze_fit.c; front is in cmd_analyze_front.c).  Each
 * subcommand computes only what it is asked for.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "gw_analyze.h"
#include "order_cli.h"
#include "ranks.h"

int gw_cmd_analyze_front_main(int argc, char **argv); /* cmd_analyze_front.c */
int gw_cmd_analyze_fit_main(int argc, char **argv);
int gw_cmd_analyze_model_main(int argc, char **argv);

/* the three leading cells of every per-frame row */
static void write_frame_cells(FILE *fp, const gw_frame *f, long index)
{
  gw_csv_int(fp, index, 1);
  gw_csv_int(fp, gw_cli_frame_time(f, index), 0);
  gw_csv_int(fp, gw_cli_frame_realization(f), 0);
}
/* ------------------------------------------------------------------- profile */

static const gw_cmd_info profile_cmd = {
    "analyze profile", "[options] --in FILE -o profile.csv",
    "Layer packing fractions phi(z) of every selected frame from exact sphere-slab\n"
    "intersection volumes (spherical caps), with the number of centres per layer.",
    "One row per (frame, layer): frame,shake,realization,layer,z_lo,z_hi,z_mid,phi,count.\n"
    "Layers run from --zbase up to the highest sphere top of each frame."};

typedef struct profile_ctx {
  gw_profile_params pp;
  gw_profile *pr;
  FILE *fp;
  size_t max_layers; /* most layers of any frame */
  cJSON *frames;     /* per-frame JSON summaries, NULL without --json */
} profile_ctx;

/* What commit needs of a frame: its layer count and the measured profile for the JSON
 * summary (densest layer, mean phi) with the frame's keys. */
typedef struct profile_aux {
  size_t layers, n;
  long long shake, realization;
  double phi_max, z_phi_max, phi_mean;
} profile_aux;

static void profile_aux_fill(const gw_profile *pr, const gw_frame *f, long index, profile_aux *a)
{
  memset(a, 0, sizeof *a); /* padding too: the bytes travel between ranks */
  double max = NAN, sum = 0.0, zmax = NAN;
  for (size_t k = 0; k < pr->nlayer; k++) {
    sum += pr->phi[k];
    if (!(pr->phi[k] <= max)) {
      max = pr->phi[k];
      zmax = 0.5 * (gw_profile_zlo(pr, k) + gw_profile_zlo(pr, k + 1));
    }
  }
  a->layers = pr->nlayer;
  a->n = f->n;
  a->shake = gw_cli_frame_time(f, index);
  a->realization = gw_cli_frame_realization(f);
  a->phi_max = max;
  a->z_phi_max = zmax;
  a->phi_mean = pr->nlayer ? sum / (double)pr->nlayer : NAN;
}

static gw_status profile_visit(const gw_frame *f, long index, void *ctx)
{
  profile_ctx *c = ctx;
  gw_status st = gw_profile_compute(c->pr, f);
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

/* a frame on a thread of its own: its rows, and its profile's summary for commit */
static gw_status profile_compute(void *ctx, const gw_frame *f, long index, const gw_cli_work *w)
{
  profile_ctx c = {.pr = w->scratch, .fp = w->out[0]};
  (void)ctx;
  gw_status st = profile_visit(f, index, &c);
  profile_aux a;
  profile_aux_fill(c.pr, f, index, &a);
  fwrite(&a, sizeof a, 1, w->aux);
  return st;
}

/* in frame order: the most layers, and the frame's JSON summary */
static gw_status profile_commit(void *ctx, long index, const char *aux, size_t size)
{
  profile_ctx *c = ctx;
  profile_aux a;
  gw_status st = gw_cli_aux_take(aux, size, &a, sizeof a, "profile summary");
  if (st != GW_OK) {
    return st;
  }
  c->max_layers = a.layers > c->max_layers ? a.layers : c->max_layers;
  if (c->frames) {
    cJSON *o = gw_cli_frame_json_at(c->frames, index, a.shake, a.realization, a.n);
    cJSON_AddNumberToObject(o, "layers", (double)a.layers);
    gw_cli_json_num(o, "phi_max", a.phi_max);
    gw_cli_json_num(o, "z_phi_max", a.z_phi_max);
    gw_cli_json_num(o, "phi_mean", a.phi_mean);
  }
  return GW_OK;
}

static gw_status profile_scratch(void *ctx, void **scratch)
{
  profile_ctx *c = ctx;
  return gw_profile_alloc(&c->pp, (gw_profile **)scratch);
}

static void profile_scratch_free(void *scratch)
{
  gw_profile_free(scratch);
}

static int profile_main(int argc, char **argv)
{
  gw_opt opts[] = {GW_CLI_STREAM_OPTS,
                   {"dz", 0, "DZ", "0.5", "layer thickness in diameters", NULL},
                   {"zbase", 0, "Z", "0", "bottom of the first layer", NULL},
                   {"json", 0, "FILE", NULL, "write a JSON summary", NULL},
                   GW_CLI_THREADS_OPT("frames"),
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&profile_cmd, opts, argc, argv, &npos, pos);
  gw_profile_params pp = gw_profile_params_default();
  gw_cli_source src;
  long long threads = 0;
  if (rc >= 0 || (rc = gw_cli_positive(&profile_cmd, opts, "dz", &pp.dz)) >= 0 ||
      (rc = gw_cli_double(&profile_cmd, opts, "zbase", &pp.zbase)) >= 0 ||
      (rc = gw_cli_threads(&profile_cmd, opts, &threads)) >= 0) {
    return rc;
  }
  const char *out = gw_cli_str(opts, "out");
  if (!out) {
    return gw_cli_usage_error(&profile_cmd, "missing -o OUT");
  }
  if ((rc = gw_cli_source_open(&profile_cmd, opts, npos, pos, &src)) >= 0) {
    return rc;
  }
  profile_ctx c = {.pp = pp, .frames = gw_cli_str(opts, "json") ? cJSON_CreateArray() : NULL};
  gw_afile af = {0};
  double t0 = gw_clock();
  gw_status st = gw_afile_open(gw_cli_out_path(out), &af);
  long nframes = 0;
  if (st == GW_OK) {
    static const char *const head[] = {"frame", "shake", "realization", "layer", "z_lo",
                                       "z_hi",  "z_mid", "phi",         "count"};
    gw_csv_header(af.fp, 9, head);
  }
  gw_cli_frames job = {.label = "granwave analyze profile",
                       .nout = 1,
                       .out = {af.fp},
                       .threads = (int)threads,
                       .ctx = &c,
                       .compute = profile_compute,
                       .commit = profile_commit,
                       .scratch_new = profile_scratch,
                       .scratch_free = profile_scratch_free};
  st = gw_cli_frames_run(&src, &job, st, &nframes);
  if (st == GW_OK) {
    cJSON *o = gw_cli_summary_begin("analyze profile", &src, nframes);
    cJSON_AddNumberToObject(o, "dz", pp.dz);
    cJSON_AddNumberToObject(o, "zbase", pp.zbase);
    cJSON_AddNumberToObject(o, "layers_max", (double)c.max_layers);
    if (c.frames) {
      cJSON_AddItemToObject(o, "per_frame", c.frames);
      c.frames = NULL;
    }
    st = gw_cli_summary_finish(opts, o);
  }
  cJSON_Delete(c.frames);
  st = st == GW_OK ? gw_afile_commit(&af) : (gw_afile_abort(&af), st);
  free(src.idx);
  if (st != GW_OK) {
    return gw_cli_runtime_fail(&profile_cmd);
  }
  static const char *const written[] = {"out", "json", NULL};
  gw_cli_wrote_outputs(&profile_cmd, opts, written, t0, "%ld frame%s, up to %zu layers", nframes,
                       nframes == 1 ? "" : "s", c.max_layers);
  return GW_EXIT_OK;
}

/* ---------------------------------------------------------------------- bulk */

static const gw_cmd_info bulk_cmd = {
    "analyze bulk", "[options] --in FILE|--sweep PREFIX.csv -o bulk.csv [--ensemble ens.csv]",
    "Per frame: the mean centre height Z, the top surface (highest sphere top), the exact\n"
    "packing fraction of the central zone 0.2Z-1.8Z and the product phi*Z.  With\n"
    "--ensemble, also the mean and standard error over realizations grouped by shake, and\n"
    "the product normalised two ways: by its late-time value (the mean over the last K\n"
    "shakes) and by the value of a uniform bed.",
    "Frame rows: frame,shake,realization,A,branch,ramp,n,Z,top,h0,h1,phi,phiZ.\n"
    "Ensemble rows: shake,A,branch,ramp,count, then NAME_mean,NAME_stderr for Z, top, phi\n"
    "and phiZ, then product_norm,product_norm_stderr (<phi Z> / <phi Z>(late)), then\n"
    "product_uniform,product_uniform_stderr: <phi Z / (N v / (2 Lx Ly))>, v = pi/6, N and\n"
    "the box of each frame.  A bed of uniform packing fraction phi up to height H has\n"
    "Z = H/2 and phi H Lx Ly = N v, so its phi Z is N v / (2 Lx Ly) whatever phi is: 1\n"
    "means the central zone is as dense as a uniform bed of the same height, and unlike\n"
    "product_norm it does not depend on the late window.  An ensemble needs the same N in\n"
    "every frame; a standard error needs two realizations (else it is left empty).  Frames\n"
    "without a shake number are grouped by their index in the file.  With --sweep, every\n"
    "point of a sweep's table in turn, each table once with the point as its first column."};

enum { BULK_Z, BULK_TOP, BULK_PHI, BULK_PHIZ, BULK_A, BULK_UNIFORM, BULK_NVAR };

typedef struct bulk_ctx {
  gw_bulk_params par;
  gw_ensemble *ens; /* NULL without --ensemble */
  size_t n;         /* spheres of the first frame */
  gw_box box;
  cJSON *frames; /* per-frame measures for the JSON summary, NULL without --json */
  double sum[4]; /* sums over frames of Z, top, phi, phiZ, for their means */
} bulk_ctx;

/* the frame's measures for the JSON summary */
/* What commit needs of a frame: its bulk values and the keys of its ensemble group. */
typedef struct bulk_aux {
  gw_bulk b;
  size_t n;
  gw_box box;
  long long time, realization;
  double A; /* NAN: the frame has no amplitude */
  char tags[GW_ENS_TAGS][GW_KEY_MAX];
} bulk_aux;

/* the sums for the means, and the frame's measured values in the JSON summary */
static void bulk_frame_json(bulk_ctx *c, long index, const bulk_aux *a)
{
  const double v[] = {a->b.Z, a->b.top, a->b.phi, a->b.phiZ};
  for (int k = 0; k < 4; k++) {
    c->sum[k] += v[k];
  }
  if (!c->frames) {
    return;
  }
  cJSON *o = gw_cli_frame_json_at(c->frames, index, a->time, a->realization, a->n);
  if (!isnan(a->A)) {
    cJSON_AddNumberToObject(o, "A", a->A);
  }
  gw_cli_json_num(o, "Z", a->b.Z);
  gw_cli_json_num(o, "top", a->b.top);
  gw_cli_json_num(o, "h0", a->b.h0);
  gw_cli_json_num(o, "h1", a->b.h1);
  gw_cli_json_num(o, "phi", a->b.phi);
  gw_cli_json_num(o, "phiZ", a->b.phiZ);
}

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

/* phi Z of a bed of uniform packing fraction holding the same spheres in the same box:
 * phi H A = N v and Z = H / 2 give N v / (2 A), independent of phi and H */
static double bulk_uniform_phiZ(const gw_bulk *b, double radius)
{
  double v = 4.0 / 3.0 * GW_PI * radius * radius * radius;
  return (double)b->n * v / (2.0 * b->area);
}

/* a frame on a thread of its own: its row, and its values for the ensemble */
static gw_status bulk_compute(void *ctx, const gw_frame *f, long index, const gw_cli_work *w)
{
  const bulk_ctx *c = ctx;
  bulk_aux a;
  memset(&a, 0, sizeof a); /* padding too: the bytes travel between ranks */
  a.n = f->n;
  a.box = f->box;
  a.time = gw_cli_frame_time(f, index);
  a.realization = gw_cli_frame_realization(f);
  gw_status st = gw_bulk_compute(&c->par, f, &a.b);
  if (st != GW_OK) {
    return st;
  }
  bulk_write_row(w->out[0], f, index, &a.b);
  a.A = (f->meta.set & GW_META_A) ? f->meta.amplitude : NAN;
  snprintf(a.tags[0], GW_KEY_MAX, "%s", f->meta.branch);
  snprintf(a.tags[1], GW_KEY_MAX, "%s", f->meta.ramp);
  fwrite(&a, sizeof a, 1, w->aux);
  return GW_OK;
}

/* in frame order: the first frame's N and box, the ensemble's sums */
static gw_status bulk_commit(void *ctx, long index, const char *aux, size_t size)
{
  bulk_ctx *c = ctx;
  bulk_aux a;
  gw_status st = gw_cli_aux_take(aux, size, &a, sizeof a, "bulk values");
  if (st != GW_OK) {
    return st;
  }
  if (c->n == 0) {
    c->n = a.n;
    c->box = a.box;
  }
  bulk_frame_json(c, index, &a);
  if (!c->ens) {
    return GW_OK;
  }
  st = gw_ensemble_require_n(c->ens, a.n, index);
  double x[BULK_NVAR] = {a.b.Z,    a.b.top, a.b.phi,
                         a.b.phiZ, a.A,     a.b.phiZ / bulk_uniform_phiZ(&a.b, c->par.radius)};
  const char *tags[GW_ENS_TAGS] = {a.tags[0], a.tags[1]};
  return st == GW_OK ? gw_ensemble_add(c->ens, a.time, x, tags) : st;
}

/* the ensemble table, normalising phiZ by the mean of its last k groups */
static gw_status bulk_write_ensemble(const gw_ensemble *e, size_t k, FILE *fp, double *late,
                                     double *lerr)
{
  gw_status st = gw_ensemble_late(e, BULK_PHIZ, k, late, lerr);
  if (st != GW_OK) {
    return st;
  }
  static const char *const head[] = {"shake",
                                     "A",
                                     "branch",
                                     "ramp",
                                     "count",
                                     "Z_mean",
                                     "Z_stderr",
                                     "top_mean",
                                     "top_stderr",
                                     "phi_mean",
                                     "phi_stderr",
                                     "phiZ_mean",
                                     "phiZ_stderr",
                                     "product_norm",
                                     "product_norm_stderr",
                                     "product_uniform",
                                     "product_uniform_stderr"};
  gw_csv_header(fp, 17, head);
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
    // the uniform bed's value is exact, so its error is the mean ratio's own
    gw_csv_num(fp, gw_ensemble_mean(e, g, BULK_UNIFORM), 0);
    gw_csv_num(fp, gw_ensemble_stderr(e, g, BULK_UNIFORM), 0);
    fputc('\n', fp);
  }
  return GW_OK;
}

/* the JSON summary of a bulk run */
static cJSON *bulk_summary(bulk_ctx *c, const gw_cli_source *src, long nframes, long long late_k,
                           double late, double lerr)
{
  cJSON *o = gw_cli_summary_begin("analyze bulk", src, nframes);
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
    gw_cli_json_num(o, "phiZ_late", late);
    gw_cli_json_num(o, "phiZ_late_stderr", lerr);
  }
  cJSON *mean = cJSON_AddObjectToObject(o, "mean"); /* over the frames */
  static const char *const names[] = {"Z", "top", "phi", "phiZ"};
  for (int k = 0; k < 4; k++) {
    gw_cli_json_num(mean, names[k], nframes ? c->sum[k] / (double)nframes : NAN);
  }
  if (c->frames) {
    cJSON_AddItemToObject(o, "per_frame", c->frames);
    c->frames = NULL;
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
static gw_status bulk_run(bulk_ctx *c, const gw_cli_source *src, gw_opt *opts, long long late_k,
                          int threads, long *nframes_out)
{
  const char *ens_path = gw_cli_out_path(gw_cli_str(opts, "ensemble"));
  gw_afile af = {0}, ef = {0};
  gw_status st = gw_afile_open(gw_cli_out_path(gw_cli_str(opts, "out")), &af);
  if (st == GW_OK && ens_path) {
    st = gw_ensemble_alloc(BULK_NVAR, &c->ens);
  }
  if (st == GW_OK && ens_path) {
    st = gw_afile_open(ens_path, &ef);
  }
  long nframes = 0;
  double late = NAN, lerr = NAN;
  if (st == GW_OK) {
    static const char *const head[] = {"frame", "shake", "realization", "A",  "branch", "ramp", "n",
                                       "Z",     "top",   "h0",          "h1", "phi",    "phiZ"};
    gw_csv_header(af.fp, 13, head);
  }
  gw_cli_frames job = {.label = "granwave analyze bulk",
                       .nout = 1,
                       .out = {af.fp},
                       .threads = threads,
                       .ctx = c,
                       .compute = bulk_compute,
                       .commit = bulk_commit};
  st = gw_cli_frames_run(src, &job, st, &nframes);
  if (st == GW_OK && c->ens) {
    st = bulk_write_ensemble(c->ens, (size_t)late_k, ef.fp, &late, &lerr);
  }
  if (st == GW_OK) {
    st = gw_cli_summary_finish(opts, bulk_summary(c, src, nframes, late_k, late, lerr));
  }
  *nframes_out = nframes;
  if (st == GW_OK && c->ens) {
    st = gw_afile_commit(&ef);
  }
  st = st == GW_OK ? gw_afile_commit(&af) : (gw_afile_abort(&af), st);
  if (st != GW_OK && ef.fp) {
    gw_afile_abort(&ef);
  }
  return st;
}

/* bulk on one trajectory, the options parsed */
static int bulk_one(gw_opt *opts, int npos, char **pos)
{
  bulk_ctx c = {0};
  long long late_k = 10, threads = 0;
  gw_cli_source src;
  int rc;
  if ((rc = bulk_options(opts, &c, &late_k)) >= 0 ||
      (rc = gw_cli_threads(&bulk_cmd, opts, &threads)) >= 0 ||
      (rc = gw_cli_source_open(&bulk_cmd, opts, npos, pos, &src)) >= 0) {
    return rc;
  }
  double t0 = gw_clock();
  long nframes = 0;
  c.frames = gw_cli_str(opts, "json") ? cJSON_CreateArray() : NULL;
  gw_status st = bulk_run(&c, &src, opts, late_k, (int)threads, &nframes);
  gw_ensemble_free(c.ens);
  cJSON_Delete(c.frames);
  free(src.idx);
  if (st != GW_OK) {
    return gw_cli_runtime_fail(&bulk_cmd);
  }
  static const char *const written[] = {"out", "ensemble", "json", NULL};
  gw_cli_wrote_outputs(&bulk_cmd, opts, written, t0, "%ld frame%s, N = %zu", nframes,
                       nframes == 1 ? "" : "s", c.n);
  return GW_EXIT_OK;
}

static int bulk_main(int argc, char **argv)
{
  gw_opt opts[] = {GW_CLI_STREAM_OPTS,
                   {"ensemble", 'e', "FILE", NULL, "also write the ensemble table by shake", NULL},
                   {"late", 0, "K", "10", "late-time value: mean over the last K shakes", NULL},
                   {"zone-lo", 0, "F", "0.2", "lower plane of the central zone, F * Z", NULL},
                   {"zone-hi", 0, "F", "1.8", "upper plane of the central zone, F * Z", NULL},
                   {"json", 0, "FILE", NULL, "write a JSON summary", NULL},
                   GW_CLI_SWEEP_OPT,
                   GW_CLI_THREADS_OPT("frames"),
                   {0}};
  static const char *const outputs[] = {"out", "ensemble", "json", NULL};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&bulk_cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0) {
    return rc;
  }
  return gw_cli_str(opts, "sweep") ? gw_cli_sweep_run(&bulk_cmd, opts, npos, bulk_one, outputs)
                                   : bulk_one(opts, npos, pos);
}

/* ------------------------------------------------------------------ dispatch */

typedef struct analyze_sub {
  const char *name;
  int (*run)(int argc, char **argv);
  const char *summary;
  int ranks; /* runs its frames across MPI ranks (gw_cli_frames_run) */
} analyze_sub;

static const analyze_sub subs[] = {
    {"profile", profile_main, "layer packing fractions phi(z) from exact cap volumes", 1},
    {"bulk", bulk_main, "Z, top, central-zone phi, phi*Z; ensemble means by shake", 1},
    {"front", gw_cmd_analyze_front_main, "consolidation-front height, width, errors and speed", 0},
    {"fit", gw_cmd_analyze_fit_main, "Knight inverse-log law and stretched exponential fits", 0},
    {"model", gw_cmd_analyze_model_main, "the consolidation-wave model against a simulation", 0},
    {"voronoi", gw_cmd_analyze_voronoi_main, "Voronoi cells: volume, local phi, faces, surface", 1},
    {"order", gw_cmd_analyze_order_main, "q_l, w_l, averaged and Minkowski q_l, classes, fronts",
     1},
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
    gw_cli_say("analyze", "missing subcommand; see 'granwave analyze --help'");
    return GW_EXIT_USAGE;
  }
  if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
    analyze_usage(stdout);
    return GW_EXIT_OK;
  }
  for (int k = 0; k < NSUBS; k++) {
    if (!strcmp(argv[1], subs[k].name) && subs[k].ranks) {
      gw_ranks_init(NULL, NULL); /* under mpirun or srun: the frames spread over the ranks */
      int rc = gw_cli_frames_finish(subs[k].run(argc - 1, argv + 1));
      gw_ranks_end();
      return rc;
    }
    if (!strcmp(argv[1], subs[k].name)) {
      return subs[k].run(argc - 1, argv + 1);
    }
  }
  char valid[256] = "";
  for (int k = 0, m = 0; k < NSUBS && m < (int)sizeof valid; k++) {
    m += snprintf(valid + m, sizeof valid - (size_t)m, " %s", subs[k].name);
  }
  gw_cli_say("analyze", "unknown subcommand '%s' (valid:%s); see 'granwave analyze --help'",
             argv[1], valid);
  return GW_EXIT_USAGE;
}
