/* tests/gw_packings.h -- small packings built in the analysis tests (no simulator needed):
 * close-packed fcc stacks, ideal random gases and planted fronts. */
#ifndef GW_PACKINGS_H
#define GW_PACKINGS_H

#include <math.h>

#include <gsl/gsl_rng.h>

#include "gw_core.h"

#define GW_FCC_SPACING 0.816496580927726 /* sqrt(2/3): close-packed layer spacing */

/* nlayer close-packed (111) layers of 10 x 10 touching spheres, ABC-stacked, in the
 * 10 x 5 sqrt(3) box; layer k centred at 0.5 + k sqrt(2/3). */
static inline gw_frame *gw_pack_fcc(int nlayer)
{
  gw_frame *f = gw_frame_alloc();
  const double rh = sqrt(3.0) / 2.0;
  gw_frame_resize(f, (size_t)nlayer * 100);
  f->box.lx = 10.0;
  f->box.ly = 10.0 * rh;
  f->box.lz = 0.5 + nlayer * GW_FCC_SPACING;
  size_t i = 0;
  for (int k = 0; k < nlayer; k++) {
    // ABC offsets of a triangular lattice: (0,0), (1/2, sqrt3/6), (1, sqrt3/3)
    double ox = 0.5 * (k % 3), oy = (k % 3) * sqrt(3.0) / 6.0;
    for (int r = 0; r < 10; r++) {
      for (int c = 0; c < 10; c++, i++) {
        double p[3] = {c + 0.5 * (r % 2) + ox, r * rh + oy, 0.5 + k * GW_FCC_SPACING};
        gw_box_wrap(&f->box, p);
        f->pos[3 * i] = p[0];
        f->pos[3 * i + 1] = p[1];
        f->pos[3 * i + 2] = p[2];
      }
    }
  }
  return f;
}

/* Centres uniform in [0, lx) x [0, ly) x [zlo, zhi) (overlaps allowed: an ideal gas),
 * appended to f. */
static inline void gw_pack_gas_add(gw_frame *f, gsl_rng *rng, size_t n, double zlo, double zhi)
{
  size_t i0 = f->n;
  gw_frame_resize(f, i0 + n);
  for (size_t i = i0; i < i0 + n; i++) {
    f->pos[3 * i] = f->box.lx * gsl_rng_uniform(rng);
    f->pos[3 * i + 1] = f->box.ly * gsl_rng_uniform(rng);
    f->pos[3 * i + 2] = zlo + (zhi - zlo) * gsl_rng_uniform(rng);
  }
}

/* A planted front at height h: centre number density giving packing fraction phid below
 * h and phil from h to H (centres from 0.5 up), in an lx x ly box. */
static inline gw_frame *gw_pack_front(gsl_rng *rng, double lx, double ly, double h, double H,
                                      double phid, double phil)
{
  gw_frame *f = gw_frame_alloc();
  f->box.lx = lx;
  f->box.ly = ly;
  f->box.lz = H;
  double v = 3.14159265358979323846 / 6.0;
  size_t nd = (size_t)floor(phid * lx * ly * (h - 0.5) / v + 0.5);
  size_t nl = (size_t)floor(phil * lx * ly * (H - h) / v + 0.5);
  gw_pack_gas_add(f, rng, nd, 0.5, h);
  gw_pack_gas_add(f, rng, nl, h, H);
  return f;
}

#endif
