/* render/field.c -- per-sphere numbers to colour by: coordinates, ids, or any
 * column a frame carries (extended XYZ Properties such as q6, phi or class).
 * A name is resolved once (gw_field_resolve); the values then follow from the
 * resolved field alone.  Nothing is computed here: order fields come as
 * columns, added by the caller or by granwave analyze order --xyz-out. */
#include <stdio.h>
#include <string.h>

#include "gw_render.h"

/* coordinate axis of a field name, or -1 */
static int coord_axis(const char *name)
{
  if (!strcmp(name, "x")) {
    return 0;
  }
  if (!strcmp(name, "y")) {
    return 1;
  }
  return !strcmp(name, "z") || !strcmp(name, "height") ? 2 : -1;
}

/* how the values of column c, named name, are named as categories */
static gw_field_cats column_cats(const gw_column *c, const char *name)
{
  if (c->type == GW_COL_STR || c->type == GW_COL_REAL) {
    return c->type == GW_COL_STR ? GW_CATS_VALUE : GW_CATS_NONE;
  }
  if (!strcmp(name, "class") || !strcmp(name, "structure")) {
    return GW_CATS_CLASS;
  }
  if (c->type == GW_COL_BOOL) {
    return GW_CATS_VALUE;
  }
  if (!strcmp(name, "solid") || !strcmp(name, "surface")) {
    return GW_CATS_YESNO;
  }
  return !strcmp(name, "type") || !strcmp(name, "species") ? GW_CATS_VALUE : GW_CATS_NONE;
}

gw_status gw_field_resolve(const gw_frame *f, const char *name, gw_field *out)
{
  memset(out, 0, sizeof *out);
  int axis = coord_axis(name), col = gw_frame_find_column(f, name);
  if (axis >= 0) {
    out->kind = GW_FIELD_COORD;
    out->index = axis;
    return GW_OK;
  }
  if (!strcmp(name, "id")) {
    out->kind = GW_FIELD_ID;
    return GW_OK;
  }
  if (col >= 0) {
    out->kind = GW_FIELD_COLUMN;
    out->index = col;
    out->cats = column_cats(&f->col[col], name);
    return GW_OK;
  }
  char valid[512] = "x, y, z (height), id";
  size_t len = strlen(valid);
  for (int k = 0; k < f->ncol && len + GW_KEY_MAX + 3 < sizeof valid; k++) {
    len += (size_t)snprintf(valid + len, sizeof valid - len, ", %s", f->col[k].name);
  }
  /* the frame lacks it: a mismatch of command and data, exit 1 in render frame and strip alike */
  return gw_error(GW_ERR_RANGE,
                  "unknown colour field \"%s\" (this frame has: %s; order fields "
                  "such as q6, class or psi6 are added by granwave analyze order --xyz-out)",
                  name, valid);
}

/* number of category s in cats, adding it when new */
static gw_status category(gw_categories *cats, const char *s, double *out)
{
  for (int k = 0; k < cats->n; k++) {
    if (!strcmp(cats->name[k], s)) {
      *out = k;
      return GW_OK;
    }
  }
  int cap = (int)(sizeof cats->name / sizeof cats->name[0]);
  if (cats->n >= cap) {
    return gw_error(GW_ERR_RANGE, "more than %d categories (at \"%s\")", cap, s);
  }
  snprintf(cats->name[cats->n], GW_STR_MAX, "%s", s);
  *out = cats->n++;
  return GW_OK;
}

/* the category name of integer v of a field named as cats says */
static const char *int_name(gw_field_cats cats, long long v, char buf[32])
{
  if (cats == GW_CATS_CLASS && v >= 0 && v < GW_CLASS_COUNT) { /* core's numbering */
    return gw_class_label((int)v);
  }
  if (cats == GW_CATS_YESNO) {
    return v != 0 ? "yes" : "no";
  }
  snprintf(buf, 32, "%lld", v);
  return buf;
}

static gw_status column_values(const gw_column *c, gw_field_cats kind, size_t n,
                               gw_categories *cats, double *vals)
{
  gw_status st = GW_OK;
  double unused;
  for (int k = 0; kind == GW_CATS_CLASS && st == GW_OK && k < GW_CLASS_COUNT; k++) {
    st = category(cats, gw_class_label(k), &unused); /* all five, in this order, in the legend */
  }
  for (size_t i = 0; i < n && st == GW_OK; i++) {
    size_t at = i * (size_t)c->width; /* first component of a vector column */
    char buf[32];
    if (c->type == GW_COL_REAL) {
      vals[i] = c->real[at];
    } else if (c->type == GW_COL_STR) {
      st = category(cats, gw_column_str((gw_column *)c, i, 0), &vals[i]);
    } else if (kind != GW_CATS_NONE) {
      st = category(cats, int_name(kind, c->integer[at], buf), &vals[i]);
    } else {
      vals[i] = (double)c->integer[at];
    }
  }
  return st;
}

gw_status gw_field_values(const gw_frame *f, const gw_field *fd, gw_categories *cats, double *vals)
{
  if (fd->kind == GW_FIELD_COLUMN) {
    if (fd->index < 0 || fd->index >= f->ncol || (fd->cats != GW_CATS_NONE && !cats)) {
      return gw_error(GW_ERR_ARG, "colour field not resolved against this frame");
    }
    return column_values(&f->col[fd->index], fd->cats, f->n, cats, vals);
  }
  for (size_t i = 0; i < f->n; i++) {
    vals[i] = fd->kind == GW_FIELD_COORD ? f->pos[3 * i + fd->index] : (double)f->id[i];
  }
  return GW_OK;
}
