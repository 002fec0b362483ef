/* cli/order_cli.c -- the pieces granwave analyze voronoi and analyze order share: row and
 * JSON frame keys, the Voronoi options, optional atomic outputs. */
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
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "frame", (double)index);
  cJSON_AddNumberToObject(o, "shake", (double)gw_cli_frame_time(f, index));
  cJSON_AddNumberToObject(o, "realization", (double)gw_cli_frame_realization(f));
  cJSON_AddNumberToObject(o, "n", (double)f->n);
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
      gw_cli_long(cmd, opts, "threads", 0, 1024, &threads) >= 0)
    return GW_EXIT_USAGE;
  par->threads = (int)threads;
  if (!(par->halo > 0.0) || !(par->top_margin > 0.0) || !(par->face_threshold >= 0.0))
    return gw_cli_usage_error(cmd, "--halo and --top-margin must be positive, "
                                   "--face-threshold >= 0");
  return -1;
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
