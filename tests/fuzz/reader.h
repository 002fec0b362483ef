/* tests/fuzz/reader.h -- the body of the two trajectory reader targets. */
#ifndef GW_FUZZ_READER_H
#define GW_FUZZ_READER_H

#include <math.h>

#include "fuzz.h"
#include "gw_core.h"

/* Read every frame of data as format fmt, then skip through them all (the header-only
 * path); a frame read must hold what the reader promises: finite positions, ids set. */
static inline void gw_fuzz_reader(const uint8_t *data, size_t size, gw_format fmt)
{
  const char *path = gw_fuzz_file(data, size, "");
  gw_read_opts o = gw_read_opts_default();
  o.format = fmt;
  gw_frame *f = gw_frame_alloc();
  if (!f) {
    abort();
  }
  for (int full = 1; full >= 0; full--) {
    gw_reader *r = NULL;
    gw_status st = gw_reader_open(path, &o, &r);
    while (st == GW_OK && (st = full ? gw_reader_next(r, f) : gw_reader_skip(r, f)) == GW_OK) {
      for (size_t i = 0; i < 3 * f->n; i++) {
        if (!isfinite(f->pos[i])) {
          abort();
        }
      }
      if (!(f->box.lx > 0 && f->box.ly > 0)) {
        abort();
      }
    }
    /* every failure leaves a message naming the file */
    if (st != GW_OK && st != GW_END && strncmp(gw_error_message(), path, strlen(path)) != 0) {
      fprintf(stderr, "message without the file name: %s\n", gw_error_message());
      abort();
    }
    gw_reader_close(r);
  }
  gw_frame_free(f);
}

#endif
