/* tests/gw_lattices.h -- packings for the Voronoi and order tests: close-packed stacks in any
 * stacking sequence ("ABC" fcc, "AB" hcp), a bcc lattice, random sequential addition of
 * hard spheres, and small perturbations. */
#ifndef GW_LATTICES_H
#define GW_LATTICES_H

#include <math.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "gw_core.h"

#define GW_CP_SPACING 0.816496580927726054 /* sqrt(2/3): close-packed layer spacing */

/* nlayer close-packed layers of nx x ny touching spheres (nx, ny even), stacked as the
 * letters of seq (A, B, C) repeat, in the commensurate nx x ny sqrt(3)/2 box, shifted by
 * (dx, dy); layer k at height 0.5 + k sqrt(2/3). */
static inline gw_frame *gw_lat_stack(const char *seq, int nlayer, int nx, int ny, double dx,
                                     double dy)
{
  gw_frame *f = gw_frame_alloc();
  const double rh = sqrt(3.0) / 2.0;
  gw_frame_resize(f, (size_t)nlayer * (size_t)nx * (size_t)ny);
  f->box.lx = nx;
  f->box.ly = ny * rh;
  f->box.lz = 1.0 + nlayer * GW_CP_SPACING;
  size_t i = 0, len = strlen(seq);
  for (int k = 0; k < nlayer; k++) {
    int s = seq[(size_t)k % len] - 'A';
    double ox = 0.5 * s + dx, oy = s * sqrt(3.0) / 6.0 + dy;
    for (int r = 0; r < ny; r++) {
      for (int c = 0; c < nx; c++, i++) {
        double p[3] = {c + 0.5 * (r % 2) + ox, r * rh + oy, 0.5 + k * GW_CP_SPACING};
        gw_box_wrap(&f->box, p);
        memcpy(f->pos + 3 * i, p, sizeof p);
      }
    }
  }
  return f;
}

/* A bcc lattice of cube edge a: m x m cells laterally, nz cells high, from z = z0. */
static inline gw_frame *gw_lat_bcc(int m, int nz, double a, double z0)
{
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, 2 * (size_t)m * (size_t)m * (size_t)nz);
  f->box.lx = f->box.ly = m * a;
  f->box.lz = z0 + nz * a;
  size_t i = 0;
  for (int k = 0; k < nz; k++)
    for (int r = 0; r < m; r++)
      for (int c = 0; c < m; c++)
        for (int b = 0; b < 2; b++, i++) {
          f->pos[3 * i] = (c + 0.5 * b) * a;
          f->pos[3 * i + 1] = (r + 0.5 * b) * a;
          f->pos[3 * i + 2] = z0 + (k + 0.5 * b) * a;
        }
  return f;
}

/* Add Gaussian noise of standard deviation sigma to every coordinate. */
static inline void gw_lat_noise(gw_frame *f, gsl_rng *rng, double sigma)
{
  for (size_t i = 0; i < 3 * f->n; i++) {
    // Box-Muller from two uniforms keeps this header free of gsl_randist
    double u = gsl_rng_uniform_pos(rng), v = gsl_rng_uniform(rng);
    f->pos[i] += sigma * sqrt(-2.0 * log(u)) * cos(2.0 * 3.14159265358979323846 * v);
  }
}

/* Random sequential addition of n non-overlapping unit spheres with centres in
 * [0, lx) x [0, ly) x [zlo, zhi), appended to f (brute-force overlap test); returns the
 * number placed within the trial budget. */
static inline size_t gw_lat_rsa(gw_frame *f, gsl_rng *rng, size_t n, double zlo, double zhi)
{
  size_t i0 = f->n, placed = 0;
  gw_frame_reserve(f, i0 + n);
  for (long trial = 0; placed < n && trial < 200L * (long)n; trial++) {
    double p[3] = {f->box.lx * gsl_rng_uniform(rng), f->box.ly * gsl_rng_uniform(rng),
                   zlo + (zhi - zlo) * gsl_rng_uniform(rng)};
    int ok = 1;
    for (size_t j = 0; ok && j < i0 + placed; j++) {
      double d[3];
      ok = gw_box_delta(&f->box, p, f->pos + 3 * j, d) >= 1.0;
    }
    if (ok) {
      gw_frame_resize(f, i0 + placed + 1);
      memcpy(f->pos + 3 * (i0 + placed), p, sizeof p);
      placed++;
    }
  }
  return placed;
}

#endif
