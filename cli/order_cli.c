/* cli/order_cli.c -- the pieces granwave analyze voronoi, analyze order and render share:
 * row and JSON frame keys, the Voronoi and order-field options, the fields as frame
 * columns, optional atomic outputs. */
#include <string.h>

#include "gw_analyze.h"
#include "order_cli.h"

/* the three leading cells of every row: frame index, shake (or index), realization */
void gw_cli_frame_cells(FILE *fp, const gw_frame *f, long index)
{
  gw_csv_int(fp, index, 1);
  gw_csv_int(fp, gw_cli_frame_time(f, index), 0);
  gw_csv_int(fp, gw_cli_frame_realization(f), 0);
}

/* a per-frame JSON object with the frame's index, shake and realization */
cJSON *gw_cli_frame_json(cJSON *frames, const gw_frame *f, long index)
{
  return gw_cli_frame_json_at(frames, index, gw_cli_frame_time(f, index),
                              gw_cli_frame_realization(f), f->n);
}

cJSON *gw_cli_frame_json_at(cJSON *frames, long index, long long shake, long long realization,
                            size_t n)
{
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "frame", (double)index);
  cJSON_AddNumberToObject(o, "shake", (double)shake);
  cJSON_AddNumberToObject(o, "realization", (double)realization);
  cJSON_AddNumberToObject(o, "n", (double)n);
  cJSON_AddItemToArray(frames, o);
  return o;
}

/* the Voronoi parameters as a JSON object in o */
void gw_cli_voronoi_json(cJSON *o, const gw_voronoi_params *par)
{
  cJSON *v = cJSON_AddObjectToObject(o, "voronoi");
  gw_cli_json_num(v, "halo", par->halo);
  gw_cli_json_num(v, "top_margin", par->top_margin);
  gw_cli_json_num(v, "face_threshold", par->face_threshold);
  cJSON_AddNumberToObject(v, "threads", par->threads);
}

/* Voronoi options (--halo, --top-margin, --face-threshold, --threads) into par */
int gw_cli_voronoi_opts(const gw_cmd_info *cmd, gw_opt *opts, gw_voronoi_params *par)
{
  *par = gw_voronoi_params_default();
  long long threads = par->threads;
  if (gw_cli_double(cmd, opts, "halo", &par->halo) >= 0 ||
      gw_cli_double(cmd, opts, "top-margin", &par->top_margin) >= 0 ||
      gw_cli_double(cmd, opts, "face-threshold", &par->face_threshold) >= 0 ||
      gw_cli_threads(cmd, opts, &threads) >= 0)
    return GW_EXIT_USAGE;
  par->threads = (int)threads;
  if (!(par->halo > 0.0) || !(par->top_margin > 0.0) || !(par->face_threshold >= 0.0))
    return gw_cli_usage_error(cmd, "--halo and --top-margin must be positive, "
                                   "--face-threshold >= 0");
  return -1;
}

/* --layer-cut auto|D or --dz D (slabs of 1 when neither is given) into lp */
static int layer_cut_opts(const gw_cmd_info *cmd, gw_opt *opts, gw_layer_params *lp)
{
  const char *cut = gw_cli_opt(opts, "layer-cut")->value, *dz = gw_cli_str(opts, "dz");
  *lp = gw_layer_params_default();
  lp->dz = 1.0;
  if (cut && dz)
    return gw_cli_usage_error(cmd, "--layer-cut and --dz both give the layers; use one");
  if (cut && !strcmp(cut, "auto")) {
    lp->dz = 0.0;
    return -1;
  }
  if (cut && (gw_parse_double(cut, &lp->dz) != GW_OK || !(lp->dz > 0.0)))
    return gw_cli_usage_error(cmd, "--layer-cut needs auto or a positive thickness, got \"%s\"",
                              cut);
  if (gw_cli_double(cmd, opts, "dz", &lp->dz) >= 0)
    return GW_EXIT_USAGE;
  if (!(lp->dz > 0.0))
    return gw_cli_usage_error(cmd, "--dz must be positive, got %g", lp->dz);
  return -1;
}

/* neighbour mode, solid bonds, layers and psi cutoff, Voronoi options into the plan */
int gw_cli_order_opts(const gw_cmd_info *cmd, gw_opt *opts, gw_order_plan *p)
{
  p->bp = gw_bond_params_default();
  p->sp = gw_solid_params_default();
  if (gw_bond_mode_parse(gw_cli_str(opts, "neighbors"), &p->bp) != GW_OK)
    return gw_cli_usage_error(cmd, "%s", gw_error_message());
  long long xi = p->sp.xi_c;
  if (gw_cli_double(cmd, opts, "solid-threshold", &p->sp.d_c) >= 0 ||
      gw_cli_long(cmd, opts, "solid-bonds", 0, 1000, &xi) >= 0)
    return GW_EXIT_USAGE;
  p->sp.xi_c = (int)xi;
  p->lop = gw_layer_order_params_default();
  int rc = layer_cut_opts(cmd, opts, &p->lop.cut);
  if (rc >= 0 || (rc = gw_cli_positive(cmd, opts, "psi-cutoff", &p->lop.cutoff)) >= 0)
    return rc;
  return gw_cli_voronoi_opts(cmd, opts, &p->vp);
}

/* open an optional output (path NULL: none) */
gw_status gw_cli_open_opt(const char *path, gw_afile *af)
{
  memset(af, 0, sizeof *af);
  return path ? gw_afile_open(path, af) : GW_OK;
}

/* commit outputs that are open when st is OK, else abort them all */
gw_status gw_cli_close_all(gw_status st, int n, gw_afile *af)
{
  for (int k = 0; k < n; k++) {
    if (!af[k].fp)
      continue;
    if (st == GW_OK)
      st = gw_afile_commit(&af[k]);
    else
      gw_afile_abort(&af[k]);
  }
  return st;
}
