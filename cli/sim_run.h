/* cli/sim_run.h -- how granwave sim shake|anneal run and write their outputs (sim_run.c),
 * shared with the option parsing in cmd_sim.c. */
#ifndef GW_SIM_RUN_H
#define GW_SIM_RUN_H

#include <signal.h>

#include "cli.h"
#include "gw_sim.h"

/* What a subcommand parsed. */
typedef struct sim_cli {
  const gw_cmd_info *cmd;
  gw_sim_params p;
  unsigned long long master;
  long long r0, count;   /* realizations to run */
  int threads, quiet;
  const char *out, *log, *in, *ckpt, *resume;
  long long ckpt_every;
  gw_run run;            /* template: schedule, every, at */
  gw_frame **beds;       /* input frames (shake, anneal) */
  long nbeds;
  int others_failed;     /* under MPI: the run failed on another rank, which said why */
} sim_cli;

/* Set by SIGINT/SIGTERM: runs stop after the shake under way (and checkpoint if asked). */
extern volatile sig_atomic_t gw_sim_cli_stop;

/* Run the realizations c asks for from its beds and write the outputs: one realization
 * through part files (with checkpoints and resume), an ensemble through temporary streams,
 * or, with checkpoints, an ensemble through part files and a checkpoint per realization.
 * Under MPI (cli/ranks.h) the realizations are spread over the ranks; the bytes are the same. */
gw_status gw_sim_cli_run(sim_cli *c);

/* What must hold before any rank starts (so it is found once): when resuming an ensemble,
 * every checkpoint there is belongs to this run and there is at least one. */
gw_status gw_sim_cli_check(const sim_cli *c);

/* Realizations c->r0 .. of fn (ctx c) into c->out and c->log (with the log's header), as
 * one atomic file each: on the threads of one process, or under MPI, a block of them on
 * each rank, gathered on rank 0 in realization order -- the same bytes. */
gw_status gw_sim_cli_ensemble(sim_cli *c, gw_realization_fn fn);

#endif
