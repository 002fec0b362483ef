/* cli/sim_run.c -- running granwave sim shake|anneal and writing what they make.
 *
 * Outputs are never left half-written under their final names.  A single realization
 * writes OUT.part (and LOG.part: gw_afile's part mode) and renames them at the end; they
 * survive an interruption only when a checkpoint was asked for, so --resume can continue
 * them byte for byte.  An ensemble writes each realization to a temporary stream and the
 * whole file through gw_afile.  An ensemble with checkpoints writes each realization r to
 * OUT.rR.part and LOG.rR.part with its own checkpoint CKPT.rR (the last one written when
 * it finishes), so an interrupted ensemble resumes realization by realization; when all
 * are done the parts are joined in realization order -- the bytes an ensemble without
 * checkpoints writes -- and removed with the checkpoints.
 *
 * Under MPI (ranks.h, docs/MPI.md) each rank runs a contiguous block of the realizations
 * on its threads: without checkpoints into temporary streams that rank 0 gathers in rank
 * order, with checkpoints into the same part files (on a file system all ranks share),
 * which rank 0 joins when every rank is done.  Either way the bytes are those of one
 * process.  The sweeps of sim_sweep.c are built of the same pieces.  What one realization
 * does (from its bed, into its streams or part files) is sim/run.c, shared with Python.
 */
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ranks.h"
#include "sim_run.h"

volatile sig_atomic_t gw_sim_cli_stop = 0;

gw_sim_job gw_sim_cli_job(const sim_cli *c)
{
  gw_sim_job j = {.p = c->p,
                  .master = c->master,
                  .run = c->run,
                  .beds = (const gw_frame *const *)c->beds,
                  .nbeds = c->nbeds};
  j.run.checkpoint_every = c->ckpt_every;
  j.run.stop = &gw_sim_cli_stop;
  return j;
}

/* A gw_realization_fn (ctx: the sim_cli): realization r of its job (sim/run.c). */
static gw_status shake_one(long long r, FILE *traj, FILE *log, void *ctx)
{
  gw_sim_job job = gw_sim_cli_job(ctx);
  return gw_sim_run_task(r, traj, log, &job);
}

/* A single realization with part files, checkpoints and resume. */
static gw_status run_single(sim_cli *c)
{
  gw_sim_job job = gw_sim_cli_job(c);
  gw_progress prog;
  long long shake = 0;
  char label[96];
  snprintf(label, sizeof label, "granwave %s", c->cmd->name);
  gw_progress_begin(&prog, label, (double)job.run.sched.total, c->quiet);
  gw_status st = gw_sim_run_single(&job, c->r0, c->out, c->log, c->resume, c->ckpt, &prog, &shake);
  gw_progress_end(&prog);
  if (st == GW_END) {
    st = gw_error(GW_ERR_IO, "interrupted at shake %lld%s%s", shake,
                  c->ckpt ? "; checkpoint written to " : "; no checkpoint (use --checkpoint)",
                  c->ckpt ? c->ckpt : "");
  }
  return st;
}

/* ------------------------------------------------------------ across ranks */

/* The realizations this rank runs: a contiguous block of r0 .. r0 + count - 1, so that the
 * ranks' outputs in rank order are the realizations in order (block k of P holds
 * count*k/P .. count*(k+1)/P - 1; a rank may hold none when count < P). */
static void my_block(const sim_cli *c, long long *lo, long long *n)
{
  long long P = gw_ranks_size(), k = gw_ranks_rank();
  long long a = c->count * k / P, b = c->count * (k + 1) / P;
  *lo = c->r0 + a;
  *n = b - a;
}

/* One rank's block under MPI: the first task that fails (not one stopped because of it)
 * and why; it stops the other threads' tasks at their next shake, as a signal would. */
typedef struct guard {
  gw_realization_fn fn;
  void *ctx;
  gw_task_name_fn name;
  pthread_mutex_t lock;
  long long failed; /* -1: none */
  gw_status st;
  char why[1024];
} guard;

static gw_status guarded(long long r, FILE *traj, FILE *log, void *ctx)
{
  guard *g = ctx;
  gw_status st = g->fn(r, traj, log, g->ctx);
  if (st != GW_OK) {
    pthread_mutex_lock(&g->lock);
    if (g->failed < 0 && !gw_sim_cli_stop) {
      g->failed = r;
      g->st = st;
      snprintf(g->why, sizeof g->why, "%s", gw_error_message());
      gw_sim_cli_stop = 1;
    }
    pthread_mutex_unlock(&g->lock);
  }
  return st;
}

gw_status gw_sim_cli_tasks(const sim_cli *c, gw_realization_fn fn, void *ctx, gw_task_name_fn name,
                           long long lo, long long n, FILE *traj, FILE *log)
{
  if (n <= 0) {
    return GW_OK;
  }
  if (gw_ranks_size() == 1 && !name) { /* as ever: gw_sim_ensemble names the realization */
    return gw_sim_ensemble(lo, n, c->threads, fn, ctx, traj, log);
  }
  guard g = {.fn = fn, .ctx = ctx, .name = name, .failed = -1};
  pthread_mutex_init(&g.lock, NULL);
  gw_status st = gw_sim_ensemble(lo, n, c->threads, guarded, &g, traj, log);
  pthread_mutex_destroy(&g.lock);
  if (g.failed >= 0) {
    char task[256];
    if (name) {
      name(ctx, g.failed, task, sizeof task);
    } else {
      snprintf(task, sizeof task, "realization %lld", g.failed);
    }
    if (gw_ranks_size() == 1) {
      gw_sim_cli_stop = 0; /* set by the guard, not by a signal: this is no interruption */
      return gw_error(g.st, "%s: %s", task, g.why);
    }
    gw_cli_say(c->cmd->name, "rank %d: %s: %s", gw_ranks_rank(), task, g.why);
    gw_ranks_abort(g.st == GW_ERR_ARG ? GW_EXIT_USAGE : GW_EXIT_RUNTIME);
  }
  return st;
}

gw_status gw_sim_cli_all_ok(sim_cli *c, gw_status st)
{
  int who, code = gw_ranks_agree(st != GW_OK, &who);
  if (code && st == GW_OK) {
    c->others_failed = 1; /* that rank says why */
    return gw_error(GW_ERR_IO, "rank %d failed", who);
  }
  return st;
}

/* Open the ensemble's outputs (rank 0: the files, through gw_afile; other ranks: temporary
 * streams, gathered into the files at the end). */
static gw_status open_outputs(const sim_cli *c, gw_afile *af, gw_afile *lf)
{
  memset(af, 0, sizeof *af);
  memset(lf, 0, sizeof *lf);
  if (gw_ranks_rank() > 0) {
    af->fp = tmpfile();
    lf->fp = c->log ? tmpfile() : NULL;
    return af->fp && (lf->fp || !c->log)
               ? GW_OK
               : gw_error(GW_ERR_IO, "cannot create a temporary file: %s", strerror(errno));
  }
  gw_status st = gw_afile_open(c->out, af);
  if (st == GW_OK && c->log) {
    st = gw_afile_open(c->log, lf);
    if (st != GW_OK) {
      gw_afile_finish(af, 0);
    } else {
      fputs(gw_sim_log_header(), lf->fp);
    }
  }
  return st;
}

/* Close what open_outputs opened: rank 0 commits when ok, the other ranks drop theirs. */
static gw_status close_outputs(gw_afile *af, gw_afile *lf, int ok)
{
  if (gw_ranks_rank() > 0) {
    if (af->fp) {
      fclose(af->fp);
    }
    if (lf->fp) {
      fclose(lf->fp);
    }
    return GW_OK;
  }
  gw_status s1 = gw_afile_finish(af, ok);
  gw_status s2 = lf->fp ? gw_afile_finish(lf, ok && s1 == GW_OK) : GW_OK;
  return s1 != GW_OK ? s1 : s2;
}

gw_status gw_sim_cli_ensemble(sim_cli *c, gw_realization_fn fn)
{
  gw_afile af, lf;
  gw_status st = gw_sim_cli_all_ok(c, open_outputs(c, &af, &lf));
  if (st != GW_OK) {
    close_outputs(&af, &lf, 0);
    return st;
  }
  long long lo, n;
  my_block(c, &lo, &n);
  st = gw_sim_cli_tasks(c, fn, c, NULL, lo, n, af.fp, lf.fp);
  if (gw_ranks_size() > 1) {
    st = gw_sim_cli_all_ok(c, st); /* a rank interrupted by a signal: nobody gathers */
    gw_status sg = st == GW_OK ? gw_ranks_gather(gw_ranks_rank() > 0 ? af.fp : NULL, af.fp) : GW_OK;
    if (st == GW_OK && c->log) {
      gw_status sl = gw_ranks_gather(gw_ranks_rank() > 0 ? lf.fp : NULL, lf.fp);
      sg = sg != GW_OK ? sg : sl;
    }
    st = st != GW_OK ? st : sg;
  }
  gw_status sc = close_outputs(&af, &lf, st == GW_OK);
  return st != GW_OK ? st : sc;
}

/* path with ".rR" and ext appended: the file of realization r in a checkpointed ensemble. */
static char *realization_path(const char *path, long long r, const char *ext)
{
  size_t n = strlen(path) + strlen(ext) + 24;
  char *p = malloc(n);
  if (p) {
    snprintf(p, n, "%s.r%lld%s", path, r, ext);
  }
  return p;
}

gw_status gw_sim_cli_run_part(long long r, FILE *traj_unused, FILE *log_unused, void *ctx)
{
  (void)traj_unused;
  (void)log_unused;
  const sim_cli *c = ctx;
  if (gw_sim_cli_stop) {
    return GW_END; /* interrupted before it began: a resume starts it */
  }
  char *tpath = realization_path(c->out, r, "");
  char *lpath = c->log ? realization_path(c->log, r, "") : NULL;
  char *ck = c->ckpt ? realization_path(c->ckpt, r, "") : NULL;
  gw_sim_parts pr;
  memset(&pr, 0, sizeof pr);
  gw_status st = GW_OK;
  if (!tpath || (c->ckpt && !ck) || (c->log && !lpath)) {
    st = gw_error(GW_ERR_NOMEM, "out of memory");
  } else {
    int resume = ck && c->resume && access(ck, F_OK) == 0;
    gw_sim_job job = gw_sim_cli_job(c);
    st = gw_sim_parts_open(&job, r, tpath, lpath, resume ? ck : NULL, ck, &pr);
  }
  if (st == GW_OK) {
    pr.run.log_header = 0; /* the joined log gets the header once */
    st = gw_sim_run(&pr.p, pr.s, &pr.run);
  }
  FILE *traj = pr.traj.fp, *log = pr.log.fp;
  if (st == GW_OK && (fflush(traj) != 0 || (log && fflush(log) != 0))) {
    st = gw_error_at(GW_ERR_IO, pr.traj.tmp, 0, "error writing");
  }
  if (st == GW_OK && ck) {
    st = gw_sim_checkpoint_save(ck, &pr.p, pr.s, &pr.run, ftell(traj), log ? ftell(log) : 0);
  }
  gw_status s1, s2;
  if (st == GW_OK || ck) {
    s1 = gw_afile_keep(&pr.traj);
    s2 = gw_afile_keep(&pr.log);
  } else { /* a failed part without a checkpoint is of no use */
    s1 = gw_afile_finish(&pr.traj, 0);
    s2 = gw_afile_finish(&pr.log, 0);
  }
  st = st != GW_OK ? st : (s1 != GW_OK ? s1 : s2);
  free(tpath);
  free(lpath);
  free(ck);
  gw_sim_state_free(pr.s);
  return st;
}

/* Remove the part files of path's realizations. */
static void remove_parts(const sim_cli *c, const char *path)
{
  for (long long r = c->r0; path && r < c->r0 + c->count; r++) {
    char *part = realization_path(path, r, ".part");
    if (part) {
      unlink(part);
    }
    free(part);
  }
}

/* Append the file at path to dst. */
static gw_status append_file(FILE *dst, const char *path)
{
  FILE *src = fopen(path, "rb");
  if (!src) {
    return gw_error_at(GW_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
  }
  char buf[1 << 16];
  size_t got;
  gw_status st = GW_OK;
  while (st == GW_OK && (got = fread(buf, 1, sizeof buf, src)) > 0) {
    if (fwrite(buf, 1, got, dst) != got) {
      st = gw_error(GW_ERR_IO, "error writing the joined output");
    }
  }
  if (st == GW_OK && ferror(src)) {
    st = gw_error_at(GW_ERR_IO, path, 0, "error reading");
  }
  fclose(src);
  return st;
}

/* Join the realizations' part files at path.rR.part into path (atomically), with header
 * first (NULL: none); the parts are removed once the file is in place. */
static gw_status join_parts(const sim_cli *c, const char *path, const char *header)
{
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st != GW_OK) {
    return st;
  }
  if (header) {
    fputs(header, af.fp);
  }
  for (long long r = c->r0; r < c->r0 + c->count && st == GW_OK; r++) {
    char *part = realization_path(path, r, ".part");
    st = part ? append_file(af.fp, part) : gw_error(GW_ERR_NOMEM, "out of memory");
    free(part);
  }
  gw_status sf = gw_afile_finish(&af, st == GW_OK);
  st = st != GW_OK ? st : sf;
  if (st == GW_OK) {
    remove_parts(c, path);
  }
  return st;
}

static void remove_checkpoints(const sim_cli *c);

gw_status gw_sim_cli_join(const sim_cli *c)
{
  gw_status st = join_parts(c, c->out, NULL);
  if (st == GW_OK && c->log) {
    st = join_parts(c, c->log, gw_sim_log_header());
  }
  if (st == GW_OK && c->ckpt) { /* the run is complete: nothing left to resume */
    remove_checkpoints(c);
  }
  return st;
}

void gw_sim_cli_remove_parts(const sim_cli *c)
{
  remove_parts(c, c->out);
  remove_parts(c, c->log);
}

/* Remove every realization's checkpoint after a complete run. */
static void remove_checkpoints(const sim_cli *c)
{
  for (long long r = c->r0; r < c->r0 + c->count; r++) {
    char *ck = realization_path(c->ckpt, r, "");
    if (ck) {
      unlink(ck);
    }
    free(ck);
  }
}

/* Before resuming: every realization's checkpoint that exists must belong to this run (so
 * none starts before a mismatch is found), and at least one must exist. */
gw_status gw_sim_cli_check_resume(const sim_cli *c, int *found)
{
  gw_status st = GW_OK;
  for (long long r = c->r0; r < c->r0 + c->count && st == GW_OK; r++) {
    char *ck = realization_path(c->resume, r, "");
    if (ck && access(ck, F_OK) == 0) {
      gw_sim_job job = gw_sim_cli_job(c);
      gw_sim_params p;
      gw_sim_state *s = NULL;
      gw_run run;
      long tb, lb;
      st = gw_sim_run_start(&job, r, &p, &s, &run);
      st = st == GW_OK ? gw_sim_checkpoint_load(ck, &p, s, &run, &tb, &lb) : st;
      gw_sim_state_free(s);
      *found = 1;
    }
    free(ck);
  }
  return st;
}

static gw_status check_checkpoints(const sim_cli *c)
{
  int found = 0;
  gw_status st = gw_sim_cli_check_resume(c, &found);
  if (st == GW_OK && !found) {
    st = gw_error_at(GW_ERR_ARG, c->resume, 0,
                     "no checkpoint of any realization (%s.r%lld ... %s.r%lld) to resume",
                     c->resume, c->r0, c->resume, c->r0 + c->count - 1);
  }
  return st;
}

/* An ensemble with a checkpoint per realization. */
static gw_status run_ensemble_checkpointed(sim_cli *c)
{
  long long lo, n;
  my_block(c, &lo, &n);
  /* every rank's parts are complete before rank 0 joins them */
  gw_status st =
      gw_sim_cli_all_ok(c, gw_sim_cli_tasks(c, gw_sim_cli_run_part, c, NULL, lo, n, NULL, NULL));
  if (st != GW_OK && gw_sim_cli_stop && !c->others_failed) {
    return gw_error(GW_ERR_IO,
                    "interrupted; checkpoints written to %s.rR (resume with --resume %s)", c->ckpt,
                    c->ckpt);
  }
  if (gw_ranks_rank() > 0) {
    return st;
  }
  return st == GW_OK ? gw_sim_cli_join(c) : st;
}

gw_status gw_sim_cli_check(const sim_cli *c)
{
  if (c->sweep) {
    return gw_sim_cli_sweep_check(c);
  }
  return c->resume && c->count > 1 ? check_checkpoints(c) : GW_OK;
}

gw_status gw_sim_cli_run(sim_cli *c)
{
  if (c->sweep) {
    return gw_sim_cli_sweep(c);
  }
  if (c->count == 1) { /* one task: rank 0 runs it */
    return gw_ranks_rank() == 0 ? run_single(c) : GW_OK;
  }
  return c->ckpt ? run_ensemble_checkpointed(c) : gw_sim_cli_ensemble(c, shake_one);
}
