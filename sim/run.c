/* sim/run.c -- realizations of a job: a deposit written as a bed, a shake or anneal run from
 * its input bed into a trajectory and a log, and one realization through part files with
 * checkpoints and resume.  `granwave sim` (cli/cmd_sim.c, cli/sim_run.c) and the Python
 * module call these same functions, so both write the same bytes; spreading realizations
 * over MPI ranks and joining checkpointed ensembles stay in cli/.
 */
#include <string.h>

#include "gw_sim.h"

gw_status gw_sim_write_bed(const gw_sim_state *s, const gw_sim_params *p, long long r, FILE *fp)
{
  gw_frame *f = gw_frame_alloc();
  gw_status st = f ? gw_sim_to_frame(s, f) : GW_ERR_NOMEM;
  if (st == GW_OK) {
    char v[32];
    double Z, phi = gw_sim_central_phi(s, &Z);
    f->meta.shake = 0;
    f->meta.realization = r;
    f->meta.seed = p->seed;
    f->meta.set = GW_META_SHAKE | GW_META_REALIZATION | GW_META_SEED;
    f->box.pbc[0] = f->box.pbc[1] = 1;
    st = gw_meta_set(&f->meta, "deposit", gw_sim_deposit_mode_name(p));
    snprintf(v, sizeof v, "%.6f", phi);
    if (st == GW_OK) {
      st = gw_meta_set(&f->meta, "phi_central", v);
    }
    if (st == GW_OK) {
      st = gw_xyz_write(fp, f);
    }
  }
  gw_frame_free(f);
  return st;
}

const char *gw_sim_deposit_mode_name(const gw_sim_params *p)
{
  return p->deposit == GW_RECOMP_SEQUENTIAL ? "sequential" : "cooperative";
}

gw_status gw_sim_run_deposit(const gw_sim_job *j, long long r, FILE *traj, gw_sim_params *p,
                             gw_sim_state **out)
{
  *p = j->p;
  p->seed = gw_rng_derive_seed(j->master, (unsigned long long)r);
  gw_sim_state *s = NULL;
  gw_status st = gw_sim_deposit(p, &s);
  if (st == GW_OK) {
    st = gw_sim_write_bed(s, p, r, traj);
  }
  if (out && st == GW_OK) {
    *out = s;
  } else {
    gw_sim_state_free(s);
  }
  return st;
}

gw_status gw_sim_run_deposit_task(long long r, FILE *traj, FILE *log, void *job)
{
  (void)log;
  const gw_sim_job *j = job;
  if (j->run.stop && *j->run.stop) {
    return gw_error(GW_ERR_IO, "interrupted");
  }
  gw_sim_params p;
  return gw_sim_run_deposit(j, r, traj, &p, NULL);
}

/* The input frame of realization r: its own if the input has one per realization. */
static const gw_frame *bed_of(const gw_sim_job *j, long long r)
{
  return j->nbeds > 1 ? j->beds[r] : j->beds[0];
}

gw_status gw_sim_run_start(const gw_sim_job *j, long long r, gw_sim_params *p, gw_sim_state **s,
                           gw_run *run)
{
  *p = j->p;
  p->seed = gw_rng_derive_seed(j->master, (unsigned long long)r);
  const gw_frame *f = bed_of(j, r);
  p->box.lx = f->box.lx;
  p->box.ly = f->box.ly;
  gw_status st = gw_sim_from_frame(p, f, s);
  *run = j->run;
  run->realization = r;
  run->seed = p->seed;
  return st;
}

gw_status gw_sim_run_task(long long r, FILE *traj, FILE *log, void *job)
{
  const gw_sim_job *j = job;
  gw_sim_params p;
  gw_sim_state *s = NULL;
  gw_run run;
  gw_status st = gw_sim_run_start(j, r, &p, &s, &run);
  if (st == GW_OK) {
    run.traj = traj;
    run.log = log;
    run.log_header = 0;
    st = gw_sim_run(&p, s, &run);
    if (st == GW_END) {
      st = gw_error(GW_ERR_IO, "interrupted");
    }
  }
  gw_sim_state_free(s);
  return st;
}

gw_status gw_sim_parts_open(const gw_sim_job *j, long long r, const char *tpath, const char *lpath,
                            const char *resume, const char *ckpt, gw_sim_parts *pr)
{
  long tb = -1, lb = -1;
  int keep = ckpt != NULL;
  pr->s = NULL;
  memset(&pr->traj, 0, sizeof pr->traj);
  memset(&pr->log, 0, sizeof pr->log);
  gw_status st = gw_sim_run_start(j, r, &pr->p, &pr->s, &pr->run);
  if (st == GW_OK && resume) {
    st = gw_sim_checkpoint_load(resume, &pr->p, pr->s, &pr->run, &tb, &lb);
  }
  st = st == GW_OK ? gw_afile_open_part(tpath, tb, keep, &pr->traj) : st;
  if (st == GW_OK && lpath) {
    st = gw_afile_open_part(lpath, resume ? lb : -1, keep, &pr->log);
  }
  pr->run.traj = pr->traj.fp;
  pr->run.log = pr->log.fp;
  pr->run.checkpoint = ckpt;
  return st;
}

gw_status gw_sim_run_single(const gw_sim_job *j, long long r, const char *out, const char *log,
                            const char *resume, const char *ckpt, gw_progress *prog,
                            long long *shake)
{
  gw_sim_parts pr;
  gw_status st = gw_sim_parts_open(j, r, out, log, resume, ckpt, &pr);
  if (st == GW_OK) {
    pr.run.log_header = 1;
    pr.run.progress = prog;
    st = gw_sim_run(&pr.p, pr.s, &pr.run);
  }
  int ok = st == GW_OK;
  gw_status s1 = gw_afile_finish(&pr.traj, ok);
  gw_status s2 = gw_afile_finish(&pr.log, ok && s1 == GW_OK);
  if (st == GW_OK) {
    st = s1 != GW_OK ? s1 : s2;
  }
  *shake = pr.s ? pr.s->shake : 0;
  gw_sim_state_free(pr.s);
  return st;
}
