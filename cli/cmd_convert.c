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

static gw_status write_frame(const gw_frame *f, long index, void *ctx)
{
  (void)index;
  return gw_xyz_write(ctx, f);
}

int gw_cmd_convert_main(int argc, char **argv)
{
  gw_opt opts[] = {{"in", 'i', "FILE", NULL,
                    "input trajectory, '-' for stdin (or give it as an argument)", NULL},
                   {"out", 'o', "FILE", NULL, "output extended XYZ file ('-' for stdout)", NULL},
                   GW_CLI_READ_OPTS,
                   GW_CLI_SELECT_OPTS,
                   {"quiet", 'q', NULL, NULL, "no progress or summary line", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&cmd, opts, argc, argv, &npos, pos);
  gw_cli_source src;
  if (rc >= 0) {
    return rc;
  }
  const char *out = gw_cli_str(opts, "out");
  if (!out) {
    return gw_cli_usage_error(&cmd, "missing -o OUT");
  }
  if ((rc = gw_cli_source_open(&cmd, opts, npos, pos, &src)) >= 0) {
    return rc;
  }
  gw_afile af;
  long written = 0;
  double t0 = gw_clock();
  gw_status st = gw_afile_open(out, &af);
  if (st == GW_OK) {
    st = gw_cli_stream(&src, "convert", write_frame, af.fp, &written);
  }
  st = st == GW_OK ? gw_afile_commit(&af) : (gw_afile_abort(&af), st);
  free(src.idx);
  if (st != GW_OK) {
    return gw_cli_runtime_fail(&cmd);
  }
  gw_cli_wrote(&cmd, src.quiet, t0, "%s (%ld frame%s)", gw_cli_shown(out), written,
               written == 1 ? "" : "s");
  return GW_EXIT_OK;
}
