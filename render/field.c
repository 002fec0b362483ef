/* render/field.c -- per-sphere numbers to colour by: coordinates, ids, or any
 * column a frame carries (extended XYZ Properties such as q6, phi or class). */
#include <stdio.h>
#include <string.h>

#include "gw_render.h"
#ifdef GW_RENDER_HAVE_ORDER
#include "gw_order.h"
#endif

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

/* an order field (q6, q6w, class, phi, ...) the analysis can compute when the frame lacks it */
static int computable(const gw_frame *f, const char *name)
{
#ifdef GW_RENDER_HAVE_ORDER
  gw_order_field fd;
  return gw_frame_find_column(f, name) < 0 && gw_order_field_parse(name, &fd);
#else
  (void)f;
  (void)name;
  return 0;
#endif
}

gw_status gw_field_check(const gw_frame *f, const char *name)
{
  if (coord_axis(name) >= 0 || !strcmp(name, "id") || gw_frame_find_column(f, name) >= 0 ||
      computable(f, name)) {
    return GW_OK;
  }
  char valid[512] = "x, y, z (height), id";
  size_t len = strlen(valid);
  for (int k = 0; k < f->ncol && len + GW_KEY_MAX + 3 < sizeof valid; k++) {
    len += (size_t)snprintf(valid + len, sizeof valid - len, ", %s", f->col[k].name);
  }
  /* the frame lacks it: a mismatch of command and data, exit 1 in render frame and strip alike */
  return gw_error(GW_ERR_RANGE, "unknown colour field \"%s\" (this frame has: %s)", name, valid);
}

int gw_field_is_categorical(const gw_frame *f, const char *name)
{
  if (computable(f, name)) {
    return !strcmp(name, "class") || !strcmp(name, "solid") || !strcmp(name, "surface");
  }
  int k = gw_frame_find_column(f, name);
  if (k < 0) {
    return 0;
  }
  const gw_column *c = &f->col[k];
  if (c->type == GW_COL_STR || c->type == GW_COL_BOOL) {
    return 1;
  }
  return c->type == GW_COL_INT && (!strcmp(name, "class") || !strcmp(name, "structure") ||
                                   !strcmp(name, "type") || !strcmp(name, "species"));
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

static const char *const class_names[] = {"disordered", "fcc", "hcp", "bcc", "ico"};

#ifdef GW_RENDER_HAVE_ORDER
/* compute an order field with the analysis' defaults (12 nearest neighbours; Voronoi cells
 * only for the fields that need them) */
static gw_status computed_values(const gw_frame *f, const char *name, gw_categories *cats,
                                 double *vals)
{
  gw_order_plan plan;
  memset(&plan, 0, sizeof plan);
  gw_status st = gw_bond_mode_parse("12nn", &plan.bp);
  plan.vp = gw_voronoi_params_default();
  plan.sp = gw_solid_params_default();
  if (st == GW_OK) {
    st = gw_order_plan_add(&plan, name);
  }
  if (st != GW_OK) {
    return st;
  }
  gw_order_plan_finish(&plan, 0);
  gw_order_frame o;
  st = gw_order_frame_compute(&plan, f, &o);
  int classes = cats && plan.f[0].kind == GW_OF_CLASS;
  double unused;
  for (int k = 0; classes && st == GW_OK && k < 5; k++) {
    st = category(cats, class_names[k], &unused); /* all five, in this order, in the legend */
  }
  for (size_t i = 0; st == GW_OK && i < f->n; i++) {
    vals[i] = gw_order_field_value(&plan.f[0], &o, i);
    if (classes) {
      st = category(cats, class_names[(int)vals[i]], &vals[i]);
    } else if (cats && gw_field_is_categorical(f, name)) {
      st = category(cats, vals[i] != 0 ? "yes" : "no", &vals[i]);
    }
  }
  gw_order_frame_release(&o);
  return st;
}
#endif

gw_status gw_field_values(const gw_frame *f, const char *name, gw_categories *cats, double *vals)
{
  gw_status st = gw_field_check(f, name);
  if (st != GW_OK) {
    return st;
  }
#ifdef GW_RENDER_HAVE_ORDER
  if (computable(f, name)) {
    return computed_values(f, name, cats, vals);
  }
#endif
  int axis = coord_axis(name);
  if (axis >= 0 || !strcmp(name, "id")) {
    for (size_t i = 0; i < f->n; i++) {
      vals[i] = axis >= 0 ? f->pos[3 * i + axis] : (double)f->id[i];
    }
    return GW_OK;
  }
  gw_column *c = (gw_column *)&f->col[gw_frame_find_column(f, name)];
  /* integer categories are named, so a legend can list them: structure classes by the
   * analysis' numbering (order/gw_order.h: 0 disordered ... 4 ico), others by value */
  int int_cats = cats && c->type != GW_COL_REAL && c->type != GW_COL_STR &&
                 gw_field_is_categorical(f, name);
  int classes = int_cats && (!strcmp(name, "class") || !strcmp(name, "structure"));
  double unused;
  for (int k = 0; classes && st == GW_OK && k < 5; k++) {
    st = category(cats, class_names[k], &unused); /* all five, in this order, in the legend */
  }
  for (size_t i = 0; i < f->n && st == GW_OK; i++) {
    size_t at = i * (size_t)c->width; /* first component of a vector column */
    if (c->type == GW_COL_REAL) {
      vals[i] = c->real[at];
    } else if (c->type == GW_COL_STR) {
      st = category(cats, gw_column_str(c, i, 0), &vals[i]);
    } else if (int_cats) {
      long long v = c->integer[at];
      char buf[32];
      snprintf(buf, sizeof buf, "%lld", v);
      st = category(cats, classes && v >= 0 && v < 5 ? class_names[v] : buf, &vals[i]);
    } else {
      vals[i] = (double)c->integer[at];
    }
  }
  return st;
}
