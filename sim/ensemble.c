/* sim/ensemble.c -- independent realizations on all cores.
 *
 * Each worker thread takes the next realization index from a shared counter, runs it into
 * its own temporary streams, and the streams are appended to the outputs in realization
 * order afterwards, so the result does not depend on the number of threads or on timing.
 */
#include <stdlib.h>
#include <string.h>

#include "gw_sim.h"

typedef struct job {
  long long r0, count;
  gw_realization_fn fn;
  void *ctx;
  FILE **traj, **log; /* count temporary streams each */
  gw_status *status;  /* count results */
  char **message;     /* count error messages (owned) */
} job;

/* Realization r0 + k into its own streams, on whichever worker of the pool. */
static void run_one(void *arg, size_t item, int worker)
{
  (void)worker;
  job *j = arg;
  size_t k = item;
  gw_error_clear();
  j->status[k] = j->fn(j->r0 + (long long)k, j->traj[k], j->log ? j->log[k] : NULL, j->ctx);
  if (j->status[k] != GW_OK) {
    j->message[k] = strdup(gw_error_message());
  }
}

/* Append the whole of src (rewound) to dst. */
static gw_status append(FILE *dst, FILE *src)
{
  char buf[1 << 16];
  size_t got;
  rewind(src);
  while ((got = fread(buf, 1, sizeof buf, src)) > 0) {
    if (fwrite(buf, 1, got, dst) != got) {
      return gw_error(GW_ERR_IO, "error writing ensemble output");
    }
  }
  return ferror(src) ? gw_error(GW_ERR_IO, "error reading a realization's output") : GW_OK;
}

int gw_sim_default_threads(void)
{
  return gw_core_count();
}

/* Open the temporary streams; 0 on failure. */
static int open_streams(job *j, int want_log)
{
  for (long long k = 0; k < j->count; k++) {
    j->traj[k] = tmpfile();
    if (!j->traj[k] || (want_log && !(j->log[k] = tmpfile()))) {
      return 0;
    }
  }
  return 1;
}

static void close_streams(job *j)
{
  for (long long k = 0; k < j->count; k++) {
    if (j->traj[k]) {
      fclose(j->traj[k]);
    }
    if (j->log && j->log[k]) {
      fclose(j->log[k]);
    }
    free(j->message[k]);
  }
  free(j->traj);
  free(j->log);
  free(j->status);
  free(j->message);
}

/* Run the realizations on the pool and collect the outputs in order. */
static gw_status run_threads(job *j, int nthreads, FILE *traj, FILE *log)
{
  gw_pool_run(nthreads, (size_t)j->count, run_one, j);
  gw_status st = GW_OK;
  for (long long k = 0; k < j->count && st == GW_OK; k++) {
    if (j->status[k] != GW_OK) {
      return gw_error(j->status[k], "realization %lld: %s", j->r0 + k,
                      j->message[k] ? j->message[k] : "failed");
    }
    st = traj ? append(traj, j->traj[k]) : GW_OK;
    if (st == GW_OK && log) {
      st = append(log, j->log[k]);
    }
  }
  return st;
}

gw_status gw_sim_ensemble(long long r0, long long count, int nthreads, gw_realization_fn fn,
                          void *ctx, FILE *traj, FILE *log)
{
  if (count < 1) {
    return gw_error(GW_ERR_ARG, "need at least one realization");
  }
  job j;
  memset(&j, 0, sizeof j);
  j.r0 = r0;
  j.count = count;
  j.fn = fn;
  j.ctx = ctx;
  size_t c = (size_t)count;
  j.traj = calloc(c, sizeof *j.traj);
  j.log = log ? calloc(c, sizeof *j.log) : NULL;
  j.status = calloc(c, sizeof *j.status);
  j.message = calloc(c, sizeof *j.message);
  gw_status st = GW_OK;
  if (!j.traj || (log && !j.log) || !j.status || !j.message) {
    st = gw_error(GW_ERR_NOMEM, "out of memory for %lld realizations", count);
  } else if (!open_streams(&j, log != NULL)) {
    st = gw_error(GW_ERR_IO, "cannot create temporary files for the realizations");
  } else {
    nthreads = nthreads < 1 ? 1 : nthreads;
    nthreads = nthreads > count ? (int)count : nthreads;
    st = run_threads(&j, nthreads, traj, log);
  }
  if (j.traj && j.status && j.message) {
    close_streams(&j);
  } else {
    free(j.traj);
    free(j.log);
    free(j.status);
    free(j.message);
  }
  return st;
}
