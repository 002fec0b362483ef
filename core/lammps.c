/* core/lammps.c -- LAMMPS/LIGGGHTS text dumps ("dump atom" and "dump custom").
 *
 * Coordinates may be wrapped (x y z), unwrapped (xu yu zu), scaled (xs ys zs) or scaled
 * unwrapped (xsu ysu zsu), in any column order.  The frame is translated so the lower
 * box corner is the origin (zlo becomes the base) and scaled to units of the sphere
 * diameter, taken from an option, a radius or diameter column, or 1.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

#define MAX_ATOM_COLS 64

enum { C_SKIP = -1, C_ID = -2, C_X = -3, C_RADIUS = -6, C_DIAMETER = -7 };

typedef struct dump_header {
  long long timestep;
  int has_timestep;
  long long n;
  double lo[3], hi[3];
  int pbc[3];
  int ncols;
  int full; /* 0: a skipped frame, whose extra columns are checked but not allocated */
  int role[MAX_ATOM_COLS]; /* C_* or an extra column index */
  int axis[MAX_ATOM_COLS]; /* 0..2 for coordinate columns */
  int scaled;              /* coordinates are fractions of the box */
  int size_col;            /* C_RADIUS, C_DIAMETER or 0 */
} dump_header;

static gw_status need_line(gw_lines *l, char **line, const char *what)
{
  size_t len;
  gw_status st = gw_lines_next(l, line, &len);
  if (st == GW_OK && !*line) {
    st = gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "file ends where %s was expected", what);
  }
  return st;
}

static gw_status read_ll_line(gw_lines *l, long long *v, const char *what)
{
  char *line, *tok[2];
  gw_status st = need_line(l, &line, what);
  if (st == GW_OK && (gw_split(line, tok, 2) != 1 || gw_parse_ll(tok[0], v) != GW_OK)) {
    st = gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "expected %s, got \"%.40s\"", what, line);
  }
  return st;
}

static gw_status read_bounds(gw_lines *l, char *rest, dump_header *h)
{
  char *tok[8];
  int nt = gw_split(rest, tok, 8);
  int triclinic = nt >= 3 && !strcmp(tok[0], "xy");
  int nflags = nt - (triclinic ? 3 : 0);
  for (int d = 0; d < 3; d++) {
    h->pbc[d] = nflags == 3 ? !strcmp(tok[nt - 3 + d], "pp") : 1;
  }
  for (int d = 0; d < 3; d++) {
    char *line, *num[4];
    gw_status st = need_line(l, &line, "a box bounds line");
    if (st != GW_OK) {
      return st;
    }
    int nn = gw_split(line, num, 4);
    double tilt = 0.0;
    if (nn != (triclinic ? 3 : 2) || gw_parse_double(num[0], &h->lo[d]) != GW_OK ||
        gw_parse_double(num[1], &h->hi[d]) != GW_OK ||
        (triclinic && gw_parse_double(num[2], &tilt) != GW_OK)) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "bad box bounds line");
    }
    if (tilt != 0.0) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                         "triclinic box (tilt %g): granwave needs an orthogonal box", tilt);
    }
    if (!(h->hi[d] > h->lo[d])) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "box bounds hi <= lo");
    }
  }
  return GW_OK;
}

/* the coordinate style of a column name: 0 wrapped, 1 unwrapped, 2 scaled, 3 scaled unwrapped */
static int coord_style(const char *name, int *axis)
{
  static const char *styles[4][3] = {
      {"x", "y", "z"}, {"xu", "yu", "zu"}, {"xs", "ys", "zs"}, {"xsu", "ysu", "zsu"}};
  for (int s = 0; s < 4; s++) {
    for (int d = 0; d < 3; d++) {
      if (!strcmp(name, styles[s][d])) {
        *axis = d;
        return s;
      }
    }
  }
  return -1;
}

static void sanitize(char *dst, const char *src)
{
  size_t k = 0;
  for (; src[k] && k < GW_KEY_MAX - 1; k++) {
    char c = src[k];
    int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    dst[k] = ok ? c : '_';
  }
  dst[k] = '\0';
}

/* what gw_frame_add_column would say of extra column number k, named clean, of a skipped
 * frame whose earlier extra columns were not allocated */
static int check_skipped(char **name, int c, const dump_header *h, const char *clean, int k)
{
  gw_status st = gw_frame_check_column(NULL, k, clean, 1);
  for (int e = 0; st == GW_OK && e < c; e++) {
    char other[GW_KEY_MAX];
    if (h->role[e] >= 0) {
      sanitize(other, name[e]);
      st = strcmp(other, clean) ? GW_OK : gw_error(GW_ERR_ARG, "column '%s' appears twice", clean);
    }
  }
  return st == GW_OK ? k : st;
}

/* pick the best complete coordinate style present and give every column a role */
static gw_status assign_columns(gw_lines *l, char **name, int nc, dump_header *h, gw_frame *f)
{
  int have[4] = {0, 0, 0, 0}, nextra = 0;
  for (int c = 0; c < nc; c++) {
    for (int e = 0; e < c; e++) {
      if (!strcmp(name[c], name[e])) {
        return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                           "ITEM: ATOMS names column %.63s twice (columns %d and %d)", name[c],
                           e + 1, c + 1);
      }
    }
  }
  for (int c = 0; c < nc; c++) {
    int axis, s = coord_style(name[c], &axis);
    if (s >= 0) {
      have[s] |= 1 << axis;
    }
  }
  int style = -1;
  for (int s = 0; s < 4 && style < 0; s++) {
    style = have[s] == 7 ? s : -1;
  }
  if (style < 0) {
    return gw_error_at(
        GW_ERR_FORMAT, l->path, l->lineno,
        "ITEM: ATOMS has no complete set of coordinates (x y z, xu yu zu, xs ys zs)");
  }
  h->scaled = style >= 2;
  for (int c = 0; c < nc; c++) {
    int axis, s = coord_style(name[c], &axis);
    h->role[c] = C_SKIP;
    if (s == style) {
      h->role[c] = C_X;
      h->axis[c] = axis;
    } else if (s >= 0) {
      continue; /* another style of the same coordinates: redundant */
    } else if (!strcmp(name[c], "id")) {
      h->role[c] = C_ID;
    } else if (!strcmp(name[c], "radius") || !strcmp(name[c], "diameter")) {
      h->role[c] = name[c][0] == 'r' ? C_RADIUS : C_DIAMETER;
      h->size_col = h->role[c];
    } else {
      char clean[GW_KEY_MAX];
      sanitize(clean, name[c]);
      int integer = !strcmp(clean, "type") || !strcmp(clean, "mol") || !strcmp(clean, "ix") ||
                    !strcmp(clean, "iy") || !strcmp(clean, "iz");
      int k = h->full ? gw_frame_add_column(f, clean, integer ? GW_COL_INT : GW_COL_REAL, 1)
                      : check_skipped(name, c, h, clean, nextra);
      nextra++;
      if (k < 0) {
        return gw_error_prefix(GW_ERR_FORMAT, l->path, l->lineno);
      }
      h->role[c] = k;
    }
  }
  return GW_OK;
}

static gw_status read_items(gw_lines *l, dump_header *h, gw_frame *f, int *at_end)
{
  char *line;
  size_t len;
  int have_n = 0, have_box = 0;
  for (;;) {
    gw_status st = gw_lines_next(l, &line, &len);
    if (st != GW_OK) {
      return st;
    }
    if (!line) {
      if (!have_n && !have_box && !h->has_timestep) {
        *at_end = 1;
        return GW_OK;
      }
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "file ends inside a frame header");
    }
    if (strncmp(line, "ITEM:", 5) != 0) {
      if (!have_n && !have_box && !h->has_timestep && !*line) {
        continue; /* blank line between frames */
      }
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                         "expected an ITEM: line of a LAMMPS dump, got \"%.40s\"", line);
    }
    char *item = line + 5;
    while (*item == ' ') {
      item++;
    }
    if (!strncmp(item, "TIMESTEP", 8)) {
      st = read_ll_line(l, &h->timestep, "a timestep");
      h->has_timestep = 1;
    } else if (!strncmp(item, "NUMBER OF ATOMS", 15)) {
      st = read_ll_line(l, &h->n, "an atom count");
      if (st == GW_OK && h->n < 0) {
        st = gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "negative atom count");
      }
      have_n = 1;
    } else if (!strncmp(item, "BOX BOUNDS", 10)) {
      st = read_bounds(l, item + 10, h);
      have_box = 1;
    } else if (!strncmp(item, "ATOMS", 5)) {
      if (!have_n || !have_box) {
        return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                           "ITEM: ATOMS before NUMBER OF ATOMS and BOX BOUNDS");
      }
      char *name[MAX_ATOM_COLS + 1];
      h->ncols = gw_split(item + 5, name, MAX_ATOM_COLS + 1);
      if (h->ncols > MAX_ATOM_COLS) {
        return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "more than %d atom columns",
                           MAX_ATOM_COLS);
      }
      return assign_columns(l, name, h->ncols, h, f);
    } else if (!strncmp(item, "TIME", 4) || !strncmp(item, "UNITS", 5)) {
      st = need_line(l, &line, "a value");
      if (st == GW_OK) {
        st = gw_meta_set(&f->meta, item[0] == 'T' ? "time" : "units", line);
      }
    } else {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "unknown dump section \"%.40s\"", line);
    }
    if (st != GW_OK) {
      return st;
    }
  }
}

/* the next token as an integer (ids, types, image flags): no fraction, no overflow */
static int next_ll(char **s, long long *out)
{
  char *end;
  errno = 0;
  long long k = strtoll(*s, &end, 10);
  if (end == *s || (*end != '\0' && *end != ' ' && *end != '\t') || errno == ERANGE) {
    return 0;
  }
  *out = k;
  *s = end;
  return 1;
}

static int integer_role(const dump_header *h, const gw_frame *f, int c)
{
  return h->role[c] == C_ID || (h->role[c] >= 0 && f->col[h->role[c]].type == GW_COL_INT);
}

static gw_status parse_atom(gw_lines *l, char *line, const dump_header *h, gw_frame *f, size_t i,
                            double *size)
{
  char *s = line;
  for (int c = 0; c < h->ncols; c++) {
    double x;
    long long k;
    int r = h->role[c];
    if (integer_role(h, f, c)) {
      char *t = s + strspn(s, " \t");
      if (!next_ll(&s, &k)) {
        t[strcspn(t, " \t")] = '\0';
        return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                           "atom column %d (%s) needs an integer in range, got \"%.40s\"", c + 1,
                           r == C_ID ? "id" : f->col[r].name, t);
      }
      if (r == C_ID) {
        f->id[i] = k;
      } else {
        f->col[r].integer[i] = k;
      }
      continue;
    }
    if (!gw_next_double(&s, &x)) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                         "bad or missing value in atom column %d", c + 1);
    }
    if (!isfinite(x)) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "non-finite value in atom column %d",
                         c + 1);
    }
    if (r == C_X) {
      f->pos[3 * i + (size_t)h->axis[c]] = x;
    } else if (r == C_RADIUS || r == C_DIAMETER) {
      *size = r == C_RADIUS ? 2 * x : x;
    } else if (r >= 0) {
      f->col[r].real[i] = x;
    }
  }
  while (*s == ' ' || *s == '\t') {
    s++;
  }
  if (*s) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "more values than ITEM: ATOMS columns");
  }
  return GW_OK;
}

static gw_status check_size(gw_lines *l, double d, double *first)
{
  if (!(d > 0)) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "sphere diameter must be positive");
  }
  if (*first == 0) {
    *first = d;
  } else if (fabs(d - *first) > 1e-6 * *first) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                       "polydisperse spheres (diameter %g here, %g before): granwave handles "
                       "equal spheres only",
                       d, *first);
  }
  return GW_OK;
}

/* translate to the box corner, unscale, wrap periodic axes, scale to diameters */
static gw_status normalise(gw_lines *lines, gw_frame *f, const dump_header *h, double d)
{
  double len[3];
  for (int k = 0; k < 3; k++) {
    len[k] = h->hi[k] - h->lo[k];
    /* finite bounds may still span more than a double, or the diameter not fit the box */
    if (!(isfinite(len[k] / d) && len[k] / d > 0)) {
      return gw_error_at(GW_ERR_FORMAT, lines->path, lines->lineno,
                         "a box %g long is not a finite number of sphere diameters (%g)", len[k],
                         d);
    }
  }
  for (size_t i = 0; i < f->n; i++) {
    double *p = f->pos + 3 * i;
    for (int k = 0; k < 3; k++) {
      /* scale first, wrap after: x / d may round up onto the box edge */
      double x = (h->scaled ? p[k] * len[k] : p[k] - h->lo[k]) / d, l = len[k] / d;
      if (h->pbc[k]) {
        x -= l * floor(x / l);
        x = x >= l ? 0.0 : x;
      }
      if (!isfinite(x)) {
        return gw_error_at(GW_ERR_FORMAT, lines->path, lines->lineno,
                           "atom %zu: coordinate %d is not finite in sphere diameters", i + 1,
                           k + 1);
      }
      p[k] = x;
    }
  }
  f->box.lx = len[0] / d;
  f->box.ly = len[1] / d;
  f->box.lz = len[2] / d;
  for (int k = 0; k < 3; k++) {
    f->box.pbc[k] = h->pbc[k];
  }
  return GW_OK;
}

static gw_status record_meta(gw_frame *f, const dump_header *h, double d)
{
  char v[128], a[32], b[32], c[32];
  gw_status st = GW_OK;
  if (h->has_timestep) {
    snprintf(v, sizeof v, "%lld", h->timestep);
    st = gw_meta_set(&f->meta, "timestep", v);
  }
  if (st == GW_OK) {
    snprintf(v, sizeof v, "%s %s %s", gw_format_double(h->lo[0], a, sizeof a),
             gw_format_double(h->lo[1], b, sizeof b), gw_format_double(h->lo[2], c, sizeof c));
    st = gw_meta_set(&f->meta, "lammps_origin", v);
  }
  if (st == GW_OK) {
    st = gw_meta_set(&f->meta, "lammps_diameter", gw_format_double(d, a, sizeof a));
  }
  return st;
}

gw_status gw_lammps_read(gw_lines *l, gw_frame *f, int full, double diameter)
{
  dump_header h;
  memset(&h, 0, sizeof h);
  h.full = full;
  gw_frame_clear(f);
  int at_end = 0;
  gw_status st = read_items(l, &h, f, &at_end);
  if (st != GW_OK || at_end) {
    return st != GW_OK ? st : GW_END;
  }
  double first = 0.0;
  size_t skipped = 0;
  if (!full && (st = gw_lines_skip(l, (size_t)h.n, &skipped)) != GW_OK) {
    return st;
  }
  /* a skip stops short only at the end of the file, which the loop then reports */
  for (size_t i = full ? 0 : skipped; i < (size_t)h.n; i++) {
    char *line;
    size_t len;
    st = gw_lines_next(l, &line, &len);
    if (st == GW_OK && !line) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                         "truncated frame: NUMBER OF ATOMS says %lld, the file ends after %zu", h.n,
                         i);
    }
    if (st != GW_OK) {
      return st;
    }
    if (i == f->cap && (st = gw_frame_reserve(f, i + 1)) != GW_OK) {
      return st;
    }
    f->id[i] = (long long)i + 1;
    f->n = i + 1;
    double size = 0.0;
    st = parse_atom(l, line, &h, f, i, &size);
    if (st == GW_OK && h.size_col) {
      st = check_size(l, size, &first);
    }
    /* an asked diameter must agree with the file's own sizes, or spheres end below the base */
    if (st == GW_OK && h.size_col && diameter > 0 && fabs(first - diameter) > 1e-6 * diameter) {
      st = gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                       "--diameter %g contradicts the file's %s column (diameter %g)", diameter,
                       h.size_col == C_RADIUS ? "radius" : "diameter", first);
    }
    if (st != GW_OK) {
      return st;
    }
  }
  double d = diameter > 0 ? diameter : (first > 0 ? first : 1.0);
  f->n = full ? (size_t)h.n : 0;
  st = normalise(l, f, &h, d);
  return st == GW_OK ? record_meta(f, &h, d) : st;
}
