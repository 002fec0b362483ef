/* cli/cmd_voronoi.c -- granwave analyze voronoi: streams the selected frames of a
 * trajectory one at a time and writes the cell of every sphere and, on request, per-layer
 * means of the local packing fraction over the cells that do not touch the top cut. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "gw_analyze.h"
#include "order_cli.h"

int gw_cmd_analyze_voronoi_main(int argc, char **argv);

static const gw_cmd_info voronoi_cmd = {
    "analyze voronoi", "[options] --in FILE -o cells.csv",
    "Voronoi cells of every selected frame (CGAL Delaunay dual): periodic in x and y,\n"
    "the base z = 0 a cell face, the top cut by a plane --top-margin above the highest\n"
    "centre; cells touching that plane are flagged as surface.",
    "cells.csv, one row per (frame, sphere):\n"
    "  frame,shake,realization,index,id,x,y,z,volume,area,phi_local,faces,surface\n"
    "(faces counts neighbour faces at or above --face-threshold; x, y wrapped into the box).\n"
    "Real columns have --digits significant digits (default 14: the cells are inexact\n"
    "constructions, a few 1e-15 relative); --digits exact (= 17) writes the shortest text\n"
    "that reads back to the same double (slower: up to 3 printf and a strtod per number).\n"
    "--layers writes one row per (frame, layer) of centre height [k dz, (k+1) dz):\n"
    "  frame,shake,realization,layer,z_lo,z_hi,count,phi_local\n"
    "with the mean local packing fraction of the non-surface cells in the layer.\n"
    "--threads T runs T frames at once (one frame selected: its cells on T threads); under\n"
    "mpirun the frames also spread over the ranks (docs/MPI.md), the same bytes."};

/* the cells agree with exact lattice cells and voro++ to a few 1e-15 relative
 * (tests/test_voronoi.c): 14 significant digits are signal, the 15th-17th are not */
#define VORONOI_DIGITS "14"

typedef struct voronoi_ctx {
  gw_voronoi_params par;
  double dz;
  int digits; /* significant digits of real cells; GW_CSV_EXACT for round-trip text */
  FILE *cells, *layers;
  cJSON *frames; /* per-frame JSON summaries */
} voronoi_ctx;

/* the frame's totals for the JSON summary: cell volumes against the cut box, mean local
 * phi of the non-surface cells */
static void voronoi_frame_json(const voronoi_ctx *c, const gw_frame *f, long index,
                               const gw_voronoi *v)
{
  cJSON *o = gw_cli_frame_json(c->frames, f, index);
  double vol = 0.0, phi = 0.0;
  long surface = 0;
  for (size_t i = 0; i < v->n; i++) {
    vol += v->volume[i];
    surface += v->surface[i];
    phi += v->surface[i] ? 0.0 : v->phi[i];
  }
  gw_cli_json_num(o, "cells_volume", vol);
  gw_cli_json_num(o, "cut_box_volume", v->lx * v->ly * v->ztop);
  gw_cli_json_num(o, "ztop", v->ztop);
  cJSON_AddNumberToObject(o, "surface_cells", (double)surface);
  gw_cli_json_num(o, "phi_local_mean",
                  (long)v->n > surface ? phi / (double)((long)v->n - surface) : NAN);
  cJSON *h = cJSON_AddArrayToObject(o, "halo_side_base_top");
  for (int k = 0; k < 3; k++)
    cJSON_AddItemToArray(h, cJSON_CreateNumber(v->halo[k]));
}

/* per-layer means of local phi over non-surface cells */
static gw_status voronoi_layers(const voronoi_ctx *c, const gw_frame *f, long index,
                                const gw_voronoi *v)
{
  size_t nl = (size_t)floor(v->ztop / c->dz) + 1;
  double *sum = calloc(nl, sizeof *sum);
  long *cnt = calloc(nl, sizeof *cnt);
  if (!sum || !cnt) {
    free(sum);
    free(cnt);
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu layers", nl);
  }
  for (size_t i = 0; i < v->n; i++) {
    size_t k = (size_t)floor(v->pos[3 * i + 2] / c->dz);
    if (!v->surface[i] && k < nl) {
      sum[k] += v->phi[i];
      cnt[k]++;
    }
  }
  for (size_t k = 0; k < nl; k++) {
    gw_cli_frame_cells(c->layers, f, index);
    gw_csv_int(c->layers, (long long)k, 0);
    gw_csv_num_digits(c->layers, k * c->dz, c->digits, 0);
    gw_csv_num_digits(c->layers, (k + 1) * c->dz, c->digits, 0);
    gw_csv_int(c->layers, cnt[k], 0);
    gw_csv_num_digits(c->layers, cnt[k] ? sum[k] / cnt[k] : NAN, c->digits, 0);
    fputc('\n', c->layers);
  }
  free(sum);
  free(cnt);
  return GW_OK;
}

/* the cell rows [lo, hi) of a frame */
static void voronoi_cell_rows(FILE *fp, const voronoi_ctx *c, const gw_frame *f, long index,
                              const gw_voronoi *v, size_t lo, size_t hi)
{
  for (size_t i = lo; i < hi; i++) {
    gw_cli_frame_cells(fp, f, index);
    gw_csv_int(fp, (long long)i, 0);
    gw_csv_int(fp, f->id[i], 0);
    for (int k = 0; k < 3; k++)
      gw_csv_num_digits(fp, v->pos[3 * i + k], c->digits, 0);
    gw_csv_num_digits(fp, v->volume[i], c->digits, 0);
    gw_csv_num_digits(fp, v->area[i], c->digits, 0);
    gw_csv_num_digits(fp, v->phi[i], c->digits, 0);
    gw_csv_int(fp, v->nface[i], 0);
    gw_csv_int(fp, v->surface[i], 0);
    fputc('\n', fp);
  }
}

/* chunks of rows formatted on the pool into memory streams, a batch at a time */
typedef struct cell_batch {
  const voronoi_ctx *c;
  const gw_frame *f;
  const gw_voronoi *v;
  long index;
  size_t first, rows; /* the batch's first chunk; rows per chunk */
  char **text;        /* the chunks' text (NULL where a stream failed) */
  size_t *len;
} cell_batch;

static void voronoi_cell_chunk(void *ctx, size_t item, int worker)
{
  (void)worker;
  cell_batch *b = ctx;
  size_t lo = (b->first + item) * b->rows, hi = lo + b->rows < b->f->n ? lo + b->rows : b->f->n;
  b->text[item] = NULL;
  FILE *m = open_memstream(&b->text[item], &b->len[item]);
  if (!m)
    return;
  voronoi_cell_rows(m, b->c, b->f, b->index, b->v, lo, hi);
  if (fclose(m) != 0) {
    free(b->text[item]);
    b->text[item] = NULL;
  }
}

/* the cell rows of a frame: their text is most of the serial time beside the slab
 * threads, so with more than one thread chunks of rows are formatted in parallel and
 * written in order -- the same bytes as one thread writing row by row */
static gw_status voronoi_cells(const voronoi_ctx *c, const gw_frame *f, long index,
                               const gw_voronoi *v)
{
  int threads = c->par.threads > 0 ? c->par.threads : gw_core_count();
  /* a few chunks per thread even out the load; at least 512 rows keep the streams few */
  size_t rows = f->n / (4 * (size_t)threads);
  rows = rows > 8192 ? 8192 : rows < 512 ? 512 : rows;
  size_t nchunk = (f->n + rows - 1) / rows, per = 2 * (size_t)threads;
  if (threads == 1 || nchunk < 2) {
    voronoi_cell_rows(c->cells, c, f, index, v, 0, f->n);
    return GW_OK;
  }
  char *text[per];
  size_t len[per];
  gw_status st = GW_OK;
  for (size_t first = 0; first < nchunk; first += per) {
    size_t nb = nchunk - first < per ? nchunk - first : per;
    cell_batch b = {c, f, v, index, first, rows, text, len};
    gw_pool_run(threads, nb, voronoi_cell_chunk, &b);
    for (size_t k = 0; k < nb; k++) {
      if (!text[k] && st == GW_OK)
        st = gw_error(GW_ERR_NOMEM, "out of memory for the cell rows");
      if (st == GW_OK)
        fwrite(text[k], 1, len[k], c->cells);
      free(text[k]);
    }
  }
  return st;
}

static gw_status voronoi_visit(const gw_frame *f, long index, void *ctx)
{
  voronoi_ctx *c = ctx;
  gw_voronoi *v = NULL;
  gw_status st = gw_voronoi_compute(&c->par, f, &v);
  if (st != GW_OK)
    return st;
  if (c->cells)
    st = voronoi_cells(c, f, index, v);
  if (c->layers && st == GW_OK)
    st = voronoi_layers(c, f, index, v);
  voronoi_frame_json(c, f, index, v);
  gw_voronoi_free(v);
  return st;
}

/* a frame on a thread of its own: its rows, and its JSON summary for commit */
static gw_status voronoi_compute(void *ctx, const gw_frame *f, long index, const gw_cli_work *w)
{
  voronoi_ctx c = *(const voronoi_ctx *)ctx;
  c.par.threads = w->threads;
  c.cells = w->out[0];
  c.layers = w->out[1];
  c.frames = cJSON_CreateArray();
  gw_status st =
      c.frames ? voronoi_visit(f, index, &c) : gw_error(GW_ERR_NOMEM, "out of memory for JSON");
  if (st == GW_OK)
    st = gw_cli_json_to_aux(w->aux, cJSON_GetArrayItem(c.frames, 0));
  cJSON_Delete(c.frames);
  return st;
}

static gw_status voronoi_commit(void *ctx, long index, const char *aux, size_t n)
{
  (void)index;
  return gw_cli_json_from_aux(((voronoi_ctx *)ctx)->frames, aux, n);
}

int gw_cmd_analyze_voronoi_main(int argc, char **argv)
{
  gw_opt opts[] = {{"in", 'i', "FILE", NULL,
                    "input trajectory, '-' for stdin (or give it as an argument)", NULL},
                   {"out", 'o', "FILE", NULL, "per-sphere cells CSV ('-' for stdout)", NULL},
                   {"layers", 0, "FILE", NULL, "per-layer mean local phi CSV", NULL},
                   {"dz", 0, "DZ", "0.5", "layer thickness for --layers", NULL},
                   {"json", 0, "FILE", NULL, "write a JSON summary", NULL},
                   {"digits", 0, "N", VORONOI_DIGITS,
                    "significant digits of the CSV reals, 1-17 or 'exact' (= 17)", NULL},
                   GW_CLI_VORONOI_OPTS,
                   GW_CLI_READ_OPTS,
                   GW_CLI_SELECT_OPTS,
                   {"quiet", 'q', NULL, NULL, "no progress or summary line", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&voronoi_cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0)
    return rc;
  voronoi_ctx c = {.dz = 0.5, .digits = GW_CSV_EXACT};
  const char *out = gw_cli_str(opts, "out"), *layers = gw_cli_str(opts, "layers");
  if (!out && !layers && !gw_cli_str(opts, "json"))
    return gw_cli_usage_error(&voronoi_cmd, "missing -o cells.csv (or --layers, --json)");
  if ((rc = gw_cli_voronoi_opts(&voronoi_cmd, opts, &c.par)) >= 0 ||
      gw_cli_double(&voronoi_cmd, opts, "dz", &c.dz) >= 0)
    return rc >= 0 ? rc : GW_EXIT_USAGE;
  c.par.keep_faces = 0; // the outputs need face counts and flags, not the face lists
  const char *dg = gw_cli_str(opts, "digits");
  long long digits = GW_CSV_EXACT;
  if (strcmp(dg, "exact") != 0 && gw_cli_long(&voronoi_cmd, opts, "digits", 1, 17, &digits) >= 0)
    return GW_EXIT_USAGE;
  c.digits = (int)digits;
  if (!(c.dz > 0.0))
    return gw_cli_usage_error(&voronoi_cmd, "--dz must be positive, got %g", c.dz);
  gw_cli_source src;
  if ((rc = gw_cli_source_open(&voronoi_cmd, opts, npos, pos, &src)) >= 0)
    return rc;
  gw_afile af[2];
  gw_status st = gw_cli_open_opt(gw_cli_out_path(out), &af[0]);
  if (st == GW_OK)
    st = gw_cli_open_opt(gw_cli_out_path(layers), &af[1]);
  else
    memset(&af[1], 0, sizeof af[1]);
  c.cells = af[0].fp;
  c.layers = af[1].fp;
  if (st == GW_OK && c.cells) {
    const char *h[] = {"frame", "shake",  "realization", "index",     "id",    "x",      "y",
                       "z",     "volume", "area",        "phi_local", "faces", "surface"};
    gw_csv_header(c.cells, 13, h);
  }
  if (st == GW_OK && c.layers) {
    const char *h[] = {"frame", "shake", "realization", "layer",
                       "z_lo",  "z_hi",  "count",       "phi_local"};
    gw_csv_header(c.layers, 8, h);
  }
  long nframes = 0;
  double t0 = gw_clock();
  c.frames = cJSON_CreateArray();
  gw_cli_frames job = {.label = "granwave analyze voronoi",
                       .nout = 2,
                       .out = {c.cells, c.layers},
                       .threads = c.par.threads,
                       .ctx = &c,
                       .compute = voronoi_compute,
                       .commit = voronoi_commit};
  st = gw_cli_frames_run(&src, &job, st, &nframes);
  st = gw_cli_close_all(st, 2, af);
  cJSON *sum = gw_cli_summary_begin("analyze voronoi", &src, nframes);
  gw_cli_voronoi_json(sum, &c.par);
  gw_cli_json_num(sum, "dz", c.dz);
  cJSON_AddNumberToObject(sum, "digits", c.digits);
  cJSON_AddItemToObject(sum, "per_frame", c.frames);
  if (st == GW_OK)
    st = gw_cli_summary_finish(opts, sum);
  else
    cJSON_Delete(sum);
  free(src.idx);
  if (st != GW_OK)
    return gw_cli_runtime_fail(&voronoi_cmd);
  static const char *const written[] = {"out", "layers", "json", NULL};
  gw_cli_wrote_outputs(&voronoi_cmd, opts, written, t0, "%ld frame%s", nframes,
                       nframes == 1 ? "" : "s");
  return GW_EXIT_OK;
}
