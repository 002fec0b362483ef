/* render/ao.c -- ambient occlusion per sphere, evaluated per pixel.
 *
 * Method: analytic sphere-to-point form factors, fitted per sphere to a
 * first-order spherical harmonic.  For a point on sphere i's surface with
 * outward normal n, a neighbour sphere j of radius r at distance q from that
 * point, seen at angle theta from n, blocks a fraction (r/q)^2 cos(theta) of
 * the cosine-weighted sky (the exact form factor of a sphere above the
 * horizon to a small patch).  The base plane z = 0 blocks (1 - n_z)/2 of it,
 * faded out with height.  Occlusion from all neighbours within ao_range
 * (centre distance) is summed and clamped, giving a
 * visibility v(n) at 32 Fibonacci directions n.  A least-squares fit
 * v(n) ~ a + b.n (a = mean v, b = 3 mean v n) is sent to the GPU with the
 * sphere, and the fragment shader evaluates it at each pixel's normal, so a
 * sphere darkens on the side where it touches its neighbours.
 *
 * Occluders are the spheres as drawn: all those left after the slab and
 * cut-away (a sliced-away sphere must not shade the cut face), at their drawn
 * (wrapped or replicated) places, and not their periodic images across the
 * box edge, which would darken the very face the side view looks at.  The fit
 * is only computed for the spheres that will be drawn.  This is not screen-space AO: its cost follows
 * the drawn spheres and their neighbour counts, not the pixels, and the result
 * does not depend on the view or the resolution.
 */
#include <math.h>
#include <stdlib.h>

#include "internal.h"

enum { NDIR = 32 };

/* NDIR directions spread evenly over the unit sphere (golden-angle spiral), one array
 * per component so the loops over directions vectorise */
typedef struct dirs {
  double x[NDIR], y[NDIR], z[NDIR];
} dirs;

static void fibonacci_dirs(dirs *d)
{
  const double golden = GW_PI * (3 - sqrt(5.0));
  for (int k = 0; k < NDIR; k++) {
    double z = 1 - (2.0 * k + 1) / NDIR, s = sqrt(1 - z * z), phi = golden * k;
    d->x[k] = s * cos(phi);
    d->y[k] = s * sin(phi);
    d->z[k] = z;
  }
}

/* fit visibility of one sphere at centre c (radius r) given its neighbours */
/* an occluding neighbour: offset from the centre and its weight r_j^2 x fade */
typedef struct occluder {
  double d[3], w;
} occluder;

/* the neighbours in nb that occlude in the drawn picture, into occ (nb->n room) */
static size_t occluders(const double *pos, size_t i, double range, const gw_nblist *nb,
                        const gw_instance *inst, occluder *occ)
{
  const double *c = pos + 3 * i;
  size_t k = 0;
  for (size_t m = 0; m < nb->n; m++) {
    const double *D = nb->d + 3 * m, *cj = pos + 3 * nb->idx[m];
    if (fabs(cj[0] - c[0] - D[0]) + fabs(cj[1] - c[1] - D[1]) > 1e-6) {
      continue; /* a neighbour only through the periodic boundary is drawn far away */
    }
    double fade = fmin(1, (range - sqrt(nb->r2[m])) / (0.5 * range)); /* smooth cut-off */
    double rj = inst[nb->idx[m]].r;
    if (fade > 0) {
      occ[k] = (occluder){{D[0], D[1], D[2]}, fade * rj * rj};
      k++;
    }
  }
  return k;
}

/* fit visibility of sphere i (radius r, centre height z) given its occluders.  Occluders
 * are the outer loop and the NDIR directions the inner one (vectorised: no branch, no
 * errno from sqrt, see CMakeLists.txt); each direction's sum still adds the base plane
 * and then the occluders in their order, so the sums are the same to the last bit. */
static void fit_one(const dirs *dr, double z, double r, double range, const occluder *occ,
                    size_t nocc, float vis[4])
{
  double sum[NDIR];
  for (int k = 0; k < NDIR; k++) {
    sum[k] = 0.5 * (1 - dr->z[k]) * fmax(0, 1 - (z + r * dr->z[k]) / range); /* the base plane */
  }
  for (size_t m = 0; m < nocc; m++) {
    const double *D = occ[m].d, w = occ[m].w;
    for (int k = 0; k < NDIR; k++) {
      double q[3] = {D[0] - r * dr->x[k], D[1] - r * dr->y[k], D[2] - r * dr->z[k]};
      double q2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
      double cosq = dr->x[k] * q[0] + dr->y[k] * q[1] + dr->z[k] * q[2]; /* |q| cos(theta) */
      double f = w * cosq / (q2 * sqrt(q2)); /* computed for every direction, kept for some */
      sum[k] += (cosq > 0) & (q2 > 1e-12) ? f : 0.0;
    }
  }
  double a = 0, b[3] = {0, 0, 0};
  for (int k = 0; k < NDIR; k++) {
    double v = sum[k] >= 1 ? 0 : 1 - sum[k];
    a += v;
    b[0] += v * dr->x[k];
    b[1] += v * dr->y[k];
    b[2] += v * dr->z[k];
  }
  vis[0] = (float)(a / NDIR);
  for (int j = 0; j < 3; j++) {
    vis[j + 1] = (float)(3 * b[j] / NDIR);
  }
}

/* the shared state of one AO computation, split over threads by drawn sphere */
typedef struct ao_job {
  const gw_cells *cells;
  const double *pos; /* n x 3 */
  gw_instance *inst;
  const size_t *keep;
  size_t nkeep;
  double range;
  dirs dirs;
  gw_status st[8]; /* per thread */
} ao_job;

static void ao_share(void *arg, int t, int nt)
{
  ao_job *a = arg;
  gw_nblist nb = {0};
  occluder *occ = NULL;
  size_t cap = 0;
  gw_status st = GW_OK;
  for (size_t k = a->nkeep * t / nt; st == GW_OK && k < a->nkeep * (t + 1) / nt; k++) {
    size_t i = a->keep[k];
    st = gw_cells_query(a->cells, a->pos + 3 * i, a->range, i, &nb);
    if (st == GW_OK && nb.n > cap) {
      occluder *o = realloc(occ, nb.n * sizeof *o);
      st = o ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory for AO");
      occ = o ? o : occ;
      cap = o ? nb.n : cap;
    }
    if (st == GW_OK) {
      size_t nocc = occluders(a->pos, i, a->range, &nb, a->inst, occ);
      fit_one(&a->dirs, a->pos[3 * i + 2], a->inst[i].r, a->range, occ, nocc, a->inst[i].vis);
    }
  }
  free(occ);
  gw_nblist_free(&nb);
  a->st[t] = st;
}

gw_status gw_ao_compute(const gw_render_params *p, const gw_box *box, gw_instance *inst, size_t n,
                        const size_t *keep, size_t nkeep)
{
  if (!p->ao || nkeep == 0) {
    return GW_OK;
  }
  double range = fmin(p->ao_range, 0.5 * fmin(box->lx, box->ly));
  double *pos = malloc(3 * n * sizeof *pos);
  gw_cells *cells = pos ? gw_cells_alloc_n(box, range, n) : NULL;
  gw_status st =
      pos ? (cells ? GW_OK : GW_ERR_NOMEM) : gw_error(GW_ERR_NOMEM, "out of memory for AO");
  for (size_t i = 0; st == GW_OK && i < n; i++) {
    for (int j = 0; j < 3; j++) {
      pos[3 * i + j] = inst[i].c[j];
    }
  }
  if (st == GW_OK) {
    st = gw_cells_build(cells, n, pos);
  }
  if (st == GW_OK) {
    ao_job a = {
        .cells = cells, .pos = pos, .inst = inst, .keep = keep, .nkeep = nkeep, .range = range};
    fibonacci_dirs(&a.dirs);
    int nt = gw_parallel_threads(nkeep * 8); /* each sphere is ~8 times a cull test's work */
    gw_parallel(nt, ao_share, &a);
    for (int t = 0; t < nt && st == GW_OK; t++) {
      st = a.st[t];
    }
  }
  gw_cells_free(cells);
  free(pos);
  return st;
}
