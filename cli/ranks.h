/* cli/ranks.h -- granwave's processes under MPI: who I am, agreeing, gathering, aborting.
 *
 * The one door to MPI: only ranks.c includes mpi.h.  A process started by an MPI launcher
 * (mpirun, srun) is rank k of P; any other is rank 0 of 1 and every call here is a cheap
 * no-op, so the same binary runs as before without MPI in the environment.  Only the main
 * thread calls these (MPI is initialised at MPI_THREAD_FUNNELED).
 */
#ifndef GW_RANKS_H
#define GW_RANKS_H

#include <stdio.h>

#include "gw_core.h"

/* Join the MPI job if an MPI launcher started this process (GW_MPI=0 never does, GW_MPI=1
 * always does).  Ranks above 0 keep standard error quiet until gw_ranks_speak(), so bad
 * options, checked the same way on every rank, are reported once. */
void gw_ranks_init(int *argc, char ***argv);

/* Leave the job (MPI_Finalize) if one was joined; the process is rank 0 of 1 from then on
 * and never joins again (MPI allows one MPI_Init per process). */
void gw_ranks_end(void);

int gw_ranks_rank(void);
int gw_ranks_size(void);

/* Processes of this job on this node (for the threads each may take). */
int gw_ranks_local_size(void);

/* Restore standard error on every rank: the checks before the run are over. */
void gw_ranks_speak(void);

/* Collective: every rank passes its exit code (0: fine); all learn the code of the lowest
 * rank that failed (0 if none) and that rank in *who (-1 if none). */
int gw_ranks_agree(int code, int *who);

/* Collective: wait for every rank. */
void gw_ranks_barrier(void);

/* Collective: the bytes of each rank's mine (rewound; NULL: none), in rank order, appended
 * to dst on rank 0 (dst is ignored elsewhere).  A read or write failure is reported on the
 * rank it happens on; every rank still takes part to the end. */
gw_status gw_ranks_gather(FILE *mine, FILE *dst);

/* Point to point: n bytes to rank dst.  Returns once dst has begun to receive them, so a
 * sender is never more than one message ahead of its receiver. */
void gw_ranks_send(int dst, const void *buf, size_t n);

/* The next message of gw_ranks_send from rank src into *buf (grown with realloc; *cap its
 * size), its length in *n. */
gw_status gw_ranks_recv(int src, char **buf, size_t *cap, size_t *n);

/* Wait for another rank to end the job (gw_ranks_abort): a rank that failed and has told
 * rank 0, which reports it, never ends first (mpirun would take its exit for the report). */
void gw_ranks_hold(void);

/* End the whole job at once with this exit code (after printing why). */
void gw_ranks_abort(int code);

#endif
