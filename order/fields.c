/* order/fields.c -- per-sphere order fields by name (q6, q6bar, q6w, class, phi, psi6,
 * ...): a plan of what a list of fields needs (cells, bonds, q_lm, solid bonds, layers),
 * computed once per frame.  Used by `granwave analyze order` and, for colour fields a frame
 * lacks, `granwave render` (cli/cmd_render.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gw_order.h"

/* parse one field name into f */
int gw_order_field_parse(const char *s, gw_order_field *f)
{
  static const struct {
    const char *name;
    gw_order_kind kind;
  } fixed[] = {{"class", GW_OF_CLASS}, {"solid", GW_OF_SOLID},  {"bonds", GW_OF_BONDS},
               {"phi", GW_OF_PHI},     {"surface", GW_OF_SURF}, {"psi4", GW_OF_PSI},
               {"psi6", GW_OF_PSI}};
  snprintf(f->name, sizeof f->name, "%s", s);
  for (size_t k = 0; k < sizeof fixed / sizeof fixed[0]; k++)
    if (!strcmp(s, fixed[k].name)) {
      f->kind = fixed[k].kind;
      f->l = f->kind == GW_OF_PSI ? s[3] - '0' : 6;
      return 1;
    }
  if ((s[0] != 'q' && s[0] != 'w') || s[1] < '0' || s[1] > '9')
    return 0;
  char *end;
  long l = strtol(s + 1, &end, 10);
  int w = s[0] == 'w';
  if (l < GW_LMIN || l > GW_LMAX)
    return 0;
  f->l = (int)l;
  if (!*end)
    f->kind = w ? GW_OF_W : GW_OF_Q;
  else if (!strcmp(end, "bar"))
    f->kind = w ? GW_OF_WBAR : GW_OF_QBAR;
  else if (!strcmp(end, "w"))
    f->kind = w ? GW_OF_WW : GW_OF_QW;
  else
    return 0;
  return 1;
}

/* finish the plan: classes need q4, q6, w4, w6 and solid bonds; cells if anything uses them */
void gw_order_plan_finish(gw_order_plan *p, int layers_or_summary)
{
  p->need_class |= layers_or_summary;
  p->need_layers |= layers_or_summary;
  p->need_solid |= p->need_class;
  if (p->need_solid)
    p->lmode |= 1u << 6;
  if (p->need_class)
    p->lmode |= (1u << 4) | (1u << 6);
  p->need_vor |= gw_bond_needs_voronoi(&p->bp) || p->lw != 0;
}

void gw_order_frame_release(gw_order_frame *o)
{
  gw_voronoi_free(o->vor);
  if (o->bw != o->b)
    gw_bonds_free(o->bw);
  gw_bonds_free(o->b);
  for (int l = 0; l <= GW_LMAX; l++) {
    if (o->qw[l] != o->q[l])
      gw_qlm_free(o->qw[l]);
    gw_qlm_free(o->q[l]);
    gw_qlm_free(o->qbar[l]);
  }
  free(o->xi);
  free(o->solid);
  free(o->cls);
  gw_layer_order_free(o->lay);
  memset(o, 0, sizeof *o);
}

gw_status gw_order_frame_summary(const gw_order_plan *p, const gw_frame *f, const gw_order_frame *o,
                                 gw_order_summary *s)
{
  const int *skip = o->vor ? o->vor->surface : NULL;
  int *mask = malloc((f->n ? f->n : 1) * sizeof *mask);
  if (!mask)
    return gw_error(GW_ERR_NOMEM, "out of memory for a summary of %zu spheres", f->n);
  size_t cnt[GW_NCLASS] = {0};
  s->n = 0;
  for (size_t i = 0; i < f->n; i++) {
    mask[i] = !(skip && skip[i]);
    s->n += (size_t)mask[i];
    if (o->cls)
      cnt[o->cls[i]] += (size_t)mask[i];
  }
  for (int l = GW_LMIN; l <= GW_LMAX; l++) {
    s->Q[l] = s->W[l] = NAN;
    if (p->lmode & (1u << l))
      gw_qlm_global(o->q[l], mask, &s->Q[l], &s->W[l]);
  }
  for (int c = 0; c < GW_NCLASS; c++)
    s->frac[c] = s->n && o->cls ? (double)cnt[c] / (double)s->n : NAN;
  free(mask);
  return GW_OK;
}

/* q_lm of every l in mask from bonds b into q[l] */
static gw_status qlm_set(const gw_bonds *b, unsigned mask, gw_qlm **q)
{
  int ls[GW_LMAX + 1], nl = 0;
  gw_qlm *out[GW_LMAX + 1];
  for (int l = GW_LMIN; l <= GW_LMAX; l++)
    if (mask & (1u << l))
      ls[nl++] = l;
  if (nl == 0)
    return GW_OK;
  gw_status st = gw_qlm_compute(b, nl, ls, out);
  for (int k = 0; st == GW_OK && k < nl; k++)
    q[ls[k]] = out[k];
  return st;
}

/* solid bonds and classes */
static gw_status frame_classes(const gw_order_plan *p, size_t n, gw_order_frame *o)
{
  o->xi = malloc((n ? n : 1) * sizeof *o->xi);
  o->solid = malloc((n ? n : 1) * sizeof *o->solid);
  o->cls = malloc((n ? n : 1) * sizeof *o->cls);
  if (!o->xi || !o->solid || !o->cls)
    return gw_error(GW_ERR_NOMEM, "out of memory for the classes of %zu spheres", n);
  gw_status st = gw_solid_bonds(&p->sp, o->q[6], o->b, o->xi, o->solid);
  for (size_t i = 0; st == GW_OK && i < n; i++) {
    o->cls[i] = GW_CLASS_DISORDERED;
    if (p->need_class && o->solid[i])
      o->cls[i] = (int)gw_class_nearest(p->bp.mode, gw_qlm_ql(o->q[4], i), gw_qlm_ql(o->q[6], i),
                                        gw_qlm_wl(o->q[4], i), gw_qlm_wl(o->q[6], i));
  }
  return st;
}

/* everything the plan asks for, for one frame */
gw_status gw_order_frame_compute(const gw_order_plan *p, const gw_frame *f, gw_order_frame *o)
{
  memset(o, 0, sizeof *o);
  gw_status st = GW_OK;
  if (p->need_vor)
    st = gw_voronoi_compute(&p->vp, f, &o->vor);
  if (st == GW_OK && p->lmode)
    st = gw_bonds_build(&p->bp, f, o->vor, &o->b);
  if (st == GW_OK)
    st = qlm_set(o->b, p->lmode, o->q);
  for (int l = GW_LMIN; st == GW_OK && l <= GW_LMAX; l++)
    if (p->lbar & (1u << l))
      st = gw_qlm_average(o->q[l], o->b, &o->qbar[l]);
  if (st == GW_OK && p->lw) {
    gw_bond_params wp = p->bp;
    wp.mode = GW_NB_VORONOI_WEIGHTED;
    if (p->bp.mode == GW_NB_VORONOI_WEIGHTED && o->b) {
      o->bw = o->b;
      for (int l = GW_LMIN; l <= GW_LMAX; l++)
        o->qw[l] = (p->lw & (1u << l)) ? o->q[l] : NULL;
      // any weighted l not computed with the mode's bonds yet
      unsigned rest = p->lw & ~p->lmode;
      gw_qlm *tmp[GW_LMAX + 1] = {0};
      st = qlm_set(o->bw, rest, tmp);
      for (int l = 0; l <= GW_LMAX; l++)
        if (tmp[l])
          o->qw[l] = tmp[l];
    } else {
      st = gw_bonds_build(&wp, f, o->vor, &o->bw);
      if (st == GW_OK)
        st = qlm_set(o->bw, p->lw, o->qw);
    }
  }
  if (st == GW_OK && p->need_solid)
    st = frame_classes(p, f->n, o);
  // surface cells (when cells exist) are left out of the layer statistics, as elsewhere
  if (st == GW_OK && p->need_layers)
    st = gw_layer_order_compute(&p->lop, f, p->need_solid ? o->solid : NULL,
                                p->need_class ? o->cls : NULL, o->vor ? o->vor->surface : NULL,
                                &o->lay);
  return st;
}

/* value of field k for sphere i (class as its integer) */
double gw_order_field_value(const gw_order_field *fd, const gw_order_frame *o, size_t i)
{
  switch (fd->kind) {
    case GW_OF_Q:
      return gw_qlm_ql(o->q[fd->l], i);
    case GW_OF_W:
      return gw_qlm_wl(o->q[fd->l], i);
    case GW_OF_QBAR:
      return gw_qlm_ql(o->qbar[fd->l], i);
    case GW_OF_WBAR:
      return gw_qlm_wl(o->qbar[fd->l], i);
    case GW_OF_QW:
      return gw_qlm_ql(o->qw[fd->l], i);
    case GW_OF_WW:
      return gw_qlm_wl(o->qw[fd->l], i);
    case GW_OF_CLASS:
      return o->cls[i];
    case GW_OF_SOLID:
      return o->solid[i];
    case GW_OF_BONDS:
      return o->xi[i];
    case GW_OF_PHI:
      return o->vor->phi[i];
    case GW_OF_SURF:
      return o->vor->surface[i];
    case GW_OF_PSI:
      return fd->l == 4 ? o->lay->psi4[i] : o->lay->psi6[i];
  }
  return NAN;
}

gw_status gw_order_plan_add(gw_order_plan *p, const char *list)
{
  char buf[1024];
  snprintf(buf, sizeof buf, "%s", list);
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    if (p->nf == GW_ORDER_MAX_FIELDS)
      return gw_error(GW_ERR_ARG, "more than %d fields", GW_ORDER_MAX_FIELDS);
    gw_order_field *f = &p->f[p->nf++];
    if (!gw_order_field_parse(tok, f))
      return gw_error(GW_ERR_ARG,
                      "unknown field '%s' (want q<l>, w<l>, q<l>bar, w<l>bar, "
                      "q<l>w, w<l>w with l = 2..12, class, solid, bonds, phi, "
                      "surface, psi4, psi6)",
                      tok);
    unsigned bit = 1u << f->l;
    switch (f->kind) {
      case GW_OF_Q:
      case GW_OF_W:
        p->lmode |= bit;
        break;
      case GW_OF_QBAR:
      case GW_OF_WBAR:
        p->lmode |= bit;
        p->lbar |= bit;
        break;
      case GW_OF_QW:
      case GW_OF_WW:
        p->lw |= bit;
        break;
      case GW_OF_CLASS:
        p->need_class = 1;
        break;
      case GW_OF_SOLID:
      case GW_OF_BONDS:
        p->need_solid = 1;
        break;
      case GW_OF_PHI:
      case GW_OF_SURF:
        p->need_vor = 1;
        break;
      case GW_OF_PSI:
        p->need_layers = 1;
        break;
    }
  }
  return p->nf == 0 ? gw_error(GW_ERR_ARG, "the field list is empty") : GW_OK;
}

/* the plan's fields as columns of f, as --xyz-out writes them */
gw_status gw_order_frame_columns(const gw_order_plan *p, const gw_order_frame *o, gw_frame *f)
{
  for (int k = 0; k < p->nf; k++) {
    const gw_order_field *fd = &p->f[k];
    int integer = fd->kind == GW_OF_CLASS || fd->kind == GW_OF_SOLID || fd->kind == GW_OF_BONDS ||
                  fd->kind == GW_OF_SURF;
    int old = gw_frame_find_column(f, fd->name);
    if (old >= 0)
      gw_frame_remove_column(f, old);
    int col = gw_frame_add_column(f, fd->name, integer ? GW_COL_INT : GW_COL_REAL, 1);
    if (col < 0)
      return (gw_status)col;
    for (size_t i = 0; i < f->n; i++) {
      double x = gw_order_field_value(fd, o, i);
      if (integer)
        f->col[col].integer[i] = (long long)x;
      else
        f->col[col].real[i] = x;
    }
  }
  return GW_OK;
}
