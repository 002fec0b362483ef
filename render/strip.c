/* render/strip.c -- a strip's panels from frames in memory to pictures.
 *
 * Each panel's colour field is resolved once against its frame (a coordinate,
 * the id, or a column the frame carries); panels colouring by the same field
 * share one range, and all panels share one viewing height, so a strip reads
 * as one figure.  A failure records which panel and which part failed
 * (fail_panel, fail_part), so the caller can name the setting behind it.
 *
 * Panels are drawn by two threads when there are two cores, each with its own
 * GL context, taking the next undrawn panel in turn: one panel's CPU passes
 * (culling, ambient occlusion: one thread each at this size) then run while
 * the other's GL pass rasterises, instead of leaving a core idle.  The
 * pictures do not depend on which context drew them.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "strip_internal.h"

/* record where st came from and pass it on */
static gw_status failed(gw_strip *s, gw_strip_part part, int panel, gw_status st)
{
  s->fail_part = part;
  s->fail_panel = panel;
  return st;
}

void gw_strip_init(gw_strip *s)
{
  memset(s, 0, sizeof *s);
  gw_render_params_default(&s->params);
  s->params.width = 300;
  s->params.height = 600;
  s->font_px = 18;
  s->colorbar = 1;
  s->fail_panel = -1;
}

gw_panel *gw_strip_add_panel(gw_strip *s)
{
  if (s->npanel >= GW_STRIP_MAX_PANELS) {
    return NULL;
  }
  gw_panel *p = &s->panel[s->npanel++];
  memset(p, 0, sizeof *p);
  snprintf(p->field, sizeof p->field, "z");
  p->view = s->params.view;
  return p;
}

gw_status gw_strip_check(gw_strip *s)
{
  s->fail_part = GW_STRIP_NOWHERE;
  s->fail_panel = -1;
  if (s->params.width <= 0 || s->params.height <= 0) {
    gw_status st =
        gw_error(GW_ERR_ARG, "panel size %d x %d is empty", s->params.width, s->params.height);
    return failed(s, GW_STRIP_SIZE, -1, st);
  }
  long long px = (long long)s->npanel * s->params.width * s->params.height;
  if (px > GW_STRIP_MAX_PIXELS) {
    gw_status st = gw_error(GW_ERR_ARG,
                            "%d panels of %d x %d pixels make %.0f M pixels, more "
                            "than a strip's limit of %lld M (one 16384 x 16384 panel)",
                            s->npanel, s->params.width, s->params.height, (double)px / 1048576.0,
                            GW_STRIP_MAX_PIXELS >> 20);
    return failed(s, GW_STRIP_SIZE, -1, st);
  }
  return GW_OK;
}

/* field values of every panel; categorical panels share one category table */
static gw_status field_values(gw_strip *s, gw_strip_data *d)
{
  for (int k = 0; k < s->npanel; k++) {
    gw_panel *p = &s->panel[k];
    const gw_frame *f = p->frame;
    gw_status st = gw_field_resolve(f, p->field, &d->field[k]);
    if (st != GW_OK) {
      return failed(s, GW_STRIP_FIELD, k, st);
    }
    if (!p->cmap_set) {
      p->cmap = d->field[k].cats != GW_CATS_NONE ? GW_CMAP_CATEGORICAL : GW_CMAP_VIRIDIS;
    }
    d->vals[k] = malloc((f->n ? f->n : 1) * sizeof *d->vals[k]);
    if (!d->vals[k]) {
      return gw_error(GW_ERR_NOMEM, "out of memory for %zu values", f->n);
    }
    st = gw_field_values(f, &d->field[k], &d->cats, d->vals[k]);
    if (st != GW_OK) {
      return failed(s, GW_STRIP_FIELD, k, st);
    }
  }
  return GW_OK;
}

/* ranges: given, or the min..max over all panels colouring by the same field */
static void ranges(gw_strip *s, gw_strip_data *d)
{
  for (int k = 0; k < s->npanel; k++) {
    gw_panel *p = &s->panel[k];
    if (p->range_set) {
      memcpy(p->used_range, p->range, sizeof p->range);
      continue;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (int j = 0; j < s->npanel; j++) {
      if (!strcmp(s->panel[j].field, p->field)) {
        for (size_t i = 0; i < s->panel[j].frame->n; i++) {
          lo = fmin(lo, d->vals[j][i]);
          hi = fmax(hi, d->vals[j][i]);
        }
      }
    }
    p->used_range[0] = isfinite(lo) ? lo : 0;
    p->used_range[1] = isfinite(hi) ? hi : 1;
  }
}

double gw_strip_view_height(const gw_strip *s)
{
  if (s->params.zmax > 0) {
    return s->params.zmax;
  }
  double top = 0;
  for (int k = 0; k < s->npanel; k++) {
    const gw_frame *f = s->panel[k].frame;
    for (size_t i = 0; i < f->n; i++) {
      top = fmax(top, f->pos[3 * i + 2] + s->params.radius);
    }
  }
  return top > 0 ? top : 1;
}

static gw_status render_panel(gw_renderer *r, gw_strip *s, gw_strip_data *d, int k,
                              const gw_render_params *base)
{
  gw_panel *p = &s->panel[k];
  const gw_frame *f = p->frame;
  gw_render_params prm = *base;
  prm.view = p->view;
  float *rgb = malloc((f->n ? f->n : 1) * 3 * sizeof *rgb);
  if (!rgb) {
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu colours", f->n);
  }
  gw_cmap_apply(p->cmap, &d->cats, p->used_range[0], p->used_range[1], f->n, d->vals[k], rgb);
  gw_status st = gw_render_spheres(r, &prm, &f->box, f->n, f->pos, rgb, &d->img[k]);
  free(rgb);
  p->stats = *gw_renderer_stats(r);
  return st;
}

/* the panel loop shared by the drawing threads */
typedef struct panel_job {
  gw_renderer *r; /* the caller's renderer, for the calling thread */
  gw_strip *s;
  gw_strip_data *d;
  const gw_render_params *base;
  atomic_int next; /* next panel to draw */
  gw_status st[GW_STRIP_MAX_PANELS];
  char msg[GW_STRIP_MAX_PANELS][1024]; /* errors are per thread: kept per panel */
} panel_job;

/* One share of the panels.  The caller's renderer is used on the calling thread (worker 0)
 * only, whichever share that thread takes: an EGL context current on one thread cannot be
 * made current on another. */
static void draw_share(void *arg, size_t item, int worker)
{
  panel_job *j = arg;
  (void)item;
  gw_renderer *own = NULL, *r = j->r;
  if (worker > 0 && gw_renderer_alloc(j->r->backend, &own) != GW_OK) {
    return; /* no second context: the other thread draws every panel */
  }
  r = worker > 0 ? own : r;
  for (int k; (k = atomic_fetch_add(&j->next, 1)) < j->s->npanel;) {
    j->st[k] = render_panel(r, j->s, j->d, k, j->base);
    if (j->st[k] != GW_OK) {
      snprintf(j->msg[k], sizeof j->msg[k], "%s", gw_error_message());
      atomic_store(&j->next, j->s->npanel); /* stop both threads */
    }
  }
  gw_renderer_free(own);
}

/* draw every panel on `threads` threads (0: two when there are two cores and panels) */
static gw_status draw_panels(gw_renderer *r, gw_strip *s, gw_strip_data *d,
                             const gw_render_params *base, int threads)
{
  panel_job *j = calloc(1, sizeof *j);
  if (!j) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a strip");
  }
  j->r = r;
  j->s = s;
  j->d = d;
  j->base = base;
  atomic_init(&j->next, 0);
  /* gw_parallel_threads of a large job: the cores, capped at 8 */
  int nt = threads > 0 ? threads : gw_parallel_threads(1 << 20) > 1 && s->npanel > 1 ? 2 : 1;
  nt = nt > 2 ? 2 : nt;
  gw_pool_run(nt, (size_t)nt, draw_share, j);
  gw_status st = GW_OK;
  for (int k = 0; k < s->npanel && st == GW_OK; k++) {
    if (j->st[k] != GW_OK) { /* the first failing panel, as one thread would report it */
      st = failed(s, GW_STRIP_DRAW, k, gw_error(j->st[k], "%s", j->msg[k]));
    }
  }
  free(j);
  return st;
}

static void free_data(gw_strip_data *d, int n)
{
  for (int k = 0; k < n; k++) {
    free(d->vals[k]);
    gw_image_free(&d->img[k]);
  }
  gw_font_free(d->font);
  free(d);
}

gw_status gw_strip_render(gw_renderer *r, gw_strip *s, gw_image *out)
{
  return gw_strip_render_threads(r, s, out, 0);
}

gw_status gw_strip_render_threads(gw_renderer *r, gw_strip *s, gw_image *out, int threads)
{
  memset(out, 0, sizeof *out);
  gw_status st = gw_strip_check(s);
  for (int k = 0; st == GW_OK && k < s->npanel; k++) {
    if (!s->panel[k].frame) {
      st = failed(s, GW_STRIP_DRAW, k, gw_error(GW_ERR_ARG, "panel %d has no frame", k));
    }
  }
  if (st != GW_OK) {
    return st;
  }
  gw_strip_data *d = calloc(1, sizeof *d);
  if (!d) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a strip");
  }
  st = gw_font_open(s->font, &d->font);
  if (st != GW_OK) {
    st = failed(s, GW_STRIP_FONT, -1, st);
  }
  if (st == GW_OK) {
    st = field_values(s, d);
  }
  if (st == GW_OK) {
    ranges(s, d);
    gw_render_params base = s->params;
    base.zmax = gw_strip_view_height(s);
    st = draw_panels(r, s, d, &base, threads);
  }
  if (st == GW_OK) {
    st = gw_strip_layout(s, d, out);
  }
  free_data(d, s->npanel);
  return st;
}
