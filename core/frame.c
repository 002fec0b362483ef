/* core/frame.c -- frames: sphere arrays, extra columns and metadata. */
#include <stdlib.h>
#include <string.h>

#include "internal.h"

gw_frame *gw_frame_alloc(void)
{
  gw_frame *f = calloc(1, sizeof *f);
  if (!f) {
    gw_error(GW_ERR_NOMEM, "out of memory allocating a frame");
    return NULL;
  }
  f->box.pbc[0] = f->box.pbc[1] = 1;
  return f;
}

static void column_release(gw_column *c)
{
  free(c->real);
  free(c->integer);
  free(c->str);
  memset(c, 0, sizeof *c);
}

void gw_frame_free(gw_frame *f)
{
  if (!f) {
    return;
  }
  for (int k = 0; k < f->ncol; k++) {
    column_release(&f->col[k]);
  }
  gw_meta_clear(&f->meta);
  free(f->meta.extra);
  free(f->pos);
  free(f->id);
  free(f);
}

/* grow *p to hold cap x elem bytes; the first used x elem bytes are kept */
static gw_status grow(void **p, size_t cap, size_t elem)
{
  if (cap > SIZE_MAX / elem) {
    return gw_error(GW_ERR_NOMEM, "frame of %zu spheres is too large", cap);
  }
  void *q = realloc(*p, cap * elem);
  if (!q) {
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu spheres", cap);
  }
  *p = q;
  return GW_OK;
}

static gw_status column_reserve(gw_column *c, size_t cap)
{
  size_t w = (size_t)c->width;
  switch (c->type) {
    case GW_COL_REAL:
      return grow((void **)&c->real, cap, w * sizeof(double));
    case GW_COL_INT:
    case GW_COL_BOOL:
      return grow((void **)&c->integer, cap, w * sizeof(long long));
    case GW_COL_STR:
      return grow((void **)&c->str, cap, w * GW_STR_MAX);
  }
  return gw_error(GW_ERR_ARG, "column '%s' has an unknown type", c->name);
}

gw_status gw_frame_reserve(gw_frame *f, size_t n)
{
  if (n <= f->cap) {
    return GW_OK;
  }
  size_t cap = f->cap ? f->cap : 16;
  while (cap < n) {
    cap = cap > SIZE_MAX / 2 ? n : cap * 2;
  }
  gw_status st = grow((void **)&f->pos, cap, 3 * sizeof(double));
  if (st == GW_OK) {
    st = grow((void **)&f->id, cap, sizeof(long long));
  }
  for (int k = 0; st == GW_OK && k < f->ncol; k++) {
    st = column_reserve(&f->col[k], cap);
  }
  if (st == GW_OK) {
    f->cap = cap;
  }
  return st;
}

static void column_zero(gw_column *c, size_t from, size_t to)
{
  size_t w = (size_t)c->width;
  if (c->real) {
    memset(c->real + from * w, 0, (to - from) * w * sizeof(double));
  }
  if (c->integer) {
    memset(c->integer + from * w, 0, (to - from) * w * sizeof(long long));
  }
  if (c->str) {
    memset(c->str + from * w * GW_STR_MAX, 0, (to - from) * w * GW_STR_MAX);
  }
}

gw_status gw_frame_resize(gw_frame *f, size_t n)
{
  gw_status st = gw_frame_reserve(f, n);
  if (st != GW_OK) {
    return st;
  }
  for (size_t i = f->n; i < n; i++) {
    f->id[i] = (long long)i;
    f->pos[3 * i] = f->pos[3 * i + 1] = f->pos[3 * i + 2] = 0.0;
  }
  for (int k = 0; k < f->ncol && n > f->n; k++) {
    column_zero(&f->col[k], f->n, n);
  }
  f->n = n;
  return GW_OK;
}

void gw_frame_clear(gw_frame *f)
{
  for (int k = 0; k < f->ncol; k++) {
    column_release(&f->col[k]);
  }
  f->ncol = 0;
  f->n = 0;
  gw_meta_clear(&f->meta);
  memset(&f->box, 0, sizeof f->box);
  f->box.pbc[0] = f->box.pbc[1] = 1;
}

int gw_frame_find_column(const gw_frame *f, const char *name)
{
  for (int k = 0; k < f->ncol; k++) {
    if (strcmp(f->col[k].name, name) == 0) {
      return k;
    }
  }
  return -1;
}

gw_status gw_frame_check_column(const gw_frame *f, int ncol, const char *name, int width)
{
  if (ncol >= GW_MAX_COLUMNS) {
    return gw_error(GW_ERR_ARG, "more than %d per-sphere columns", GW_MAX_COLUMNS);
  }
  if (strlen(name) >= GW_KEY_MAX || width < 1 || width > 64) {
    return gw_error(GW_ERR_ARG, "bad column '%s' of width %d", name, width);
  }
  if (f && gw_frame_find_column(f, name) >= 0) {
    return gw_error(GW_ERR_ARG, "column '%s' appears twice", name);
  }
  return GW_OK;
}

int gw_frame_add_column(gw_frame *f, const char *name, gw_coltype type, int width)
{
  gw_status bad = gw_frame_check_column(f, f->ncol, name, width);
  if (bad != GW_OK) {
    return bad;
  }
  gw_column *c = &f->col[f->ncol];
  memset(c, 0, sizeof *c);
  strcpy(c->name, name);
  c->type = type;
  c->width = width;
  gw_status st = column_reserve(c, f->cap ? f->cap : 1);
  if (st != GW_OK) {
    column_release(c);
    return st;
  }
  column_zero(c, 0, f->cap ? f->cap : 1);
  return f->ncol++;
}

void gw_frame_remove_column(gw_frame *f, int k)
{
  if (k < 0 || k >= f->ncol) {
    return;
  }
  column_release(&f->col[k]);
  memmove(&f->col[k], &f->col[k + 1], (size_t)(f->ncol - k - 1) * sizeof f->col[0]);
  f->ncol--;
}

char *gw_column_str(gw_column *col, size_t i, int c)
{
  return col->str + (i * (size_t)col->width + (size_t)c) * GW_STR_MAX;
}

static gw_status column_copy(gw_column *d, const gw_column *s, size_t n)
{
  size_t w = (size_t)s->width;
  if (s->real) {
    memcpy(d->real, s->real, n * w * sizeof(double));
  }
  if (s->integer) {
    memcpy(d->integer, s->integer, n * w * sizeof(long long));
  }
  if (s->str) {
    memcpy(d->str, s->str, n * w * GW_STR_MAX);
  }
  return GW_OK;
}

gw_status gw_frame_copy(gw_frame *dst, const gw_frame *src)
{
  if (dst == src) {
    return GW_OK;
  }
  gw_frame_clear(dst);
  gw_status st = gw_frame_reserve(dst, src->n);
  for (int k = 0; st == GW_OK && k < src->ncol; k++) {
    int j = gw_frame_add_column(dst, src->col[k].name, src->col[k].type, src->col[k].width);
    st = j < 0 ? (gw_status)j : column_copy(&dst->col[j], &src->col[k], src->n);
  }
  if (st != GW_OK) {
    return st;
  }
  memcpy(dst->pos, src->pos, src->n * 3 * sizeof(double));
  memcpy(dst->id, src->id, src->n * sizeof(long long));
  dst->n = src->n;
  dst->box = src->box;
  gw_meta *m = &dst->meta;
  gw_kv *keep = m->extra;
  int keep_cap = m->extra_cap;
  *m = src->meta;
  m->extra = keep;
  m->extra_cap = keep_cap;
  m->nextra = 0;
  for (int i = 0; st == GW_OK && i < src->meta.nextra; i++) {
    st = gw_meta_set(m, src->meta.extra[i].key, src->meta.extra[i].value);
  }
  return st;
}

/* ---------------------------------------------------------------- metadata */

gw_status gw_meta_set(gw_meta *m, const char *key, const char *value)
{
  if (strlen(key) >= GW_KEY_MAX) {
    return gw_error(GW_ERR_ARG, "metadata key '%.20s...' is too long", key);
  }
  char *v = strdup(value);
  if (!v) {
    return gw_error(GW_ERR_NOMEM, "out of memory for metadata");
  }
  for (int i = 0; i < m->nextra; i++) {
    if (strcmp(m->extra[i].key, key) == 0) {
      free(m->extra[i].value);
      m->extra[i].value = v;
      return GW_OK;
    }
  }
  if (m->nextra == m->extra_cap) {
    int cap = m->extra_cap ? 2 * m->extra_cap : 8;
    gw_kv *e = realloc(m->extra, (size_t)cap * sizeof *e);
    if (!e) {
      free(v);
      return gw_error(GW_ERR_NOMEM, "out of memory for metadata");
    }
    m->extra = e;
    m->extra_cap = cap;
  }
  strcpy(m->extra[m->nextra].key, key);
  m->extra[m->nextra].value = v;
  m->nextra++;
  return GW_OK;
}

const char *gw_meta_get(const gw_meta *m, const char *key)
{
  for (int i = 0; i < m->nextra; i++) {
    if (strcmp(m->extra[i].key, key) == 0) {
      return m->extra[i].value;
    }
  }
  return NULL;
}

void gw_meta_clear(gw_meta *m)
{
  for (int i = 0; i < m->nextra; i++) {
    free(m->extra[i].value);
  }
  gw_kv *keep = m->extra;
  int cap = m->extra_cap;
  memset(m, 0, sizeof *m);
  m->extra = keep;
  m->extra_cap = cap;
}
