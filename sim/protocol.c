/* sim/protocol.c -- amplitude schedules (constant, annealed ramps) and the run loop that
 * shakes, writes frames and the per-shake log, and checkpoints. */
#include <math.h>
#include <string.h>

#include "gw_sim.h"

gw_status gw_schedule_constant(gw_schedule *s, double A, long long shakes)
{
  memset(s, 0, sizeof *s);
  if (!(A >= 0) || !isfinite(A)) {
    return gw_error(GW_ERR_ARG, "amplitude A = %g must be finite and >= 0", A);
  }
  if (shakes < 0 || shakes > GW_MAX_SHAKES) {
    return gw_error(GW_ERR_ARG, "number of shakes %lld must be in [0, %lld]", shakes,
                    GW_MAX_SHAKES);
  }
  s->nends = 1;
  s->ends[0] = A;
  s->total = shakes;
  return GW_OK;
}

gw_status gw_schedule_ramps(gw_schedule *s, const double *ends, int nends, double step)
{
  memset(s, 0, sizeof *s);
  if (nends < 2 || nends > GW_MAX_RAMP_ENDS) {
    return gw_error(GW_ERR_ARG, "a ramp needs 2 to %d end points, not %d", GW_MAX_RAMP_ENDS, nends);
  }
  if (!(step > 0) || !isfinite(step)) {
    return gw_error(GW_ERR_ARG, "ramp step %g must be positive", step);
  }
  for (int k = 0; k < nends; k++) {
    if (!(ends[k] >= 0) || !isfinite(ends[k])) {
      return gw_error(GW_ERR_ARG, "ramp end point %g must be finite and >= 0", ends[k]);
    }
    s->ends[k] = ends[k];
  }
  double implied = 0;
  for (int k = 0; k + 1 < nends; k++) {
    implied += fabs(ends[k + 1] - ends[k]) / step;
  }
  if (!(implied <= (double)GW_MAX_SHAKES)) { /* checked before any count becomes an integer */
    return gw_error(GW_ERR_ARG, "ramp step %g implies %.3g shakes, more than the limit of %lld",
                    step, implied, GW_MAX_SHAKES);
  }
  for (int k = 0; k + 1 < nends; k++) {
    double steps = fabs(ends[k + 1] - ends[k]) / step;
    double whole = floor(steps + 0.5);
    if (whole < 1 || fabs(steps - whole) > 1e-6 * (whole > 1 ? whole : 1)) {
      return gw_error(GW_ERR_ARG, "ramp %g -> %g is not a whole, non-zero number of steps of %g",
                      ends[k], ends[k + 1], step);
    }
    s->seg[k] = (long long)whole;
    s->total += s->seg[k];
  }
  s->nends = nends;
  s->step = step;
  return GW_OK;
}

gw_status gw_schedule_check_at(const gw_schedule *s, const double *at, int nat)
{
  double lo = s->ends[0], hi = s->ends[0];
  for (int k = 1; k < s->nends; k++) {
    lo = fmin(lo, s->ends[k]);
    hi = fmax(hi, s->ends[k]);
  }
  for (int a = 0; a < nat; a++) {
    if (at[a] < lo - 0.5 * s->step || at[a] > hi + 0.5 * s->step) {
      return gw_error(GW_ERR_ARG, "--at %g lies outside the ramps' range [%g, %g]", at[a], lo, hi);
    }
  }
  return GW_OK;
}

/* Round to 1e-9 so printed amplitudes read as 0.072, not 0.07200000000000001. */
static double tidy(double a)
{
  return floor(a * 1e9 + 0.5) / 1e9;
}

/* The ramp that shake t lies on (ramps needs >= 2 ends), its first shake t0 and direction. */
static int ramp_of(const gw_schedule *s, long long t, long long *t0, double *sgn)
{
  int k = 0;
  *t0 = 0;
  while (k + 2 < s->nends && t > *t0 + s->seg[k]) {
    *t0 += s->seg[k];
    k++;
  }
  *sgn = s->ends[k + 1] >= s->ends[k] ? 1 : -1;
  return k;
}

double gw_schedule_at(const gw_schedule *s, long long t, int *ramp, const char **branch,
                      const char **dir)
{
  if (s->nends < 2) {
    *ramp = -1;
    *branch = *dir = "";
    return s->ends[0];
  }
  long long t0;
  double sgn;
  int k = ramp_of(s, t, &t0, &sgn);
  *ramp = k;
  *dir = sgn > 0 ? "up" : "down";
  *branch = k == 0 && sgn > 0 ? "irreversible" : "reversible";
  long long j = t - t0;
  if (j >= s->seg[k]) {
    return s->ends[k + 1];
  }
  return tidy(s->ends[k] + sgn * s->step * (double)j);
}

/* Is shake t one at which a frame is due (every k, or the shake of a ramp nearest an --at)? */
static int frame_due(const gw_run *r, long long t)
{
  if (r->every > 0 && t % r->every == 0) {
    return 1;
  }
  const gw_schedule *s = &r->sched;
  if (s->nends < 2 || t == 0) {
    return 0;
  }
  long long t0;
  double sgn;
  int k = ramp_of(s, t, &t0, &sgn);
  for (int a = 0; a < r->nat; a++) {
    double j = floor((r->at[a] - s->ends[k]) * sgn / s->step + 0.5);
    if (j >= 1 && j <= (double)s->seg[k] && (long long)j == t - t0) {
      return 1;
    }
  }
  return 0;
}

gw_status gw_sim_write_frame(const gw_sim_state *s, const gw_run *r, long long t, FILE *fp)
{
  gw_frame *f = gw_frame_alloc();
  if (!f) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a frame");
  }
  gw_status st = gw_sim_to_frame(s, f);
  if (st == GW_OK) {
    int ramp;
    const char *branch, *dir;
    f->meta.amplitude = gw_schedule_at(&r->sched, t, &ramp, &branch, &dir);
    f->meta.shake = t;
    f->meta.realization = r->realization;
    f->meta.seed = r->seed;
    f->meta.set = GW_META_SHAKE | GW_META_A | GW_META_REALIZATION | GW_META_SEED;
    if (ramp >= 0) {
      snprintf(f->meta.branch, sizeof f->meta.branch, "%s", branch);
      snprintf(f->meta.ramp, sizeof f->meta.ramp, "%s", dir);
      f->meta.set |= GW_META_BRANCH | GW_META_RAMP;
    }
    f->box.pbc[0] = f->box.pbc[1] = 1;
    f->box.pbc[2] = 0;
    st = gw_xyz_write(fp, f);
  }
  gw_frame_free(f);
  return st;
}

const char *gw_sim_log_header(void)
{
  return "realization,shake,A,branch,ramp,phi_central,Z,accepted_fraction,rounds,arches,"
         "frozen,overlap_rejects,sweeps,mc_step,mc_reach,mc_rms_xy,mc_rms_z,rms_xy,rms_z,"
         "mc_seconds,seconds\n";
}

/* One CSV row for shake t. */
static void log_row(const gw_sim_state *s, const gw_run *r, long long t, double secs)
{
  int ramp;
  const char *branch, *dir;
  double A = gw_schedule_at(&r->sched, t, &ramp, &branch, &dir), Z;
  double phi = gw_sim_central_phi(s, &Z);
  const gw_mc_stats *mc = &s->mc;
  double acc = mc->tried ? (double)mc->accepted / (double)mc->tried : 0;
  char a[32];
  fprintf(r->log, "%lld,%lld,%s,%s,%s,%.10f,%.10f,%.6f,%ld,%ld,%ld,%ld,", r->realization, t,
          gw_format_double(A, a, sizeof a), branch, dir, phi, Z, acc, s->last.rounds,
          gw_sim_count_arches(s), s->last.frozen, s->last.overlap_rejects);
  fprintf(r->log, "%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6f,%.6f\n", mc->sweeps, mc->step, mc->reach,
          mc->rms_xy, mc->rms_z, s->rms_xy, s->rms_z, mc->seconds, secs);
}

/* Flush outputs and write a checkpoint recording how far they got. */
static gw_status checkpoint(const gw_sim_params *p, gw_sim_state *s, const gw_run *r)
{
  long tb = 0, lb = 0;
  if (r->traj && (fflush(r->traj) != 0 || (tb = ftell(r->traj)) < 0)) {
    return gw_error(GW_ERR_IO, "cannot flush the trajectory for a checkpoint");
  }
  if (r->log && (fflush(r->log) != 0 || (lb = ftell(r->log)) < 0)) {
    return gw_error(GW_ERR_IO, "cannot flush the log for a checkpoint");
  }
  return gw_sim_checkpoint_save(r->checkpoint, p, s, r, tb, lb);
}

/* Shake 0: the starting bed (only when the run starts fresh). */
static gw_status run_start(const gw_sim_state *s, gw_run *r)
{
  if (r->log && r->log_header) {
    fputs(gw_sim_log_header(), r->log);
  }
  gw_status st = GW_OK;
  if (r->traj && r->every > 0) {
    st = gw_sim_write_frame(s, r, 0, r->traj);
  }
  if (r->log) {
    log_row(s, r, 0, 0);
  }
  return st;
}

gw_status gw_sim_run(const gw_sim_params *p, gw_sim_state *s, gw_run *r)
{
  gw_status st = GW_OK;
  if (s->shake == 0) {
    st = run_start(s, r);
  }
  while (st == GW_OK && s->shake < r->sched.total) {
    long long t = s->shake + 1;
    int ramp;
    const char *branch, *dir;
    double A = gw_schedule_at(&r->sched, t, &ramp, &branch, &dir);
    double t0 = gw_clock();
    st = gw_sim_shake(p, s, A);
    if (st != GW_OK) {
      break;
    }
    if (r->traj && frame_due(r, t)) {
      st = gw_sim_write_frame(s, r, t, r->traj);
    }
    if (r->log) {
      log_row(s, r, t, gw_clock() - t0);
    }
    if (r->progress) {
      gw_progress_update(r->progress, (double)t);
    }
    int stop = r->stop && *r->stop;
    if (st == GW_OK && r->checkpoint &&
        (stop || (r->checkpoint_every > 0 && t % r->checkpoint_every == 0))) {
      st = checkpoint(p, s, r);
    }
    if (st == GW_OK && stop) {
      return GW_END;
    }
  }
  return st;
}
