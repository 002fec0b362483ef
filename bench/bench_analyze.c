/* bench/bench_analyze.c -- benchmarks of gw_analyze: profile and bulk of a 10^6-sphere
 * frame, profile + bulk + front over a 1425-frame, 1300-sphere trajectory held in memory, and
 * the front height's error against layer thickness, realizations and run time.
 *
 * usage: bench_analyze [--quick]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "gw_analyze.h"

/* ideal-gas bed: packing fraction phid below h and phil above, n spheres in lx x ly */
static void planted(gw_frame *f, gsl_rng *rng, size_t n, double lx, double ly, double h,
                    double phid, double phil)
{
  double v = GW_PI / 6.0;
  size_t nd = (size_t)fmin((double)n, floor(phid * lx * ly * (h - 0.5) / v + 0.5));
  double top = h + (double)(n - nd) * v / (phil * lx * ly);
  gw_frame_resize(f, n);
  f->box.lx = lx;
  f->box.ly = ly;
  for (size_t i = 0; i < n; i++) {
    double lo = i < nd ? 0.5 : h, hi = i < nd ? h : top;
    f->pos[3 * i] = lx * gsl_rng_uniform(rng);
    f->pos[3 * i + 1] = ly * gsl_rng_uniform(rng);
    f->pos[3 * i + 2] = lo + (hi - lo) * gsl_rng_uniform(rng);
  }
}

/* best of k timings of profile and bulk on one big frame */
static void bench_big(gsl_rng *rng, int reps)
{
  gw_frame *f = gw_frame_alloc();
  planted(f, rng, 1000000, 100.0, 100.0, 40.0, 0.62, 0.55);
  gw_profile_params pp = gw_profile_params_default();
  gw_profile *pr;
  gw_profile_alloc(&pp, &pr);
  gw_bulk_params bp = gw_bulk_params_default();
  gw_bulk b;
  double tp = INFINITY, tb = INFINITY;
  for (int k = 0; k < reps; k++) {
    double t0 = gw_clock();
    gw_profile_compute(pr, f);
    double t1 = gw_clock();
    gw_bulk_compute(&bp, f, &b);
    double t2 = gw_clock();
    tp = fmin(tp, t1 - t0);
    tb = fmin(tb, t2 - t1);
  }
  printf("%-44s %10.4f s\n", "profile, 10^6 spheres, dz 0.5", tp);
  printf("%-44s %10.4f s\n", "bulk (Z, top, central phi), 10^6 spheres", tb);
  printf("%-44s %10.4f s   (target 0.2 s)\n", "profile + bulk, 10^6 spheres", tp + tb);
  gw_profile_free(pr);
  gw_frame_free(f);
}

/* profile + bulk + front on every frame of a 1425 x 1300 trajectory, plus speeds */
static void bench_trajectory(gsl_rng *rng)
{
  enum { FRAMES = 1425 };
  gw_frame *f = gw_frame_alloc();
  gw_profile_params pp = gw_profile_params_default();
  gw_profile *pr;
  gw_profile_alloc(&pp, &pr);
  gw_bulk_params bp = gw_bulk_params_default();
  gw_front_params fp = gw_front_params_default();
  static double t[FRAMES], h[FRAMES], e[FRAMES], v[FRAMES], ve[FRAMES];
  double z[512], tgen = 0.0, tana = 0.0;
  int ok = 0;
  for (int k = 0; k < FRAMES; k++) {
    double t0 = gw_clock();
    planted(f, rng, 1300, 10.0, 8.660254, 1.0 + 0.006 * k, 0.64, 0.50);
    double t1 = gw_clock();
    gw_bulk b;
    gw_bulk_compute(&bp, f, &b);
    gw_profile_compute(pr, f);
    for (size_t i = 0; i < pr->nlayer; i++)
      z[i] = gw_profile_zlo(pr, i) + 0.5 * pp.dz;
    gw_front fr;
    gw_front_find(&fp, pr->nlayer, z, pr->phi, NULL, 2.0 * b.Z, &fr);
    t[k] = k;
    h[k] = fr.fit_ok ? fr.fit.h : NAN;
    e[k] = fr.fit_ok ? fr.fit.h_err : NAN;
    ok += fr.fit_ok;
    tgen += t1 - t0;
    tana += gw_clock() - t1;
  }
  double t2 = gw_clock();
  gw_front_speed(FRAMES, t, h, e, 50.0, v, ve);
  tana += gw_clock() - t2;
  printf("%-44s %10.4f s   (target 2 s; %d/%d fronts fitted)\n",
         "profile+bulk+front+speed, 1425 x 1300", tana, ok, FRAMES);
  gw_profile_free(pr);
  gw_frame_free(f);
}

/* front error against dz and realizations: nt shakes of R realizations each */
static void bench_error(gsl_rng *rng, int nt)
{
  printf("\nfront height error against layer thickness dz and realizations R\n");
  printf("(ideal-gas beds of 1300 spheres in 10 x 8.66, phi 0.62 below a front at h, 0.55\n"
         " above; profiles averaged over R, fit weighted by their standard errors)\n");
  printf("%5s %4s %8s %10s %10s %8s %12s\n", "dz", "R", "fitted", "rms(h-h0)", "mean err",
         "pull sd", "ms per shake");
  const double dzs[] = {0.25, 0.5, 1.0};
  const int Rs[] = {1, 4, 16, 64};
  gw_frame *f = gw_frame_alloc();
  for (int a = 0; a < 3; a++) {
    for (int b = 0; b < 4; b++) {
      int R = Rs[b], fitted = 0;
      double ss = 0.0, se = 0.0, pull2 = 0.0, time = 0.0;
      for (int k = 0; k < nt; k++) {
        double h0 = 4.0 + 4.0 * gsl_rng_uniform(rng), t0 = gw_clock();
        gw_profile_params pp = gw_profile_params_default();
        pp.dz = dzs[a];
        pp.nfixed = (size_t)ceil(24.0 / pp.dz);
        gw_profile *pr;
        gw_profile_alloc(&pp, &pr);
        gw_ensemble *ens;
        gw_ensemble_alloc((int)pp.nfixed + 1, &ens);
        double y[200], z[200], s[200];
        for (int r = 0; r < R; r++) {
          double t1 = gw_clock();
          planted(f, rng, 1300, 10.0, 8.660254, h0, 0.62, 0.55);
          t0 += gw_clock() - t1; // do not count making the bed
          gw_bulk bk;
          gw_bulk_params bp = gw_bulk_params_default();
          gw_bulk_compute(&bp, f, &bk);
          gw_profile_compute(pr, f);
          y[0] = bk.Z;
          memcpy(y + 1, pr->phi, pp.nfixed * sizeof *y);
          gw_ensemble_add(ens, 0, y, NULL);
        }
        for (size_t i = 0; i < pp.nfixed; i++) {
          z[i] = gw_profile_zlo(pr, i) + 0.5 * pp.dz;
          y[i] = gw_ensemble_mean(ens, 0, (int)i + 1);
          s[i] = gw_ensemble_stderr(ens, 0, (int)i + 1);
          s[i] = isfinite(s[i]) && s[i] > 0.0 ? s[i] : 1e-3;
        }
        gw_front_params fp = gw_front_params_default();
        gw_front fr;
        gw_front_find(&fp, pp.nfixed, z, y, R > 1 ? s : NULL, 2.0 * gw_ensemble_mean(ens, 0, 0),
                      &fr);
        time += gw_clock() - t0;
        if (fr.fit_ok) {
          double d = fr.fit.h - h0;
          fitted++;
          ss += d * d;
          se += fr.fit.h_err;
          pull2 += d * d / (fr.fit.h_err * fr.fit.h_err);
        }
        gw_ensemble_free(ens);
        gw_profile_free(pr);
      }
      printf("%5.2f %4d %4d/%-3d %10.3f %10.3f %8.2f %12.3f\n", dzs[a], R, fitted, nt,
             fitted ? sqrt(ss / fitted) : NAN, fitted ? se / fitted : NAN,
             fitted ? sqrt(pull2 / fitted) : NAN, 1e3 * time / nt);
    }
  }
  gw_frame_free(f);
}

int main(int argc, char **argv)
{
  int quick = argc > 1 && !strcmp(argv[1], "--quick");
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 2026);
  printf("granwave %s: analysis benchmarks (one core)\n\n", gw_version());
  bench_big(rng, quick ? 1 : 5);
  bench_trajectory(rng);
  bench_error(rng, quick ? 20 : 100);
  gsl_rng_free(rng);
  return 0;
}
