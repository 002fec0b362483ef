/* render/cull.c -- which spheres reach GL: wrap, replicas, slab, cut-away,
 * the view volume, and spheres hidden behind the front layers.
 *
 * Hidden spheres (orthographic views, everything opaque).  Depth is sampled on
 * a grid of points in the eye (x, y) plane laid over GL's own sample
 * positions (the pixel centres of the supersampled target): one point at the
 * centre of each k x k block of samples, k = ceil(r / 24 h_s), so a disc
 * holds at most ~1800 points.  m = (k - 1) h_s / sqrt2 is the farthest any
 * sample lies from its block's point (0 when k = 1, where the points are the
 * samples), under 3% of r.  At aa 2 the target is multisampled, its samples
 * are not on that grid (h_s is half a pixel), and m = (k - 1/2) h_s / sqrt2
 * (spheres.c checks the sample positions it relies on); a sample takes the depth its sphere has at
 * the pixel's shading point, which lies in the same disc, so the argument
 * below holds as it stands.  Each sphere i writes its centre depth d_i into the
 * grid points within r - m of its centre, keeping the nearest.  A sphere j is dropped when every grid
 * point within r + m of its centre holds a value nearer than d_j - r, its own
 * nearest point.  That is conservative: a sample P inside j's disc has a grid
 * point g within m, so g lies in j's grown disc and holds some d_i from a
 * sphere i with |g - c_i| < r - m, hence |P - c_i| < r: P is inside i's disc,
 * where i's surface is nearer than d_i < d_j - r, nearer than any point of j.
 * So no sample of j can win the depth test and culling changes no pixel
 * (tested against culling off).  Points are covered by whichever sphere
 * reaches them, so gaps closed by several front spheres together count too.
 * The test of a sphere stops at the first open point, its centre first, so
 * visible spheres cost little; spheres are taken front to back (cull_batches),
 * so only the shown ones are written: one pass of <= 1800 points per hidden
 * sphere and two per shown one, less than drawing it on llvmpipe.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "internal.h"

gw_status gw_instances_build(const gw_render_params *p, const gw_box *box, size_t n,
                             const double *pos, const float *rgb, gw_instance **inst, size_t **src,
                             size_t *ninst)
{
  int nx = p->replicas[0] > 0 ? p->replicas[0] : 1, ny = p->replicas[1] > 0 ? p->replicas[1] : 1;
  size_t cap = n * (size_t)nx * (size_t)ny;
  gw_instance *v = malloc((cap ? cap : 1) * sizeof *v);
  size_t *s = malloc((cap ? cap : 1) * sizeof *s);
  if (!v || !s) {
    free(v);
    free(s);
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu sphere instances", cap);
  }
  size_t k = 0;
  for (size_t i = 0; i < n; i++) {
    double c[3] = {pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]};
    gw_box_wrap(box, c);
    for (int a = 0; a < nx; a++) {
      for (int b = 0; b < ny; b++) {
        double x = c[0] + a * box->lx, y = c[1] + b * box->ly;
        if ((p->slab && (y < p->slab_lo || y > p->slab_hi)) ||
            (p->cut && x > p->cut_x && y < p->cut_y)) {
          continue;
        }
        gw_instance *t = &v[k];
        t->c[0] = (float)x;
        t->c[1] = (float)y;
        t->c[2] = (float)c[2];
        t->r = (float)p->radius;
        for (int j = 0; j < 3; j++) {
          t->rgb[j] = rgb[3 * i + j];
          t->vis[j + 1] = 0;
        }
        t->rgb[3] = 1;
        t->vis[0] = 1;
        s[k++] = i;
      }
    }
  }
  *inst = v;
  *src = s;
  *ninst = k;
  return GW_OK;
}

/* eye-space centre of instance t */
static void eye_of(const gw_camera *cam, const gw_instance *t, double e[3])
{
  double w[3] = {t->c[0], t->c[1], t->c[2]};
  gw_camera_eye(cam, w, e);
}

/* true if a sphere at eye position e with radius r can show in the view volume */
static int in_view(const gw_camera *cam, const double e[3], double r)
{
  if (cam->ortho) {
    return e[0] + r >= cam->x0 && e[0] - r <= cam->x1 && e[1] + r >= cam->y0 && e[1] - r <= cam->y1;
  }
  double d = -e[2];
  if (d + r < cam->znear || d - r > cam->zfar || e[0] * e[0] + e[1] * e[1] + e[2] * e[2] <= r * r) {
    return 0; /* behind the near plane, past the far one, or around the camera */
  }
  /* the four side planes of the frustum: P[0][0] x / -z and P[1][1] y / -z within +-1 */
  double sx = cam->proj[0], sy = cam->proj[5];
  double nx = sqrt(sx * sx + 1), ny = sqrt(sy * sy + 1);
  return sx * e[0] - d <= r * nx && -sx * e[0] - d <= r * nx && sy * e[1] - d <= r * ny &&
         -sy * e[1] - d <= r * ny;
}

size_t gw_cull_view(const gw_camera *cam, const gw_render_params *p, const gw_instance *inst,
                    size_t n, size_t *keep)
{
  size_t k = 0;
  for (size_t i = 0; i < n; i++) {
    double e[3];
    eye_of(cam, &inst[i], e);
    if (!p->cull || in_view(cam, e, inst[i].r)) {
      keep[k++] = i;
    }
  }
  return k;
}

typedef struct occ_grid {
  int nx, ny;
  double x0, y0, h; /* position of point (0, 0) and spacing (eye units) */
  float *z;         /* nx x ny, nearest centre depth written there (FLT_MAX = none) */
} occ_grid;

/* grid points [i0, i1] x [j0, j1] within distance rr of (cx, cy), clipped to the grid */
static void span(const occ_grid *g, double cx, double cy, double rr, int *i0, int *i1, int *j0,
                 int *j1)
{
  *i0 = (int)ceil((cx - rr - g->x0) / g->h);
  *i1 = (int)floor((cx + rr - g->x0) / g->h);
  *j0 = (int)ceil((cy - rr - g->y0) / g->h);
  *j1 = (int)floor((cy + rr - g->y0) / g->h);
  *i0 = *i0 < 0 ? 0 : *i0;
  *j0 = *j0 < 0 ? 0 : *j0;
  *i1 = *i1 >= g->nx ? g->nx - 1 : *i1;
  *j1 = *j1 >= g->ny ? g->ny - 1 : *j1;
}

/* columns [*i0, *i1] of grid row j inside the disc (cx, cy, rr); 0 if the row misses it */
static int row_span(const occ_grid *g, double cx, double cy, double rr, int j, int *i0, int *i1)
{
  double dy = g->y0 + j * g->h - cy, w2 = rr * rr - dy * dy;
  if (w2 < 0) {
    return 0;
  }
  double w = sqrt(w2);
  int a = (int)ceil((cx - w - g->x0) / g->h), b = (int)floor((cx + w - g->x0) / g->h);
  *i0 = a < 0 ? 0 : a;
  *i1 = b >= g->nx ? g->nx - 1 : b;
  return *i0 <= *i1;
}

/* write depth d into the points of the shrunk disc (cx, cy, rr) */
static void cover(occ_grid *g, double cx, double cy, double rr, double d)
{
  int i0, i1, j0, j1;
  span(g, cx, cy, rr, &i0, &i1, &j0, &j1);
  float fd = (float)d;
  for (int j = j0; j <= j1; j++) {
    int a, b;
    if (!row_span(g, cx, cy, rr, j, &a, &b)) {
      continue;
    }
    float *row = g->z + (size_t)j * g->nx;
    for (int i = a; i <= b; i++) {
      row[i] = fd < row[i] ? fd : row[i];
    }
  }
}

/* true if every point of the grown disc (cx, cy, rr) holds a depth nearer than dnear */
static int hidden(const occ_grid *g, double cx, double cy, double rr, double dnear)
{
  /* a disc reaching past the grid is never hidden there: nothing was written outside */
  if (cx - rr < g->x0 || cy - rr < g->y0 || cx + rr > g->x0 + (g->nx - 1) * g->h ||
      cy + rr > g->y0 + (g->ny - 1) * g->h) {
    return 0;
  }
  int ic = (int)lround((cx - g->x0) / g->h), jc = (int)lround((cy - g->y0) / g->h);
  if (!(g->z[(size_t)jc * g->nx + ic] < dnear)) {
    return 0; /* the centre shows: most visible spheres stop here */
  }
  /* the float f nearest above dnear: for every float z, z < dnear exactly when z < f, so
   * the points compare as floats, four to a vector, with the same verdicts */
  float f = (float)dnear;
  f = (double)f < dnear ? nextafterf(f, INFINITY) : f;
  int i0, i1, j0, j1;
  span(g, cx, cy, rr, &i0, &i1, &j0, &j1);
  for (int j = j0; j <= j1; j++) {
    int a, b, open = 0;
    if (!row_span(g, cx, cy, rr, j, &a, &b)) {
      continue;
    }
    const float *row = g->z + (size_t)j * g->nx;
    for (int i = a; i <= b; i++) {
      open |= !(row[i] < f); /* no branch in the loop, so it vectorises */
    }
    if (open) {
      return 0;
    }
  }
  return 1;
}

/* a kept sphere by the depth of its centre, nearest first */
typedef struct by_depth {
  double d;
  size_t k;
} by_depth;

static int nearer(const void *a, const void *b)
{
  const by_depth *x = a, *y = b;
  return x->d < y->d ? -1 : x->d > y->d ? 1 : (x->k > y->k) - (x->k < y->k);
}

/* the shared state of the passes, split over threads */
typedef struct cull_job {
  occ_grid *g;
  const gw_camera *cam;
  const gw_instance *inst;
  const size_t *keep;
  size_t n;
  double *e;           /* n x 3 eye positions */
  unsigned char *show; /* n flags: 1 = keep */
  by_depth *order;     /* n spheres, nearest first */
  size_t b0, b1;       /* the batch order[b0, b1) */
  double margin;
} cull_job;

/* eye positions of this thread's share of spheres */
static void eye_share(void *arg, int t, int nt)
{
  cull_job *c = arg;
  for (size_t k = c->n * t / nt; k < c->n * (t + 1) / nt; k++) {
    eye_of(c->cam, &c->inst[c->keep[k]], c->e + 3 * k);
    c->order[k] = (by_depth){-c->e[3 * k + 2], k};
  }
}

/* write the batch's shown spheres into this thread's band of grid rows (no two threads
 * share a row) */
static void cover_share(void *arg, int t, int nt)
{
  cull_job *c = arg;
  occ_grid band = *c->g;
  int j0 = c->g->ny * t / nt, j1 = c->g->ny * (t + 1) / nt;
  band.y0 = c->g->y0 + j0 * c->g->h;
  band.ny = j1 - j0;
  band.z = c->g->z + (size_t)j0 * c->g->nx;
  for (size_t b = c->b0; b < c->b1; b++) {
    size_t k = c->order[b].k;
    const double *e = c->e + 3 * k;
    if (c->show[k]) {
      cover(&band, e[0], e[1], c->inst[c->keep[k]].r - c->margin, -e[2]);
    }
  }
}

/* test this thread's share of the batch against the grid of the spheres before it */
static void test_share(void *arg, int t, int nt)
{
  cull_job *c = arg;
  size_t n = c->b1 - c->b0;
  for (size_t b = c->b0 + n * t / nt; b < c->b0 + n * (t + 1) / nt; b++) {
    size_t k = c->order[b].k;
    const double *e = c->e + 3 * k;
    double r = c->inst[c->keep[k]].r;
    /* the 1e-4 keeps float depth ties on the visible side */
    c->show[k] = !hidden(c->g, e[0], e[1], r + c->margin, -e[2] - r - 1e-4);
  }
}

/* Front to back, in batches: a sphere j can only be hidden by points holding depths below
 * d_j - r_j, written by spheres nearer by more than r_j, so it is tested once every such
 * sphere is in the grid, and within a batch no deeper than the smallest radius no sphere
 * can hide another: a batch is tested (in parallel) before its shown spheres are written.
 * A hidden sphere need not be written at all: every point of its disc already holds a
 * nearer depth, so its write would change nothing.  The verdicts are those of testing
 * against the grid of all spheres, at a fraction of the writes (most spheres are hidden). */
static void cull_batches(cull_job *c, double rmin)
{
  qsort(c->order, c->n, sizeof *c->order, nearer);
  for (c->b0 = 0; c->b0 < c->n; c->b0 = c->b1) {
    for (c->b1 = c->b0 + 1; c->b1 < c->n && c->order[c->b1].d - c->order[c->b0].d <= rmin;) {
      c->b1++;
    }
    int nt = gw_parallel_threads(c->b1 - c->b0);
    gw_parallel(nt, test_share, c);
    gw_parallel(nt, cover_share, c);
  }
}

size_t gw_cull_hidden(const gw_camera *cam, const gw_render_params *p, const gw_instance *inst,
                      size_t *keep, size_t nkeep)
{
  if (!p->cull || !cam->ortho || nkeep < 64) {
    return nkeep;
  }
  occ_grid g;
  double hs = (cam->x1 - cam->x0) / ((double)p->width * p->aa);
  /* every sample while a radius spans at most 24 of them, then coarser: the margin m
   * stays below 3% of r, small enough to close the gaps between touching spheres of a
   * crystal face (which need m < 4% of r) */
  int stride = (int)ceil(p->radius / hs / 24);
  stride = stride < 1 ? 1 : stride;
  g.h = stride * hs;
  /* grid points at the centres of stride x stride blocks of samples: every sample is
   * within (stride - 1)/2 sample steps of one on each axis.  At aa 2 the target is 4x
   * multisampled (spheres.c) with the standard positions, each within 1/8 pixel (1/4
   * step) of the centre of a quarter of its pixel on each axis, so of a step's centre:
   * within (stride - 1)/2 + 1/4 steps of a point. */
  double off = p->aa == 2 ? stride - 0.5 : stride - 1;
  double margin = 0.70710678118654752 * off * hs + 1e-3 * hs; /* + float slack */
  g.x0 = cam->x0 + 0.5 * stride * hs;
  g.y0 = cam->y0 + 0.5 * stride * hs;
  double nx = ceil((cam->x1 - cam->x0) / g.h) + 2, ny = ceil((cam->y1 - cam->y0) / g.h) + 2;
  if (nx * ny > 6e7) {
    return nkeep; /* a grid this large costs more than it saves: draw everything */
  }
  g.nx = (int)nx;
  g.ny = (int)ny;
  size_t points = (size_t)g.nx * g.ny;
  g.z = malloc(points * sizeof *g.z);
  cull_job c = {.g = &g,
                .cam = cam,
                .inst = inst,
                .keep = keep,
                .n = nkeep,
                .e = malloc(nkeep * 3 * sizeof(double)),
                .show = malloc(nkeep),
                .order = malloc(nkeep * sizeof(by_depth)),
                .margin = margin};
  if (!g.z || !c.e || !c.show || !c.order) {
    free(g.z);
    free(c.e);
    free(c.show);
    free(c.order);
    return nkeep; /* no memory for the grid: drawing everything is still right */
  }
  for (size_t k = 0; k < points; k++) {
    g.z[k] = FLT_MAX;
  }
  double rmin = INFINITY;
  for (size_t k = 0; k < nkeep; k++) {
    rmin = fmin(rmin, inst[keep[k]].r);
  }
  gw_parallel(gw_parallel_threads(nkeep), eye_share, &c);
  cull_batches(&c, rmin);
  size_t m = 0;
  for (size_t k = 0; k < nkeep; k++) {
    if (c.show[k]) {
      keep[m++] = keep[k];
    }
  }
  free(g.z);
  free(c.e);
  free(c.show);
  free(c.order);
  return m;
}
