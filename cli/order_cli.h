/* cli/order_cli.h -- what granwave analyze voronoi (cmd_voronoi.c), analyze order
 * (cmd_order.c) and render (cmd_render.c, for colour fields a frame lacks) share;
 * cli/order_cli.c. */
#ifndef GW_ORDER_CLI_H
#define GW_ORDER_CLI_H

#include <stdio.h>

#include <cjson/cJSON.h>

#include "cli.h"
#include "gw_order.h"

/* The Voronoi options of both commands. */
/* clang-format off */
#define GW_CLI_VORONOI_OPTS                                                                       \
  {"halo", 0, "W", "2", "starting image-layer width (widened as the cells need)", NULL},   \
  {"top-margin", 0, "D", "0.5", "top cut plane this far above the highest centre", NULL},  \
  {"face-threshold", 0, "F", "1e-8", "faces below F x cell surface are no neighbours", NULL}, \
  GW_CLI_THREADS_OPT("cells: slabs of a large bed")
/* clang-format on */

/* The options that shape the per-sphere order fields, with analyze order's defaults. */
/* clang-format off */
#define GW_CLI_ORDER_FIELD_OPTS                                                                    \
  {"neighbors", 'n', "MODE", "12nn", "12nn, cutoff:R, voronoi, voronoi-weighted", NULL},           \
  {"layer-cut", 0, "auto|D", "1", "layers: slabs D thick, or cut at the profile's minima", NULL},  \
  {"dz", 0, "D", NULL, "the same as --layer-cut D", NULL},                                         \
  {"psi-cutoff", 0, "R", "1.4", "psi_n: same-layer neighbours within R laterally", NULL},          \
  {"solid-threshold", 0, "D", "0.7", "a bond is solid when d6 exceeds D", NULL},                   \
  {"solid-bonds", 0, "K", "7", "a sphere is solid-like with >= K solid bonds", NULL},              \
  GW_CLI_VORONOI_OPTS
/* clang-format on */

/* The GW_CLI_ORDER_FIELD_OPTS into p (bonds, solid bonds, layers and psi cutoff, cells;
 * fields are added after); -1 when they are good, else the exit status. */
int gw_cli_order_opts(const gw_cmd_info *cmd, gw_opt *opts, gw_order_plan *p);

/* The three leading cells of every row: frame index, shake (or index), realization. */
void gw_cli_frame_cells(FILE *fp, const gw_frame *f, long index);

/* A per-frame JSON object with the frame's index, shake and realization, added to frames. */
cJSON *gw_cli_frame_json(cJSON *frames, const gw_frame *f, long index);

/* The same from the frame's keys (what a frame computed on another thread or rank sends). */
cJSON *gw_cli_frame_json_at(cJSON *frames, long index, long long shake, long long realization,
                            size_t n);

/* The Voronoi parameters as a JSON object in o. */
void gw_cli_voronoi_json(cJSON *o, const gw_voronoi_params *par);

/* The Voronoi options into par; -1 when they are good, else the exit status. */
int gw_cli_voronoi_opts(const gw_cmd_info *cmd, gw_opt *opts, gw_voronoi_params *par);

/* Open an optional output (path NULL: none). */
gw_status gw_cli_open_opt(const char *path, gw_afile *af);

/* Commit the n outputs that are open when st is GW_OK, else abort them all; the status. */
gw_status gw_cli_close_all(gw_status st, int n, gw_afile *af);

#endif
