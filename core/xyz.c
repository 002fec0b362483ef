/* core/xyz.c -- extended XYZ frames (the format of ASE and OVITO), read and written.
 *
 * A frame is a count line, a header line of key=value pairs (Lattice, Properties, pbc,
 * granwave's metadata, anything else kept verbatim) and one line per sphere whose
 * columns follow Properties.  Positions are written with 17 significant digits so a
 * write-read-write round trip is bitwise exact.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "internal.h"

#define MAX_PROPS GW_MAX_COLUMNS

/* Where one Properties entry goes. */
typedef struct prop {
  enum { P_POS, P_ID, P_COL } kind;
  char name[GW_KEY_MAX];
  gw_coltype type;
  int width;
  int col; /* column index for P_COL */
} prop;

typedef struct xyz_header {
  int nprop;
  prop props[MAX_PROPS];
  int has_lattice, has_props, has_pbc;
  int full;  /* 0: a skipped frame, whose columns are checked but not allocated */
  int ncols; /* P_COL entries so far */
} xyz_header;

/* ------------------------------------------------------------ header parsing */

/* Next key and value of a header line; returns 0 at the end, -1 on a syntax error. */
static int next_pair(char **s, char **key, char **value)
{
  char *p = *s;
  while (*p == ' ' || *p == '\t') {
    p++;
  }
  if (!*p) {
    return 0;
  }
  *key = p;
  while (*p && *p != '=' && *p != ' ' && *p != '\t') {
    p++;
  }
  if (*p != '=') {
    /* a bare key is a true flag, as ASE reads it */
    if (*p) {
      *p++ = '\0';
    }
    *value = "T";
    *s = p;
    return 1;
  }
  *p++ = '\0';
  if (*p == '"') {
    char *out = ++p;
    *value = out;
    while (*p && *p != '"') {
      if (*p == '\\' && p[1]) {
        p++;
      }
      *out++ = *p++;
    }
    if (*p != '"') {
      return -1;
    }
    p++;
    *out = '\0';
  } else {
    *value = p;
    while (*p && *p != ' ' && *p != '\t') {
      p++;
    }
    if (*p) {
      *p++ = '\0';
    }
  }
  *s = p;
  return 1;
}

static gw_status parse_lattice(gw_lines *l, const char *v, gw_box *box)
{
  double m[9];
  char tmp[1024];
  snprintf(tmp, sizeof tmp, "%s", v);
  char *tok[10];
  int nt = gw_split(tmp, tok, 10);
  for (int i = 0; i < nt && i < 9; i++) {
    if (gw_parse_double(tok[i], &m[i]) != GW_OK) {
      nt = -1;
      break;
    }
  }
  if (nt != 9) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                       "Lattice needs 9 finite numbers, got \"%s\"", v);
  }
  double scale = fabs(m[0]) + fabs(m[4]) + fabs(m[8]);
  int off[6] = {1, 2, 3, 5, 6, 7};
  for (int k = 0; k < 6; k++) {
    if (fabs(m[off[k]]) > 1e-12 * scale) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                         "Lattice is not orthorhombic (\"%s\"); granwave needs an "
                         "axis-aligned box",
                         v);
    }
  }
  if (!(m[0] > 0 && m[4] > 0 && m[8] >= 0)) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                       "Lattice lengths must be positive, got \"%s\"", v);
  }
  box->lx = m[0];
  box->ly = m[4];
  box->lz = m[8];
  return GW_OK;
}

static int parse_bool(const char *t, int *out)
{
  if (!strcasecmp(t, "T") || !strcasecmp(t, "true") || !strcmp(t, "1")) {
    *out = 1;
  } else if (!strcasecmp(t, "F") || !strcasecmp(t, "false") || !strcmp(t, "0")) {
    *out = 0;
  } else {
    return 0;
  }
  return 1;
}

static gw_status parse_pbc(gw_lines *l, const char *v, gw_box *box)
{
  char tmp[256];
  snprintf(tmp, sizeof tmp, "%s", v);
  char *tok[4];
  int nt = gw_split(tmp, tok, 4);
  for (int i = 0; i < nt && i < 3; i++) {
    if (!parse_bool(tok[i], &box->pbc[i])) {
      nt = -1;
    }
  }
  if (nt != 3) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "pbc needs three T/F flags, got \"%s\"",
                       v);
  }
  return GW_OK;
}

static gw_status add_prop(gw_lines *l, xyz_header *h, gw_frame *f, const char *name, char type,
                          long width)
{
  if (h->nprop >= MAX_PROPS) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "more than %d Properties", MAX_PROPS);
  }
  if (!strchr("RISL", type) || width < 1 || width > 64) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "bad Properties entry %s:%c:%ld", name,
                       type, width);
  }
  for (int k = 0; k < h->nprop; k++) {
    if (!strcmp(h->props[k].name, name)) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "Properties names %.63s twice", name);
    }
  }
  prop *p = &h->props[h->nprop];
  snprintf(p->name, sizeof p->name, "%s", name);
  p->type = (gw_coltype)type;
  p->width = (int)width;
  if (!strcmp(name, "pos")) {
    if (type != 'R' || width != 3) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "pos must be pos:R:3");
    }
    p->kind = P_POS;
  } else if (!strcmp(name, "id") && type == 'I' && width == 1) {
    p->kind = P_ID;
  } else {
    p->kind = P_COL;
    p->col = h->full ? gw_frame_add_column(f, name, (gw_coltype)type, (int)width)
                     : gw_frame_check_column(NULL, h->ncols, name, (int)width);
    h->ncols++;
    if (p->col < 0) {
      return gw_error_prefix(GW_ERR_FORMAT, l->path, l->lineno);
    }
  }
  h->nprop++;
  return GW_OK;
}

static gw_status parse_properties(gw_lines *l, const char *v, xyz_header *h, gw_frame *f)
{
  char tmp[4096];
  if (strlen(v) >= sizeof tmp) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "Properties is too long");
  }
  strcpy(tmp, v);
  int has_pos = 0;
  char *save = NULL;
  for (char *name = strtok_r(tmp, ":", &save); name; name = strtok_r(NULL, ":", &save)) {
    char *type = strtok_r(NULL, ":", &save);
    char *count = strtok_r(NULL, ":", &save);
    long long width;
    if (!type || !count || strlen(type) != 1 || gw_parse_ll(count, &width) != GW_OK) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                         "Properties must be name:type:count triples, got \"%s\"", v);
    }
    gw_status st = add_prop(l, h, f, name, type[0], (long)width);
    if (st != GW_OK) {
      return st;
    }
    has_pos |= h->props[h->nprop - 1].kind == P_POS;
  }
  if (!has_pos) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "Properties has no pos:R:3");
  }
  h->has_props = 1;
  return GW_OK;
}

/* typed metadata; returns 1 if key was one of them */
static int parse_typed(gw_meta *m, const char *key, const char *v, int *bad)
{
  double x = 0.0;
  long long k = 0;
  unsigned before = m->set;
  *bad = 0;
  if (!strcmp(key, "shake")) {
    *bad = gw_parse_ll(v, &k) != GW_OK;
    m->shake = k;
    m->set |= GW_META_SHAKE;
  } else if (!strcmp(key, "A")) {
    *bad = gw_parse_double(v, &x) != GW_OK;
    m->amplitude = x;
    m->set |= GW_META_A;
  } else if (!strcmp(key, "realization")) {
    *bad = gw_parse_ll(v, &k) != GW_OK;
    m->realization = k;
    m->set |= GW_META_REALIZATION;
  } else if (!strcmp(key, "seed")) {
    char *end;
    errno = 0;
    m->seed = strtoull(v, &end, 10);
    *bad = end == v || *end || v[0] == '-' || errno == ERANGE;
    m->set |= GW_META_SEED;
  } else if (!strcmp(key, "branch") || !strcmp(key, "ramp")) {
    int is_branch = key[0] == 'b';
    *bad = strlen(v) >= GW_KEY_MAX;
    snprintf(is_branch ? m->branch : m->ramp, GW_KEY_MAX, "%s", v);
    m->set |= is_branch ? GW_META_BRANCH : GW_META_RAMP;
  } else {
    return 0;
  }
  if (m->set == before) {
    *bad = 2; /* the key was given twice */
  }
  return 1;
}

static gw_status twice(gw_lines *l, const char *key)
{
  return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "header key %.63s given twice", key);
}

static gw_status parse_header(gw_lines *l, char *line, xyz_header *h, gw_frame *f)
{
  char *key, *value;
  int r;
  while ((r = next_pair(&line, &key, &value)) > 0) {
    gw_status st = GW_OK;
    int bad;
    int *seen = !strcasecmp(key, "Lattice")      ? &h->has_lattice
                : !strcasecmp(key, "Properties") ? &h->has_props
                : !strcasecmp(key, "pbc")        ? &h->has_pbc
                                                 : NULL;
    if (seen && *seen) {
      st = twice(l, key);
    } else if (!strcasecmp(key, "Lattice")) {
      st = parse_lattice(l, value, &f->box);
      h->has_lattice = 1;
    } else if (!strcasecmp(key, "Properties")) {
      st = parse_properties(l, value, h, f);
    } else if (!strcasecmp(key, "pbc")) {
      st = parse_pbc(l, value, &f->box);
      h->has_pbc = 1;
    } else if (parse_typed(&f->meta, key, value, &bad)) {
      if (bad == 2) {
        st = twice(l, key);
      } else if (bad) {
        st = gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "bad value %.63s=%.200s", key, value);
      }
    } else if (strlen(key) >= GW_KEY_MAX) {
      st = gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "header key too long");
    } else if (gw_meta_get(&f->meta, key)) {
      st = twice(l, key);
    } else {
      st = gw_meta_set(&f->meta, key, value);
    }
    if (st != GW_OK) {
      return st;
    }
  }
  if (r < 0) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "unterminated quote in header");
  }
  if (!h->has_lattice) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                       "header has no Lattice: granwave needs the periodic box size");
  }
  if (!h->has_props) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "header has no Properties");
  }
  return GW_OK;
}

/* ------------------------------------------------------------ sphere lines */

static char *skip_ws(char *s)
{
  while (*s == ' ' || *s == '\t') {
    s++;
  }
  return s;
}

static int token_end(char c)
{
  return c == '\0' || c == ' ' || c == '\t';
}

/* parse one component of property p for sphere i; returns 0 on a bad token */
static int parse_value(char **s, const prop *p, gw_frame *f, size_t i, int c, int *nonfinite)
{
  char *t = skip_ws(*s), *end;
  if (!*t) {
    return 0;
  }
  if (p->type == GW_COL_REAL) {
    double x = gw_scan_double(t, &end);
    if (end == t || !token_end(*end)) {
      return 0;
    }
    if (!isfinite(x)) {
      *nonfinite = 1;
      return 0;
    }
    if (p->kind == P_POS) {
      f->pos[3 * i + (size_t)c] = x;
    } else {
      f->col[p->col].real[i * (size_t)p->width + (size_t)c] = x;
    }
  } else if (p->type == GW_COL_INT) {
    errno = 0;
    long long k = strtoll(t, &end, 10);
    if (end == t || !token_end(*end) || errno == ERANGE) {
      return 0;
    }
    if (p->kind == P_ID) {
      f->id[i] = k;
    } else {
      f->col[p->col].integer[i * (size_t)p->width + (size_t)c] = k;
    }
  } else {
    end = t;
    while (!token_end(*end)) {
      end++;
    }
    size_t len = (size_t)(end - t);
    if (p->type == GW_COL_STR) {
      if (len >= GW_STR_MAX) {
        return 0;
      }
      char *dst = gw_column_str(&f->col[p->col], i, c);
      memcpy(dst, t, len);
      memset(dst + len, 0, GW_STR_MAX - len);
    } else {
      char save = *end;
      int b;
      *end = '\0';
      int ok = parse_bool(t, &b);
      *end = save;
      if (!ok) {
        return 0;
      }
      f->col[p->col].integer[i * (size_t)p->width + (size_t)c] = b;
    }
  }
  *s = end;
  return 1;
}

static gw_status parse_sphere(gw_lines *l, char *line, const xyz_header *h, gw_frame *f, size_t i)
{
  char *s = line;
  for (int k = 0; k < h->nprop; k++) {
    const prop *p = &h->props[k];
    for (int c = 0; c < p->width; c++) {
      int nonfinite = 0;
      if (!parse_value(&s, p, f, i, c, &nonfinite)) {
        if (nonfinite) {
          return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "non-finite value in %s", p->name);
        }
        return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                           "bad or missing %s value (column %d of sphere %zu)", p->name, c + 1,
                           i + 1);
      }
    }
  }
  if (*skip_ws(s)) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno, "more columns than Properties declares");
  }
  return GW_OK;
}

static gw_status read_count(gw_lines *l, long long *n)
{
  char *line;
  size_t len;
  gw_status st;
  do { /* blank lines between or after frames are tolerated */
    st = gw_lines_next(l, &line, &len);
    if (st != GW_OK) {
      return st;
    }
    if (!line) {
      return GW_END;
    }
  } while (*skip_ws(line) == '\0');
  char *tok[2];
  if (gw_split(line, tok, 2) != 1 || gw_parse_ll(tok[0], n) != GW_OK || *n < 0) {
    return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                       "expected a sphere count at the start of a frame, got \"%.40s\"", line);
  }
  return GW_OK;
}

static gw_status truncated(gw_lines *l, long long n, size_t i)
{
  return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno,
                     "truncated frame: the count says %lld spheres, the file ends after %zu", n, i);
}

gw_status gw_xyz_read(gw_lines *l, gw_frame *f, int full)
{
  long long n;
  gw_status st = read_count(l, &n);
  if (st != GW_OK) {
    return st;
  }
  gw_frame_clear(f);
  char *line;
  size_t len;
  st = gw_lines_next(l, &line, &len);
  if (st != GW_OK) {
    return st;
  }
  if (!line) {
    return truncated(l, n, 0);
  }
  xyz_header h;
  memset(&h, 0, sizeof h);
  h.full = full;
  st = parse_header(l, line, &h, f);
  if (st == GW_OK && !full) {
    size_t done;
    st = gw_lines_skip(l, (size_t)n, &done);
    return st == GW_OK && done < (size_t)n ? truncated(l, n, done) : st;
  }
  for (size_t i = 0; st == GW_OK && i < (size_t)n; i++) {
    st = gw_lines_next(l, &line, &len);
    if (st == GW_OK && !line) {
      return truncated(l, n, i);
    }
    if (st != GW_OK) {
      continue;
    }
    /* grow with the data, never by the count alone: a header may claim 10^12 spheres */
    if (i == f->cap) {
      st = gw_frame_reserve(f, i + 1);
    }
    if (st == GW_OK) {
      f->id[i] = (long long)i;
      f->n = i + 1;
      st = parse_sphere(l, line, &h, f, i);
    }
  }
  if (st == GW_OK) {
    f->n = (size_t)n;
  }
  return st;
}

/* ------------------------------------------------------------------ writing */

static int needs_quotes(const char *v)
{
  return *v == '\0' || strpbrk(v, " \t=\"") != NULL;
}

static void put_value(FILE *fp, const char *key, const char *v)
{
  if (!needs_quotes(v)) {
    fprintf(fp, " %s=%s", key, v);
    return;
  }
  fprintf(fp, " %s=\"", key);
  for (const char *p = v; *p; p++) {
    if (*p == '"' || *p == '\\') {
      fputc('\\', fp);
    }
    fputc(*p, fp);
  }
  fputc('"', fp);
}

static double lattice_height(const gw_frame *f)
{
  if (f->box.lz > 0) {
    return f->box.lz;
  }
  double top = 0.0;
  for (size_t i = 0; i < f->n; i++) {
    top = fmax(top, f->pos[3 * i + 2]);
  }
  return top + 1.0;
}

static void write_header(FILE *fp, const gw_frame *f, int species)
{
  char a[32], b[32], c[32];
  fprintf(fp, "%zu\nLattice=\"%s 0 0 0 %s 0 0 0 %s\" Properties=species:S:1:pos:R:3:id:I:1", f->n,
          gw_format_double(f->box.lx, a, sizeof a), gw_format_double(f->box.ly, b, sizeof b),
          gw_format_double(lattice_height(f), c, sizeof c));
  for (int k = 0; k < f->ncol; k++) {
    if (k != species) {
      fprintf(fp, ":%s:%c:%d", f->col[k].name, (char)f->col[k].type, f->col[k].width);
    }
  }
  fprintf(fp, " pbc=\"%c %c %c\"", f->box.pbc[0] ? 'T' : 'F', f->box.pbc[1] ? 'T' : 'F',
          f->box.pbc[2] ? 'T' : 'F');
  const gw_meta *m = &f->meta;
  if (m->set & GW_META_SHAKE) {
    fprintf(fp, " shake=%lld", m->shake);
  }
  if (m->set & GW_META_A) {
    fprintf(fp, " A=%s", gw_format_double(m->amplitude, a, sizeof a));
  }
  if (m->set & GW_META_BRANCH) {
    put_value(fp, "branch", m->branch);
  }
  if (m->set & GW_META_RAMP) {
    put_value(fp, "ramp", m->ramp);
  }
  if (m->set & GW_META_REALIZATION) {
    fprintf(fp, " realization=%lld", m->realization);
  }
  if (m->set & GW_META_SEED) {
    fprintf(fp, " seed=%llu", m->seed);
  }
  for (int i = 0; i < m->nextra; i++) {
    put_value(fp, m->extra[i].key, m->extra[i].value);
  }
  if (!gw_meta_get(m, "program")) {
    fputs(" program=granwave", fp);
  }
  fputc('\n', fp);
}

static void write_column(FILE *fp, const gw_frame *f, int k, size_t i)
{
  gw_column *col = (gw_column *)&f->col[k];
  for (int c = 0; c < col->width; c++) {
    size_t j = i * (size_t)col->width + (size_t)c;
    switch (col->type) {
      case GW_COL_REAL:
        fprintf(fp, " %.17g", col->real[j]);
        break;
      case GW_COL_INT:
        fprintf(fp, " %lld", col->integer[j]);
        break;
      case GW_COL_BOOL:
        fputs(col->integer[j] ? " T" : " F", fp);
        break;
      case GW_COL_STR: {
        const char *v = gw_column_str(col, i, c);
        fprintf(fp, " %s", *v ? v : "_");
        break;
      }
    }
  }
}

gw_status gw_xyz_write(FILE *fp, const gw_frame *f)
{
  int species = gw_frame_find_column(f, "species");
  if (species >= 0 && (f->col[species].type != GW_COL_STR || f->col[species].width != 1)) {
    return gw_error(GW_ERR_ARG, "column 'species' must be S:1 to be written");
  }
  write_header(fp, f, species);
  for (size_t i = 0; i < f->n; i++) {
    const double *p = f->pos + 3 * i;
    if (species >= 0) {
      const char *v = gw_column_str((gw_column *)&f->col[species], i, 0);
      fputs(*v ? v : "X", fp);
    } else {
      fputc('X', fp);
    }
    fprintf(fp, " %.17g %.17g %.17g %lld", p[0], p[1], p[2], f->id[i]);
    for (int k = 0; k < f->ncol; k++) {
      if (k != species) {
        write_column(fp, f, k, i);
      }
    }
    fputc('\n', fp);
  }
  if (ferror(fp)) {
    return gw_error(GW_ERR_IO, "write error");
  }
  return GW_OK;
}
