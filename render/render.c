/* render/render.c -- one panel from sphere centres and colours: instances,
 * culling, ambient occlusion, then the GL passes of spheres.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

void gw_render_params_default(gw_render_params *p)
{
  memset(p, 0, sizeof *p);
  p->width = 400;
  p->height = 800;
  p->aa = 2;
  p->view = GW_VIEW_SIDE;
  p->fov = 30;
  p->elevation = 20;
  p->azimuth = 30;
  p->replicas[0] = p->replicas[1] = 1;
  p->ao = 1;
  p->ao_strength = 0.7;
  p->ao_range = 2.0;
  p->outline = 1;
  p->outline_px = 1.0;
  p->outline_jump = 0.25;
  p->background[0] = p->background[1] = p->background[2] = 1.0f;
  p->light[0] = -0.35f;
  p->light[1] = 0.5f;
  p->light[2] = 1.0f;
  p->ambient = 0.4;
  p->diffuse = 0.6;
  p->specular = 0.25;
  p->shininess = 40;
  p->cull = 1;
  p->radius = 0.5;
}

gw_status gw_renderer_alloc(gw_backend b, gw_renderer **out)
{
  gw_renderer *r = calloc(1, sizeof *r);
  if (!r) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a renderer");
  }
  gw_status st = gw_context_open(r, b);
  if (st == GW_OK) {
    st = gw_spheres_init(r);
  }
  if (st != GW_OK) {
    gw_renderer_free(r);
    return st;
  }
  *out = r;
  return GW_OK;
}

void gw_renderer_free(gw_renderer *r)
{
  if (!r) {
    return;
  }
  if (r->describe[0] && gw_context_current(r) == GW_OK) {
    gw_spheres_free(r);
  }
  gw_context_close(r);
  free(r);
}

const char *gw_renderer_describe(const gw_renderer *r)
{
  return r->describe;
}

const gw_render_stats *gw_renderer_stats(const gw_renderer *r)
{
  return &r->stats;
}

static gw_status check_params(const gw_render_params *p, const gw_box *box)
{
  if (p->width <= 0 || p->height <= 0 || p->width > 16384 || p->height > 16384) {
    return gw_error(GW_ERR_ARG, "image size %d x %d is not between 1 and 16384", p->width,
                    p->height);
  }
  if (p->aa < 1 || p->aa > 4) {
    return gw_error(GW_ERR_ARG, "antialiasing factor %d is not between 1 and 4", p->aa);
  }
  if (!(box->lx > 0 && box->ly > 0) || !(p->radius > 0)) {
    return gw_error(GW_ERR_ARG, "the box (%g x %g) and sphere radius (%g) must be positive",
                    box->lx, box->ly, p->radius);
  }
  return GW_OK;
}

/* the world extent to frame: the (replicated) box, base to top of the spheres */
static void extent(const gw_render_params *p, const gw_box *box, const gw_instance *inst, size_t n,
                   double lo[3], double hi[3])
{
  double r = p->radius, ztop = r, zlow = 0;
  for (size_t i = 0; i < n; i++) {
    ztop = fmax(ztop, inst[i].c[2] + inst[i].r);
    zlow = fmin(zlow, inst[i].c[2] - inst[i].r);
  }
  lo[0] = -r;
  lo[1] = -r;
  lo[2] = zlow;
  hi[0] = box->lx * (p->replicas[0] > 0 ? p->replicas[0] : 1) + r;
  hi[1] = box->ly * (p->replicas[1] > 0 ? p->replicas[1] : 1) + r;
  /* zmax frames the side view; the other views must still hold every sphere in depth */
  hi[2] = p->zmax > 0 && (p->view == GW_VIEW_SIDE || p->zmax > ztop) ? p->zmax : ztop;
  if (p->slab) { /* frame the slab's depth only */
    lo[1] = fmax(lo[1], p->slab_lo - r);
    hi[1] = fmin(hi[1], p->slab_hi + r);
  }
}

gw_status gw_render_spheres(gw_renderer *r, const gw_render_params *p, const gw_box *box, size_t n,
                            const double *pos, const float *rgb, gw_image *out)
{
  memset(out, 0, sizeof *out);
  gw_status st = check_params(p, box);
  if (st != GW_OK) {
    return st;
  }
  double t0 = gw_clock();
  gw_render_stats *s = &r->stats;
  memset(s, 0, sizeof *s);
  s->n_in = n;
  gw_instance *inst = NULL;
  size_t *src = NULL, *keep = NULL, ninst = 0;
  st = gw_instances_build(p, box, n, pos, rgb, &inst, &src, &ninst);
  if (st != GW_OK) {
    return st;
  }
  s->n_kept = ninst;
  double lo[3], hi[3];
  extent(p, box, inst, ninst, lo, hi);
  gw_camera cam;
  gw_camera_setup(&cam, p, lo, hi);
  s->window[0] = cam.x0;
  s->window[1] = cam.x1;
  s->window[2] = cam.y0;
  s->window[3] = cam.y1;
  keep = malloc((ninst ? ninst : 1) * sizeof *keep);
  if (!keep) {
    st = gw_error(GW_ERR_NOMEM, "out of memory for %zu sphere indices", ninst);
  }
  size_t nkeep = 0;
  if (st == GW_OK) {
    s->n_in_view = nkeep = gw_cull_view(&cam, p, inst, ninst, keep);
    s->n_drawn = nkeep = gw_cull_hidden(&cam, p, inst, keep, nkeep);
    s->t_cull = gw_clock() - t0;
    gw_box ext = *box;
    ext.lx *= p->replicas[0] > 0 ? p->replicas[0] : 1;
    ext.ly *= p->replicas[1] > 0 ? p->replicas[1] : 1;
    st = gw_ao_compute(p, &ext, inst, ninst, keep, nkeep);
    s->t_ao = gw_clock() - t0 - s->t_cull;
  }
  if (st == GW_OK) {
    st = gw_context_current(r);
  }
  if (st == GW_OK) {
    double t1 = gw_clock();
    st = gw_spheres_draw(r, p, &cam, inst, keep, nkeep, out);
    s->t_gl = gw_clock() - t1;
  }
  free(inst);
  free(src);
  free(keep);
  s->t_total = gw_clock() - t0;
  return st;
}
