/* bench/bench_mc.c -- cost of one Monte Carlo trial move of stage (b), one core.
 *
 * usage: bench_mc [N,N,...] [A,A,...] [sweeps] [repeats] [deposit]
 *   defaults 1300,10000,100000  0.05,0.3,1  20  5  sequential (or cooperative)
 * For each N the lateral box grows as 10 sqrt(N/1300) (28 x 28 at 10^4, 89 x 89 at 10^5)
 * so every bed has the height of the seed's N = 1300 bed in 10 x 10.  Each bed is dilated
 * at A once; every repeat starts from that dilated bed (the generator runs on) and times
 * gw_sim_mc with `sweeps` sweeps.  Times are CPU time of this process; the table gives
 * the median of the repeats in ns per trial, the acceptance, and a hash of the positions
 * after the first repeat, so two builds can be checked for the same trajectory.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>

#include "gw_sim.h"
#include "bench_util.h"

enum { MAX_LIST = 8, MAX_REPEATS = 50 };

/* FNV-1a over the bytes of the positions: equal hashes, (almost surely) equal trajectories */
static uint64_t hash_positions(const gw_sim_state *s)
{
  const unsigned char *b = (const unsigned char *)s->pos;
  uint64_t h = 1469598103934665603ULL;
  for (size_t k = 0; k < 3 * s->n * sizeof *s->pos; k++) {
    h = (h ^ b[k]) * 1099511628211ULL;
  }
  return h;
}

/* The stage-(b) counters live here so a change of gw_sim_state touches one place. */
static void mc_counts(const gw_sim_state *s, long *tried, long *accepted)
{
  *tried = s->mc.tried;
  *accepted = s->mc.accepted;
}

/* Cost of one gw_rng_uniform, ns: a trial draws 3 to 5 (displacement, field, permutation). */
static double rng_ns(void)
{
  gw_rng *r = NULL;
  if (gw_rng_alloc("mt19937", 7, &r) != GW_OK) {
    return NAN;
  }
  volatile double sink = 0;
  long m = 2000000;
  double t0 = bench_cpu_seconds();
  for (long k = 0; k < m; k++) {
    sink += gw_rng_uniform(r);
  }
  double dt = bench_cpu_seconds() - t0;
  gw_rng_free(r);
  return 1e9 * dt / (double)m;
}

/* Time `repeats` runs of gw_sim_mc from the dilated bed in s; one table row. */
static int time_row(const gw_sim_params *p, gw_sim_state *s, double A, int repeats)
{
  size_t bytes = 3 * s->n * sizeof *s->pos;
  double *bed = malloc(bytes), t[MAX_REPEATS];
  if (!bed) {
    return 1;
  }
  memcpy(bed, s->pos, bytes);
  long tried = 0, acc = 0;
  uint64_t h = 0;
  for (int r = 0; r < repeats; r++) {
    memcpy(s->pos, bed, bytes);
    if (gw_sim_rebuild_cells(s) != GW_OK) {
      break;
    }
    double t0 = bench_cpu_seconds();
    gw_status st = gw_sim_mc(p, s, A);
    t[r] = bench_cpu_seconds() - t0;
    if (st != GW_OK) {
      fprintf(stderr, "bench_mc: %s\n", gw_error_message());
      free(bed);
      return 1;
    }
    mc_counts(s, &tried, &acc);
    h = r == 0 ? hash_positions(s) : h;
  }
  free(bed);
  double med = bench_median(t, repeats), lo = t[0], hi = t[repeats - 1];
  double per = 1e9 / (double)tried;
  printf("%8zu %6.3g %6.1f %7d %10ld %9.4f %10.1f %10.1f %10.1f  %016llx\n", s->n, A, p->box.lx,
         p->n_sweeps, tried, (double)acc / (double)tried, med * per, lo * per, hi * per,
         (unsigned long long)h);
  fflush(stdout);
  return 0;
}

int main(int argc, char **argv)
{
  double ns[MAX_LIST] = {1300, 10000, 100000}, as[MAX_LIST] = {0.05, 0.3, 1.0};
  int nn = argc > 1 ? bench_parse_list(argv[1], ns, MAX_LIST) : 3;
  int na = argc > 2 ? bench_parse_list(argv[2], as, MAX_LIST) : 3;
  int sweeps = argc > 3 ? atoi(argv[3]) : 20;
  int repeats = argc > 4 ? atoi(argv[4]) : 5;
  int coop = argc > 5 && strcmp(argv[5], "cooperative") == 0;
  repeats = repeats < 1 ? 1 : (repeats > MAX_REPEATS ? MAX_REPEATS : repeats);
  sweeps = sweeps < 1 ? 1 : sweeps;
  printf("# bench_mc: %d sweeps per run, median of %d runs, %s beds, one core, CPU time\n", sweeps,
         repeats, coop ? "cooperative" : "sequential");
  printf("# gw_rng_uniform: %.1f ns per call\n", rng_ns());
  printf("%8s %6s %6s %7s %10s %9s %10s %10s %10s  %-16s\n", "N", "A", "box", "sweeps", "trials",
         "accepted", "ns/trial", "min", "max", "positions hash");
  for (int a = 0; a < nn; a++) {
    gw_sim_params p;
    gw_sim_params_default(&p);
    p.n = (size_t)ns[a];
    p.box.lx = p.box.ly = round(10 * sqrt(ns[a] / 1300.0));
    p.mc_rule = GW_MC_FIXED; /* a fixed number of sweeps, so every row does the same work */
    p.n_sweeps = sweeps;
    p.deposit = coop ? GW_RECOMP_COOPERATIVE : GW_RECOMP_SEQUENTIAL;
    gw_sim_state *bed = NULL;
    if (gw_sim_deposit(&p, &bed) != GW_OK) {
      fprintf(stderr, "bench_mc: deposit: %s\n", gw_error_message());
      return 1;
    }
    for (int b = 0; b < na; b++) {
      gw_sim_state *s = NULL;
      /* a fresh copy of the bed per amplitude, so each row dilates the same packing */
      if (gw_sim_state_alloc(&p, bed->n, &s) != GW_OK) {
        fprintf(stderr, "bench_mc: %s\n", gw_error_message());
        return 1;
      }
      memcpy(s->pos, bed->pos, 3 * bed->n * sizeof *bed->pos);
      gw_sim_dilate(s, as[b]);
      int bad = time_row(&p, s, as[b], repeats);
      gw_sim_state_free(s);
      if (bad) {
        return 1;
      }
    }
    gw_sim_state_free(bed);
  }
  return 0;
}
