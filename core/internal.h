/* core/internal.h -- pieces shared by core's readers; not installed. */
#ifndef GW_CORE_INTERNAL_H
#define GW_CORE_INTERNAL_H

#include <stdio.h>

#include "gw_core.h"

#define GW_LINE_MAX (1 << 20) /* longest accepted input line: guards against binary input */

/* A buffered line reader that counts lines and refuses NUL bytes and huge lines. */
typedef struct gw_lines {
  FILE *fp;
  const char *path; /* for messages */
  char *buf;        /* cap bytes */
  size_t cap, len, pos;
  long lineno; /* number of the line last returned (1-based) */
  int eof;
  char *peeked; /* a line returned by gw_lines_peek, not yet by gw_lines_next */
  size_t peeked_len;
} gw_lines;

/* Start reading fp (named path in messages). */
gw_status gw_lines_init(gw_lines *l, FILE *fp, const char *path);

/* Release the buffer (the FILE is not closed). */
void gw_lines_free(gw_lines *l);

/* Next line without its newline (and without a trailing CR), NUL-terminated in place.
 * *line = NULL at the end of the file.  The text stays valid until the next call. */
gw_status gw_lines_next(gw_lines *l, char **line, size_t *len);

/* Look at the next line without consuming it (same contract as gw_lines_next). */
gw_status gw_lines_peek(gw_lines *l, char **line, size_t *len);

/* Skip n lines as gw_lines_next would read them (same NUL and length checks, same line
 * count) without terminating them; *done = lines skipped before the end of the file. */
gw_status gw_lines_skip(gw_lines *l, size_t n, size_t *done);

/* The checks of gw_frame_add_column for a column that would be number ncol of a frame
 * (f NULL: no check against f's columns); what a skipped frame's header still validates. */
gw_status gw_frame_check_column(const gw_frame *f, int ncol, const char *name, int width);

/* Split s at runs of spaces/tabs into at most max tokens (in place); returns count. */
int gw_split(char *s, char **tok, int max);

/* Parse the next whitespace-separated double starting at *s; advances *s. */
int gw_next_double(char **s, double *out);

/* Extended XYZ: read one frame (header consumed from l); full = 0 skips the sphere lines. */
gw_status gw_xyz_read(gw_lines *l, gw_frame *f, int full);

/* LAMMPS text dump: read one frame; full = 0 skips the atom lines. */
gw_status gw_lammps_read(gw_lines *l, gw_frame *f, int full, double diameter);

#endif
