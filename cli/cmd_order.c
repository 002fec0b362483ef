/* cli/cmd_order.c -- granwave analyze order.
 *
 * Streams the selected frames of a trajectory one at a time and writes the requested
 * per-sphere fields, and on request the same fields as extra columns of an extended XYZ
 * copy (for OVITO, ASE and the renderer), per-layer order (areal density, in-plane psi_4
 * and psi_6, solid and class fractions) in slabs or layers cut at the minima of the centre
 * profile, and a per-frame summary with the frame-global Q_l, the crystalline front and the
 * ordered front (in JSON with their speeds).
 * Only what the fields need is computed: no triangulation unless a field or the neighbour
 * mode uses Voronoi cells.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "gw_analyze.h"
#include "order_cli.h"

int gw_cmd_analyze_order_main(int argc, char **argv);

static const gw_cmd_info order_cmd = {
    "analyze order", "[options] --in FILE --fields q4,q6,w6,q6bar,q6w,class -o order.csv",
    "Bond-orientational order of every sphere of every selected frame: Steinhardt q_l and\n"
    "normalised w_l, Lechner-Dellago averages, Voronoi-facet-weighted (Minkowski) q'_l,\n"
    "ten Wolde solid bonds and fcc / hcp / bcc / ico classes; layer by layer the areal\n"
    "density, in-plane psi_4 / psi_6 and those fractions, and the ordered front.",
    "Fields (l from 2 to 12): q<l>, w<l> (normalised), q<l>bar, w<l>bar (Lechner-Dellago),\n"
    "q<l>w, w<l>w (Minkowski: Voronoi-weighted whatever --neighbors says), solid (0/1),\n"
    "bonds (solid-bond count), class (disordered, fcc, hcp, bcc, ico; an integer 0-4 in\n"
    "--xyz-out), phi (local packing fraction), surface (cell touches the top cut),\n"
    "psi6, psi4 (|psi_n(i)| = |mean of exp(i n theta_ij)| over the spheres j of the same\n"
    "layer within --psi-cutoff laterally, theta_ij the bond's angle in the x-y plane; 0\n"
    "without such neighbours).\n"
    "order.csv has one row per (frame, sphere): frame,shake,realization,index,id,z,FIELDS.\n"
    "Layers: --layer-cut D (or --dz D) cuts slabs [k D, (k+1) D) from the base;\n"
    "--layer-cut auto cuts at the minima of the centre-height profile (bins of 0.05\n"
    "smoothed over 0.1; a minimum counts when it is below half the lower of its two\n"
    "peaks; the base layer starts at 0.5; stretches over 1.2 thick are split evenly).\n"
    "--layers writes per (frame, layer): z_lo,z_hi,count, class fractions, crystalline\n"
    "(fcc+hcp+bcc), z (slab middle, or the mean centre height of an automatic layer),\n"
    "areal_density (centres per unit area) and areal_rel (over 2/sqrt(3), close\n"
    "packing), solid (solid-like fraction), psi_count (spheres with in-layer\n"
    "neighbours), psi6_local / psi4_local (mean |psi_n(i)|) and psi6_global /\n"
    "psi4_global (|mean psi_n(i)|).\n"
    "--summary per frame: the global Q_l and W_l of the q/w fields, class fractions, the\n"
    "crystalline front (a smooth step fitted to the fcc+hcp+bcc fraction of the layers)\n"
    "with its uncertainty, the layer count and mean spacing, and the ordered front: the\n"
    "top of the run of layers from the base whose --front-by fraction exceeds\n"
    "--front-level, interpolated between layer heights; its error combines the layer\n"
    "resolution (gap / sqrt 12) with a binomial bootstrap of the layer fractions.\n"
    "--json also gives both fronts their speeds (per realization, a weighted linear fit\n"
    "of the heights over shakes t +- --speed-window).\n"
    "Surface spheres are left out of layers, summary and fronts when cells are computed.\n"
    "--threads T runs T frames at once (one frame selected: its cells on T threads); under\n"
    "mpirun the frames also spread over the ranks (docs/MPI.md), the same bytes."};

/* the field list and what it needs */
static int plan_fields(const gw_cmd_info *cmd, const char *list, gw_order_plan *p)
{
  return gw_order_plan_add(p, list) == GW_OK ? -1
                                             : gw_cli_usage_error(cmd, "%s", gw_error_message());
}

typedef struct order_ctx {
  gw_order_plan plan;
  FILE *table, *xyz, *layers, *summary;
  gw_frame *copy; /* the frame with the field columns added, for --xyz-out */
  cJSON *frames;  /* per-frame JSON summaries, NULL without --json */
} order_ctx;

/* one row per sphere */
static void write_rows(const order_ctx *c, const gw_frame *f, long index, const gw_order_frame *o)
{
  for (size_t i = 0; i < f->n; i++) {
    gw_cli_frame_cells(c->table, f, index);
    gw_csv_int(c->table, (long long)i, 0);
    gw_csv_int(c->table, f->id[i], 0);
    gw_csv_num(c->table, f->pos[3 * i + 2], 0);
    for (int k = 0; k < c->plan.nf; k++) {
      const gw_order_field *fd = &c->plan.f[k];
      double x = gw_order_field_value(fd, o, i);
      if (fd->kind == GW_OF_CLASS)
        gw_csv_str(c->table, gw_class_name((gw_class)o->cls[i]), 0);
      else if (fd->kind == GW_OF_SOLID || fd->kind == GW_OF_BONDS || fd->kind == GW_OF_SURF)
        gw_csv_int(c->table, (long long)x, 0);
      else
        gw_csv_num(c->table, x, 0);
    }
    fputc('\n', c->table);
  }
}

/* the frame with the fields as extra columns, as extended XYZ */
static gw_status write_xyz(const order_ctx *c, const gw_frame *src, const gw_order_frame *o)
{
  gw_status st = gw_frame_copy(c->copy, src);
  if (st == GW_OK)
    st = gw_order_frame_columns(&c->plan, o, c->copy);
  return st == GW_OK ? gw_xyz_write(c->xyz, c->copy) : st;
}

/* one --layers row: bounds, count, class fractions, then the layer-resolved order */
static void layer_row(FILE *fp, const gw_frame *f, long index, size_t k, const gw_layer_stats *s)
{
  gw_cli_frame_cells(fp, f, index);
  gw_csv_int(fp, (long long)k, 0);
  gw_csv_num(fp, s->z_lo, 0);
  gw_csv_num(fp, s->z_hi, 0);
  gw_csv_int(fp, s->count, 0);
  for (int cl = 0; cl < GW_NCLASS; cl++)
    gw_csv_num(fp, s->frac[cl], 0);
  gw_csv_num(fp, s->frac[GW_CLASS_FCC] + s->frac[GW_CLASS_HCP] + s->frac[GW_CLASS_BCC], 0);
  double more[4] = {s->z, s->areal, s->areal_rel, s->solid};
  for (int a = 0; a < 4; a++)
    gw_csv_num(fp, more[a], 0);
  gw_csv_int(fp, s->psi_count, 0);
  double psi[4] = {s->psi6_local, s->psi6_global, s->psi4_local, s->psi4_global};
  for (int a = 0; a < 4; a++)
    gw_csv_num(fp, psi[a], 0);
  fputc('\n', fp);
}

/* the per-layer rows, and the crystalline front the layers give */
static gw_status write_layers_front(const order_ctx *c, const gw_frame *f, long index,
                                    const gw_order_frame *o, gw_crystal_front *cf)
{
  const gw_layer_order *lo = o->lay;
  double surface = 0.0;
  for (size_t k = 0; c->layers && k < lo->nlayer; k++)
    layer_row(c->layers, f, index, k, &lo->stats[k]);
  for (size_t i = 0; i < f->n; i++)
    surface = fmax(surface, f->pos[3 * i + 2]);
  return c->summary || c->frames ? gw_crystal_front_layers(lo, surface, cf) : GW_OK;
}

/* What a frame's summary holds: global Q_l and W_l, class fractions (surface cells left
 * out), and the layers with their ordered front. */
typedef struct frame_summary {
  gw_order_summary g;
  const gw_layer_order *lay;
} frame_summary;

static gw_status summarise(const order_ctx *c, const gw_frame *f, const gw_order_frame *o,
                           frame_summary *s)
{
  s->lay = o->lay;
  return gw_order_frame_summary(&c->plan, f, o, &s->g);
}

/* one summary row: global Q_l / W_l, class fractions, the front */
static void write_summary(const order_ctx *c, const gw_frame *f, long index, const frame_summary *s,
                          const gw_crystal_front *cf)
{
  FILE *fp = c->summary;
  gw_cli_frame_cells(fp, f, index);
  gw_csv_int(fp, (long long)s->g.n, 0);
  for (int l = GW_LMIN; l <= GW_LMAX; l++) {
    if (c->plan.lmode & (1u << l)) {
      gw_csv_num(fp, s->g.Q[l], 0);
      gw_csv_num(fp, s->g.W[l], 0);
    }
  }
  for (int cl = 0; cl < GW_NCLASS; cl++)
    gw_csv_num(fp, s->g.frac[cl], 0);
  double fr[6] = {cf->h, cf->h_err, cf->w, cf->w_err, cf->h_mid, cf->fit_ok};
  for (int k = 0; k < 6; k++)
    gw_csv_num(fp, fr[k], 0);
  gw_csv_str(fp, cf->why, 0);
  gw_csv_int(fp, (long long)s->lay->nlayer, 0);
  gw_csv_num(fp, s->lay->spacing, 0);
  gw_csv_num(fp, s->lay->front.h, 0);
  gw_csv_num(fp, s->lay->front.h_err, 0);
  gw_csv_int(fp, s->lay->front.nordered, 0);
  gw_csv_str(fp, s->lay->front.why, 0);
  // where the frame lies on the schedule, so the front can be plotted against A per ramp
  gw_csv_num(fp, (f->meta.set & GW_META_A) ? f->meta.amplitude : NAN, 0);
  gw_csv_str(fp, f->meta.branch, 0);
  gw_csv_str(fp, f->meta.ramp, 0);
  fputc('\n', fp);
}

/* the same summary as a JSON object in the per-frame array */
static void summary_json(const order_ctx *c, const gw_frame *f, long index, const frame_summary *s,
                         const gw_crystal_front *cf)
{
  cJSON *o = gw_cli_frame_json(c->frames, f, index);
  cJSON_AddNumberToObject(o, "counted", (double)s->g.n);
  cJSON *q = cJSON_AddObjectToObject(o, "global");
  for (int l = GW_LMIN; l <= GW_LMAX; l++) {
    if (c->plan.lmode & (1u << l)) {
      char key[8];
      snprintf(key, sizeof key, "Q%d", l);
      gw_cli_json_num(q, key, s->g.Q[l]);
      snprintf(key, sizeof key, "W%d", l);
      gw_cli_json_num(q, key, s->g.W[l]);
    }
  }
  cJSON *cl = cJSON_AddObjectToObject(o, "class_fractions");
  for (int k = 0; k < GW_NCLASS; k++)
    gw_cli_json_num(cl, gw_class_name((gw_class)k), s->g.frac[k]);
  cJSON *fr = cJSON_AddObjectToObject(o, "crystalline_front");
  gw_cli_json_num(fr, "h", cf->h);
  gw_cli_json_num(fr, "h_err", cf->h_err);
  gw_cli_json_num(fr, "w", cf->w);
  gw_cli_json_num(fr, "w_err", cf->w_err);
  gw_cli_json_num(fr, "h_mid", cf->h_mid);
  cJSON_AddBoolToObject(fr, "fit_ok", cf->fit_ok);
  cJSON_AddStringToObject(fr, "why", cf->why);
  // the model-free ordered front beside the fit, on the same layers
  gw_cli_json_num(fr, "ordered_h", s->lay->front.h);
  gw_cli_json_num(fr, "ordered_h_err", s->lay->front.h_err);
  cJSON_AddNumberToObject(fr, "ordered_layers", s->lay->front.nordered);
  cJSON_AddStringToObject(fr, "ordered_why", s->lay->front.why);
  cJSON_AddNumberToObject(o, "layers", (double)s->lay->nlayer);
  gw_cli_json_num(o, "layer_spacing", s->lay->spacing);
}

static gw_status order_visit(const gw_frame *f, long index, void *ctx)
{
  order_ctx *c = ctx;
  gw_order_frame o;
  gw_status st = gw_order_frame_compute(&c->plan, f, &o);
  gw_crystal_front cf = {.h = NAN, .h_err = NAN, .w = NAN, .w_err = NAN, .h_mid = NAN};
  int summaries = c->summary || c->frames;
  if (st == GW_OK && c->table)
    write_rows(c, f, index, &o);
  if (st == GW_OK && (c->layers || summaries))
    st = write_layers_front(c, f, index, &o, &cf);
  frame_summary s;
  if (st == GW_OK && summaries && (st = summarise(c, f, &o, &s)) == GW_OK) {
    if (c->summary)
      write_summary(c, f, index, &s, &cf);
    if (c->frames)
      summary_json(c, f, index, &s, &cf);
  }
  if (st == GW_OK && c->xyz)
    st = write_xyz(c, f, &o);
  gw_order_frame_release(&o);
  return st;
}

/* a frame on a thread of its own: its rows of each output, and its JSON summary */
static gw_status order_compute(void *ctx, const gw_frame *f, long index, const gw_cli_work *w)
{
  const order_ctx *shared = ctx;
  order_ctx c = *shared;
  c.plan.vp.threads = w->threads;
  c.table = w->out[0];
  c.xyz = w->out[1];
  c.layers = w->out[2];
  c.summary = w->out[3];
  c.copy = w->scratch;
  c.frames = shared->frames ? cJSON_CreateArray() : NULL;
  gw_status st = shared->frames && !c.frames ? gw_error(GW_ERR_NOMEM, "out of memory for JSON")
                                             : order_visit(f, index, &c);
  if (st == GW_OK && c.frames)
    st = gw_cli_json_to_aux(w->aux, cJSON_GetArrayItem(c.frames, 0));
  cJSON_Delete(c.frames);
  return st;
}

static gw_status order_commit(void *ctx, long index, const char *aux, size_t n)
{
  const order_ctx *c = ctx;
  (void)index;
  return c->frames ? gw_cli_json_from_aux(c->frames, aux, n) : GW_OK;
}

/* each thread's copy of a frame for --xyz-out */
static gw_status order_scratch(void *ctx, void **scratch)
{
  const order_ctx *c = ctx;
  *scratch = c->xyz ? gw_frame_alloc() : NULL;
  return c->xyz && !*scratch ? gw_error(GW_ERR_NOMEM, "out of memory for a frame") : GW_OK;
}

static void order_scratch_free(void *scratch)
{
  gw_frame_free(scratch);
}

/* A number of a JSON object (NaN when absent or null). */
static double json_num(const cJSON *o, const char *key)
{
  const cJSON *x = cJSON_GetObjectItemCaseSensitive(o, key);
  return cJSON_IsNumber(x) ? x->valuedouble : NAN;
}

/* Key names of one front in the per-frame "crystalline_front" objects. */
typedef struct front_keys {
  const char *h, *err, *speed, *speed_err;
} front_keys;

/* A front's speed in every per-frame JSON summary where the front was found (key k->h):
 * for each realization a linear fit of the heights over shakes t +- window
 * (gw_front_speeds, weighted by the heights' errors), null where fewer than 3 fronts are
 * in the window. */
static gw_status front_speeds_json(cJSON *frames, double window, const front_keys *key)
{
  size_t n = (size_t)cJSON_GetArraySize(frames), m = n ? n : 1;
  double *t = malloc(5 * m * sizeof *t), *h = t + m, *e = h + m, *v = e + m, *ve = v + m;
  long long *real = malloc(m * sizeof *real);
  gw_status st = t && real ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory for front speeds");
  for (size_t k = 0; st == GW_OK && k < n; k++) {
    cJSON *o = cJSON_GetArrayItem(frames, (int)k);
    cJSON *cf = cJSON_GetObjectItemCaseSensitive(o, "crystalline_front");
    real[k] = (long long)json_num(o, "realization");
    t[k] = json_num(o, "shake");
    h[k] = json_num(cf, key->h);
    e[k] = json_num(cf, key->err);
  }
  if (st == GW_OK && (st = gw_front_speeds(n, real, t, h, e, window, v, ve)) == GW_OK) {
    for (size_t k = 0; k < n; k++) {
      cJSON *cf =
          cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(frames, (int)k), "crystalline_front");
      if (isfinite(h[k])) {
        gw_cli_json_num(cf, key->speed, v[k]);
        gw_cli_json_num(cf, key->speed_err, ve[k]);
      }
    }
  }
  free(t);
  free(real);
  return st;
}

/* header cells of a list of names, the first starting the line */
static void header_cells(FILE *fp, int n, const char *const *names, int first)
{
  for (int k = 0; k < n; k++)
    gw_csv_str(fp, names[k], first && k == 0);
}

/* the header rows of the order outputs */
static void order_headers(const order_ctx *c)
{
  const char *lead[] = {"frame", "shake", "realization"};
  if (c->table) {
    const char *more[] = {"index", "id", "z"};
    header_cells(c->table, 3, lead, 1);
    header_cells(c->table, 3, more, 0);
    for (int k = 0; k < c->plan.nf; k++)
      gw_csv_str(c->table, c->plan.f[k].name, 0);
    fputc('\n', c->table);
  }
  if (c->layers) {
    const char *h[] = {"frame",
                       "shake",
                       "realization",
                       "layer",
                       "z_lo",
                       "z_hi",
                       "count",
                       gw_class_label(0),
                       gw_class_label(1),
                       gw_class_label(2),
                       gw_class_label(3),
                       gw_class_label(4),
                       "crystalline",
                       "z",
                       "areal_density",
                       "areal_rel",
                       "solid",
                       "psi_count",
                       "psi6_local",
                       "psi6_global",
                       "psi4_local",
                       "psi4_global"};
    gw_csv_header(c->layers, 22, h);
  }
  if (c->summary) {
    header_cells(c->summary, 3, lead, 1);
    gw_csv_str(c->summary, "n", 0);
    for (int l = GW_LMIN; l <= GW_LMAX; l++) {
      if (!(c->plan.lmode & (1u << l)))
        continue;
      char q[8], w[8];
      snprintf(q, sizeof q, "Q%d", l);
      snprintf(w, sizeof w, "W%d", l);
      gw_csv_str(c->summary, q, 0);
      gw_csv_str(c->summary, w, 0);
    }
    const char *rest[] = {gw_class_label(0),
                          gw_class_label(1),
                          gw_class_label(2),
                          gw_class_label(3),
                          gw_class_label(4),
                          "front_h",
                          "front_h_err",
                          "front_w",
                          "front_w_err",
                          "front_h_mid",
                          "front_fit_ok",
                          "front_why",
                          "layers",
                          "layer_spacing",
                          "ordered_h",
                          "ordered_h_err",
                          "ordered_layers",
                          "ordered_why",
                          "A",
                          "branch",
                          "ramp"};
    header_cells(c->summary, 21, rest, 0);
    fputc('\n', c->summary);
  }
}

/* the order parameters as JSON in o */
static void order_json(cJSON *o, const gw_order_plan *p, const char *fields)
{
  char mode[64];
  cJSON_AddStringToObject(o, "neighbors", gw_bond_mode_name(&p->bp, mode, sizeof mode));
  cJSON_AddStringToObject(o, "fields", fields);
  cJSON *sp = cJSON_AddObjectToObject(o, "solid_bonds");
  gw_cli_json_num(sp, "threshold", p->sp.d_c);
  cJSON_AddNumberToObject(sp, "min_bonds", p->sp.xi_c);
  const gw_layer_order_params *lp = &p->lop;
  if (lp->cut.dz > 0.0)
    gw_cli_json_num(o, "layer_cut", lp->cut.dz);
  else
    cJSON_AddStringToObject(o, "layer_cut", "auto");
  gw_cli_json_num(o, "psi_cutoff", lp->cutoff);
  cJSON_AddStringToObject(o, "front_by", lp->by == GW_FRONT_SOLID ? "solid" : "crystal");
  gw_cli_json_num(o, "front_level", lp->level);
  cJSON_AddBoolToObject(o, "cells_computed", p->need_vor);
  gw_cli_voronoi_json(o, &p->vp);
}

/* the ordered front's options (the layers and psi cutoff are gw_cli_order_opts') */
static int front_opts(const gw_cmd_info *cmd, gw_opt *opts, gw_layer_order_params *lp)
{
  int rc = gw_cli_double(cmd, opts, "front-level", &lp->level);
  if (rc >= 0)
    return rc;
  if (!(lp->level > 0.0 && lp->level < 1.0))
    return gw_cli_usage_error(cmd, "--front-level must be between 0 and 1, got %g", lp->level);
  const char *by = gw_cli_str(opts, "front-by");
  if (!strcmp(by, "solid"))
    lp->by = GW_FRONT_SOLID;
  else if (strcmp(by, "crystal"))
    return gw_cli_usage_error(cmd, "--front-by needs crystal or solid, got \"%s\"", by);
  return -1;
}

int gw_cmd_analyze_order_main(int argc, char **argv)
{
  gw_opt opts[] = {
      {"in", 'i', "FILE", NULL, "input trajectory, '-' for stdin (or give it as an argument)",
       NULL},
      {"out", 'o', "FILE", NULL, "per-sphere order CSV ('-' for stdout)", NULL},
      {"fields", 'f', "LIST", "q4,q6", "comma list of fields (see below)", NULL},
      {"xyz-out", 0, "FILE", NULL, "extended XYZ copy with the fields as columns", NULL},
      {"layers", 0, "FILE", NULL, "per-layer CSV: density, psi4/psi6, solid and class fractions",
       NULL},
      {"summary", 0, "FILE", NULL, "per-frame global Q_l, classes and fronts CSV", NULL},
      {"json", 0, "FILE", NULL, "JSON summary: parameters, the --summary values, front speeds",
       NULL},
      GW_CLI_ORDER_FIELD_OPTS,
      {"front-by", 0, "WHAT", "crystal", "ordered front: crystal (fcc+hcp) or solid fraction",
       NULL},
      {"front-level", 0, "F", "0.5", "ordered front: a layer is ordered above fraction F", NULL},
      {"speed-window", 0, "T", "50", "--json front speed: linear fit over shakes t +- T", NULL},
      GW_CLI_READ_OPTS,
      GW_CLI_SELECT_OPTS,
      {"quiet", 'q', NULL, NULL, "no progress or summary line", NULL},
      {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&order_cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0)
    return rc;
  order_ctx c;
  memset(&c, 0, sizeof c);
  const char *paths[4] = {gw_cli_str(opts, "out"), gw_cli_str(opts, "xyz-out"),
                          gw_cli_str(opts, "layers"), gw_cli_str(opts, "summary")};
  const char *json = gw_cli_str(opts, "json");
  if (!paths[0] && !paths[1] && !paths[2] && !paths[3] && !json)
    return gw_cli_usage_error(&order_cmd, "missing -o order.csv (or --xyz-out, --layers, "
                                          "--summary, --json)");
  for (int a = 0; a < 4; a++)
    for (int b = a + 1; b < 4; b++)
      if (paths[a] && paths[b] && !strcmp(paths[a], paths[b]))
        return gw_cli_usage_error(&order_cmd, "two outputs share the name %s", paths[a]);
  double window = 0;
  if ((rc = gw_cli_positive(&order_cmd, opts, "speed-window", &window)) >= 0 ||
      (rc = gw_cli_order_opts(&order_cmd, opts, &c.plan)) >= 0 ||
      (rc = front_opts(&order_cmd, opts, &c.plan.lop)) >= 0 ||
      (rc = plan_fields(&order_cmd, gw_cli_str(opts, "fields"), &c.plan)) >= 0)
    return rc;
  gw_order_plan_finish(&c.plan, paths[2] || paths[3] || json);
  gw_cli_source src;
  if ((rc = gw_cli_source_open(&order_cmd, opts, npos, pos, &src)) >= 0)
    return rc;
  gw_afile af[4];
  memset(af, 0, sizeof af);
  gw_status st = GW_OK;
  for (int k = 0; st == GW_OK && k < 4; k++)
    st = gw_cli_open_opt(gw_cli_out_path(paths[k]), &af[k]);
  c.table = af[0].fp;
  c.xyz = af[1].fp;
  c.layers = af[2].fp;
  c.summary = af[3].fp;
  c.frames = json ? cJSON_CreateArray() : NULL;
  long nframes = 0;
  double t0 = gw_clock();
  if (st == GW_OK)
    order_headers(&c);
  gw_cli_frames job = {.label = "granwave analyze order",
                       .nout = 4,
                       .out = {c.table, c.xyz, c.layers, c.summary},
                       .threads = c.plan.vp.threads,
                       .ctx = &c,
                       .compute = order_compute,
                       .commit = order_commit,
                       .scratch_new = order_scratch,
                       .scratch_free = order_scratch_free};
  st = gw_cli_frames_run(&src, &job, st, &nframes);
  st = gw_cli_close_all(st, 4, af);
  if (json) {
    cJSON *sum = gw_cli_summary_begin("analyze order", &src, nframes);
    order_json(sum, &c.plan, gw_cli_str(opts, "fields"));
    cJSON_AddNumberToObject(sum, "speed_window", window);
    const front_keys fit = {"h", "h_err", "speed", "speed_err"};
    const front_keys ordered = {"ordered_h", "ordered_h_err", "ordered_speed", "ordered_speed_err"};
    if (st == GW_OK)
      st = front_speeds_json(c.frames, window, &fit);
    if (st == GW_OK)
      st = front_speeds_json(c.frames, window, &ordered);
    cJSON_AddItemToObject(sum, "per_frame", c.frames);
    if (st == GW_OK)
      st = gw_cli_summary_finish(opts, sum);
    else
      cJSON_Delete(sum);
  }
  free(src.idx);
  if (st != GW_OK)
    return gw_cli_runtime_fail(&order_cmd);
  static const char *const written[] = {"out", "xyz-out", "layers", "summary", "json", NULL};
  gw_cli_wrote_outputs(&order_cmd, opts, written, t0, "%ld frame%s", nframes,
                       nframes == 1 ? "" : "s");
  return GW_EXIT_OK;
}
