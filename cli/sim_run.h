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
} sim_cli;

/* Set by SIGINT/SIGTERM: runs stop after the shake under way (and checkpoint if asked). */
extern volatile sig_atomic_t gw_sim_cli_stop;

/* Run the realizations c asks for from its beds and write the outputs: one realization
 * through part files (with checkpoints and resume), an ensemble through temporary streams,
 * or, with checkpoints, an ensemble through part files and a checkpoint per realization. */
gw_status gw_sim_cli_run(sim_cli *c);

#endif
