/* bench/bench_sim.c -- shakes per second of the Barker-Mehta cycle, one core.
 *
 * usage: bench_sim [N,N,...] [A,A,...] [shakes] [delta]
 * For each N the lateral box grows as 10 sqrt(N/1300) so the bed keeps the height of the
 * seed's N = 1300 bed in a 10 x 10 box and the cost per particle-shake can be compared.
 * Beds are made by sequential deposition (fast) and relaxed by a few shakes at the
 * measured amplitude before timing.  Times are CPU seconds of this process, so a busy
 * shared machine inflates them less than wall time would.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/resource.h>

#include "gw_sim.h"
#include "bench_util.h"

/* Peak resident memory of this process so far, bytes (Linux reports kilobytes). */
static double peak_bytes(void)
{
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return 1024.0 * (double)ru.ru_maxrss;
}

int main(int argc, char **argv)
{
  double ns[8] = {1300, 10000}, as[8] = {0.05, 0.5, 1.0};
  int nn = argc > 1 ? bench_parse_list(argv[1], ns, 8) : 2;
  int na = argc > 2 ? bench_parse_list(argv[2], as, 8) : 3;
  int shakes = argc > 3 ? atoi(argv[3]) : 10;
  double delta = argc > 4 ? atof(argv[4]) : 0.02;
  printf("# bench_sim: delta %g, %d timed shakes per row, one core, CPU time\n", delta, shakes);
  printf("%8s %6s %7s %10s %12s %14s %8s %10s %9s %7s %7s %8s\n", "N", "A", "box", "shakes/s",
         "ms/shake", "us/particle-shake", "rounds", "adv/shake", "lockstep", "asleep", "idle",
         "phi");
  for (int a = 0; a < nn; a++) {
    gw_sim_params p;
    gw_sim_params_default(&p);
    p.n = (size_t)ns[a];
    p.box.lx = p.box.ly = 10 * sqrt(ns[a] / 1300.0);
    p.delta = delta;
    p.deposit = GW_RECOMP_SEQUENTIAL;
    for (int b = 0; b < na; b++) {
      gw_sim_state *s = NULL;
      if (gw_sim_deposit(&p, &s) != GW_OK) {
        fprintf(stderr, "deposit: %s\n", gw_error_message());
        return 1;
      }
      for (int w = 0; w < 3; w++) {
        gw_sim_shake(&p, s, as[b]);
      }
      long rounds = 0, moves = 0, lock = 0, slept = 0, idle = 0;
      clock_t c0 = clock();
      for (int k = 0; k < shakes; k++) {
        if (gw_sim_shake(&p, s, as[b]) != GW_OK) {
          fprintf(stderr, "shake: %s\n", gw_error_message());
          return 1;
        }
        rounds += s->last.rounds;
        moves += s->last.moves;
        lock += s->last.lockstep_moves;
        slept += s->last.slept_moves;
        idle += s->last.idle_moves;
      }
      double dt = (double)(clock() - c0) / CLOCKS_PER_SEC, Z;
      double phi = gw_sim_central_phi(s, &Z);
      double share = moves ? 1.0 / (double)moves : 0.0;
      printf("%8zu %6.3g %7.2f %10.2f %12.2f %14.3f %8.0f %10.0f %9.3f %7.3f %7.3f %8.4f\n", p.n,
             as[b], p.box.lx, shakes / dt, 1e3 * dt / shakes, 1e6 * dt / (shakes * (double)p.n),
             (double)rounds / shakes, (double)moves / shakes, (double)lock * share,
             (double)slept * share, (double)idle * share, phi);
      fflush(stdout);
      gw_sim_state_free(s);
    }
  }
  double nmax = 0;
  for (int a = 0; a < nn; a++) {
    nmax = fmax(nmax, ns[a]);
  }
  /* rows run in the order given, so with the largest N last this is its peak (the
   * program's own few MB included, which overstates small N) */
  printf("# peak resident memory %.1f MB: %.0f B per sphere of the largest N (%.0f)\n",
         peak_bytes() / 1e6, peak_bytes() / nmax, nmax);
  return 0;
}
