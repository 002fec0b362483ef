/* cli/cmd_convert.c -- granwave convert: any supported trajectory in, extended XYZ out. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const gw_cmd_info cmd = {
    "convert", "[options] --in FILE -o OUT.xyz",
    "Convert a LAMMPS text dump or an extended XYZ trajectory to extended XYZ,\n"
    "optionally keeping only selected frames.",
    "LAMMPS input is translated so the lower box corner is the origin (zlo is the base)\n"
    "and scaled to sphere diameters; the original origin and diameter are kept as\n"
    "lammps_origin and lammps_diameter in each frame header.  Selections combine:\n"
    "a frame is kept if any of --frames, --shake or --amplitude picks it.  The output\n"
    "appears under its name only when the whole conversion succeeded."};

/* copy the frames listed in idx (all frames when idx is NULL) from r to fp */
static gw_status copy_frames(gw_reader *r, const long *idx, long nidx, FILE *fp, int quiet,
                             long *written)
{
  gw_frame *f = gw_frame_alloc();
  if (!f) {
    return GW_ERR_NOMEM;
  }
  gw_progress p;
  gw_progress_begin(&p, "convert", idx ? (double)nidx : 0, quiet);
  gw_status st = GW_OK;
  long k = 0;
  *written = 0;
  while (st == GW_OK && (!idx || k < nidx)) {
    long at = gw_reader_index(r);
    int take = !idx || idx[k] == at;
    st = take ? gw_reader_next(r, f) : gw_reader_skip(r, f);
    if (st == GW_OK && take) {
      st = gw_xyz_write(fp, f);
      k++;
      (*written)++;
      gw_progress_update(&p, (double)*written);
    }
  }
  gw_progress_end(&p);
  gw_frame_free(f);
  return st == GW_END ? GW_OK : st;
}

int gw_cmd_convert_main(int argc, char **argv)
{
  gw_opt opts[] = {{"in", 'i', "FILE", NULL, "input trajectory (or give it as an argument)", NULL},
                   {"out", 'o', "FILE", NULL, "output extended XYZ file ('-' for stdout)", NULL},
                   GW_CLI_READ_OPTS,
                   GW_CLI_SELECT_OPTS,
                   {"quiet", 'q', NULL, NULL, "no progress line", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&cmd, opts, argc, argv, &npos, pos);
  gw_read_opts ro;
  gw_select sel;
  if (rc >= 0 || (rc = gw_cli_read_opts(&cmd, opts, &ro)) >= 0) {
    return rc;
  }
  const char *in = gw_cli_str(opts, "in"), *out = gw_cli_str(opts, "out");
  if ((in && npos > 0) || (!in && npos != 1) || npos > 1) {
    return gw_cli_usage_error(&cmd, "give exactly one input (--in FILE or FILE)");
  }
  in = in ? in : pos[0];
  if (!out) {
    return gw_cli_usage_error(&cmd, "missing -o OUT");
  }
  if ((rc = gw_cli_select(&cmd, opts, &sel)) >= 0) {
    return rc;
  }
  long *idx = NULL, nidx = 0;
  gw_status st = GW_OK;
  if (!gw_select_is_all(&sel)) {
    st = gw_select_resolve(&sel, in, &ro, &idx, &nidx);
  }
  gw_select_free(&sel);
  gw_reader *r = NULL;
  if (st == GW_OK) {
    st = gw_reader_open(in, &ro, &r);
  }
  gw_afile af = {0};
  if (st == GW_OK) {
    st = gw_afile_open(out, &af);
  }
  long written = 0;
  if (st == GW_OK) {
    st = copy_frames(r, idx, nidx, af.fp, gw_cli_flag(opts, "quiet"), &written);
  }
  gw_reader_close(r);
  free(idx);
  if (st == GW_OK) {
    st = gw_afile_commit(&af);
  } else {
    gw_afile_abort(&af);
  }
  if (st != GW_OK) {
    return gw_cli_fail(&cmd, st);
  }
  if (strcmp(out, "-") != 0 && !gw_cli_flag(opts, "quiet")) {
    fprintf(stderr, "granwave convert: wrote %ld frame%s to %s\n", written, written == 1 ? "" : "s", out);
  }
  return GW_EXIT_OK;
}
