/* cli/sim_run.h -- how granwave sim shake|anneal run and write their outputs (sim_run.c),
 * shared with the option parsing in cmd_sim.c. */
#ifndef GW_SIM_RUN_H
#define GW_SIM_RUN_H

#include <signal.h>

#include "cli.h"
#include "gw_sim.h"

/* A bed file of a sweep and its frames (one, or one per realization): an input (--in), or
 * one the sweep deposits (n > 0: --n and --box), PREFIX_<name>_bed.xyz. */
typedef struct sim_bedset {
  char *path;    /* owned */
  char name[64]; /* its points' label: the file's name without folder and .xyz, or "n1300" */
  size_t n;      /* > 0: deposited by the sweep, n spheres in box, a bed per realization */
  gw_box box;
  gw_frame **beds;
  long nbeds;
} sim_bedset;

/* A sweep's points: every bed file times the values of one parameter (sim sweep). */
typedef struct sim_sweep {
  const char *axis; /* label of the swept parameter: "A" (amplitude), "step" */
  int nvals;
  double *vals;        /* nvals values */
  gw_schedule *scheds; /* the schedule of each value */
  int nsets;           /* bed files (--in LIST, or --n LIST times --box LIST) */
  sim_bedset *sets;
  unsigned long long deposit_seed; /* master seed of the deposits (--deposit-seed) */
  int logs;                        /* write PREFIX_<point>.csv logs */
} sim_sweep;

/* What a subcommand parsed. */
typedef struct sim_cli {
  const gw_cmd_info *cmd;
  gw_sim_params p;
  unsigned long long master;
  long long r0, count; /* realizations to run */
  int threads, quiet;
  const char *out, *log, *in, *ckpt, *resume;
  long long ckpt_every;
  gw_run run;      /* template: schedule, every, at */
  gw_frame **beds; /* input frames (shake, anneal) */
  long nbeds;
  int others_failed;      /* under MPI: the run failed on another rank, which said why */
  const sim_sweep *sweep; /* sim sweep: the points (NULL: one run) */
} sim_cli;

/* Set by SIGINT/SIGTERM: runs stop after the shake under way (and checkpoint if asked). */
extern volatile sig_atomic_t gw_sim_cli_stop;

/* The job of c (sim/run.c): its parameters, master seed, run template and beds, stopped by
 * gw_sim_cli_stop and checkpointing every c->ckpt_every shakes. */
gw_sim_job gw_sim_cli_job(const sim_cli *c);

/* Run the realizations c asks for from its beds and write the outputs: one realization
 * through part files (with checkpoints and resume), an ensemble through temporary streams,
 * or, with checkpoints, an ensemble through part files and a checkpoint per realization.
 * Under MPI (cli/ranks.h) the realizations are spread over the ranks; the bytes are the same. */
gw_status gw_sim_cli_run(sim_cli *c);

/* What must hold before any rank starts (so it is found once): when resuming an ensemble,
 * every checkpoint there is belongs to this run and there is at least one; a sweep's
 * outputs are not its inputs. */
gw_status gw_sim_cli_check(const sim_cli *c);

/* Realizations c->r0 .. of fn (ctx c) into c->out and c->log (with the log's header), as
 * one atomic file each: on the threads of one process, or under MPI, a block of them on
 * each rank, gathered on rank 0 in realization order -- the same bytes. */
gw_status gw_sim_cli_ensemble(sim_cli *c, gw_realization_fn fn);

/* ------------------------------------------------- the pieces sweeps are built of */

/* The name of task k of ctx for a message ("point A0.2, realization 3"). */
typedef void (*gw_task_name_fn)(void *ctx, long long k, char *buf, size_t size);

/* Tasks lo .. lo + n - 1 of fn (ctx) on this process's c->threads threads, outputs appended
 * to traj and log (nullable) in task order.  A failed task is named (name NULL:
 * "realization K"); under MPI it ends the whole job: one line naming the rank and the
 * task, then MPI_Abort.  With a name, the first failure stops the other tasks. */
gw_status gw_sim_cli_tasks(const sim_cli *c, gw_realization_fn fn, void *ctx, gw_task_name_fn name,
                           long long lo, long long n, FILE *traj, FILE *log);

/* Collective: st, or on a rank that did not fail itself while another did, an error with
 * c->others_failed set (the failing rank reported it). */
gw_status gw_sim_cli_all_ok(sim_cli *c, gw_status st);

/* A gw_realization_fn (ctx: the sim_cli): realization r into OUT.rR.part and LOG.rR.part
 * (kept for the join), with its own checkpoint CKPT.rR when c->ckpt is set (resumed from it
 * with c->resume).  traj and log are unused. */
gw_status gw_sim_cli_run_part(long long r, FILE *traj, FILE *log, void *ctx);

/* Every checkpoint of c's realizations at c->resume that exists belongs to this run; *found
 * is set if there is one. */
gw_status gw_sim_cli_check_resume(const sim_cli *c, int *found);

/* Join the parts of realizations c->r0 .. into c->out and c->log (atomic; parts removed,
 * and the checkpoints CKPT.rR when c->ckpt is set). */
gw_status gw_sim_cli_join(const sim_cli *c);

/* Remove the parts of realizations c->r0 .. (after a failure that leaves no checkpoint). */
void gw_sim_cli_remove_parts(const sim_cli *c);

/* sim sweep (sim_sweep.c): the beds of --n and --box deposited first (PREFIX_<name>_bed.xyz;
 * a resume reuses them), then every (point, realization) of c->sweep a task over the ranks
 * and threads, largest first; PREFIX_<point>.xyz and .csv per point (PREFIX: -o without
 * .xyz), each the bytes of `sim shake|anneal` at that point, and the table PREFIX.csv.  With
 * c->ckpt, point P checkpoints to CKPT_P.rR, and c->resume reruns only what is unfinished. */
gw_status gw_sim_cli_sweep(sim_cli *c);

/* The paths of the beds a sweep deposits: PREFIX_<name>_bed.xyz (GW_ERR_NOMEM). */
gw_status gw_sim_cli_sweep_beds(sim_cli *c);

/* From cmd_sim.c, for the beds a sweep deposits: realization r of `sim deposit` (ctx: the
 * sim_cli with p.n, p.box and the deposit's master seed) into traj; and c->in read into
 * c->beds and checked as `sim shake` checks its input. */
gw_status gw_sim_cli_deposit(long long r, FILE *traj, FILE *log, void *ctx);
gw_status gw_sim_cli_load_beds(sim_cli *c);

/* Before a sweep starts: no output is an input bed; when resuming, every point's checkpoints
 * CKPT_<point>.rR belong to the run, and there is at least one. */
gw_status gw_sim_cli_sweep_check(const sim_cli *c);

#endif
