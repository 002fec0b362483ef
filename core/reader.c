/* core/reader.c -- one streaming reader for every trajectory format. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

struct gw_reader {
  FILE *fp;
  int own_fp;
  char *path;
  gw_lines lines;
  gw_read_opts opts;
  gw_format format;
  long index; /* frames returned or skipped so far */
};

gw_read_opts gw_read_opts_default(void)
{
  gw_read_opts o = {GW_FORMAT_AUTO, 0.0};
  return o;
}

const char *gw_format_name(gw_format fmt)
{
  switch (fmt) {
    case GW_FORMAT_XYZ:
      return "extxyz";
    case GW_FORMAT_LAMMPS:
      return "lammps-dump";
    case GW_FORMAT_AUTO:
      break;
  }
  return "auto";
}

static gw_status detect(gw_reader *r)
{
  char *line;
  size_t len;
  gw_status st;
  /* blank leading lines are tolerated by both readers; look past them */
  do {
    st = gw_lines_peek(&r->lines, &line, &len);
    if (st != GW_OK) {
      return st;
    }
    if (!line) {
      return gw_error_at(GW_ERR_FORMAT, r->path, 0, "empty file: no frames");
    }
    if (strspn(line, " \t") == len) {
      gw_lines_next(&r->lines, &line, &len);
      continue;
    }
    break;
  } while (1);
  r->format = strncmp(line, "ITEM:", 5) == 0 ? GW_FORMAT_LAMMPS : GW_FORMAT_XYZ;
  return GW_OK;
}

gw_status gw_reader_open(const char *path, const gw_read_opts *opts, gw_reader **out)
{
  *out = NULL;
  gw_reader *r = calloc(1, sizeof *r);
  if (!r || !(r->path = strdup(path))) {
    free(r);
    return gw_error(GW_ERR_NOMEM, "out of memory opening %s", path);
  }
  r->opts = opts ? *opts : gw_read_opts_default();
  if (!strcmp(path, "-")) {
    r->fp = stdin;
  } else if (!(r->fp = fopen(path, "rb"))) {
    gw_status st = gw_error_at(GW_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
    free(r->path);
    free(r);
    return st;
  } else {
    r->own_fp = 1;
  }
  gw_status st = gw_lines_init(&r->lines, r->fp, r->path);
  if (st == GW_OK) {
    r->format = r->opts.format;
    if (r->format == GW_FORMAT_AUTO) {
      st = detect(r);
    }
  }
  if (st != GW_OK) {
    gw_reader_close(r);
    return st;
  }
  *out = r;
  return GW_OK;
}

static gw_status read_frame(gw_reader *r, gw_frame *f, int full)
{
  gw_status st = r->format == GW_FORMAT_LAMMPS
                     ? gw_lammps_read(&r->lines, f, full, r->opts.diameter)
                     : gw_xyz_read(&r->lines, f, full);
  if (st == GW_END && r->index == 0) {
    return gw_error_at(GW_ERR_FORMAT, r->path, 0, "empty file: no frames");
  }
  if (st == GW_OK) {
    r->index++;
  }
  return st;
}

gw_status gw_reader_next(gw_reader *r, gw_frame *f)
{
  return read_frame(r, f, 1);
}

gw_status gw_reader_skip(gw_reader *r, gw_frame *f)
{
  return read_frame(r, f, 0);
}

gw_format gw_reader_format(const gw_reader *r)
{
  return r->format;
}

long gw_reader_index(const gw_reader *r)
{
  return r->index;
}

void gw_reader_close(gw_reader *r)
{
  if (!r) {
    return;
  }
  gw_lines_free(&r->lines);
  if (r->own_fp) {
    fclose(r->fp);
  }
  free(r->path);
  free(r);
}
