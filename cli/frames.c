/* cli/frames.c -- a trajectory's selected frames analysed in parallel, over the threads of
 * a process and over MPI ranks, with the outputs in frame order: the bytes of one thread.
 *
 * A command splits its work on a frame in two (gw_cli_frames): compute, on any thread, writes
 * the frame's rows of each output into memory and what the command adds up into aux; commit,
 * on rank 0's main thread in frame order, writes the rows and adds the values up.  Selected
 * frame k (counted from 0 among the selected) belongs to rank k mod P.  Every rank reads the
 * trajectory itself, skipping the others' frames (headers only), and keeps a window of two
 * frames per thread in flight; ranks above 0 send each result to rank 0 as it is done (a
 * synchronous send, so no rank runs more than its window ahead), and rank 0 takes them in
 * turn.  Only the main thread reads the trajectory and speaks MPI.
 */
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli.h"
#include "ranks.h"

enum { NBUF = GW_CLI_FRAMES_OUT + 1, AUX = GW_CLI_FRAMES_OUT, WHY = 1024 };

/* What a frame gave: its rows per output, aux last, or why there is none. */
typedef struct result {
  gw_status st; /* GW_OK, GW_END (no more frames of this rank) or the frame's error */
  long index;   /* the frame's index in the file */
  char *buf[NBUF];
  size_t len[NBUF];
  char why[WHY];
} result;

typedef struct slot {
  gw_frame *f;
  result r;
  int done; /* computed */
} slot;

typedef struct stream {
  const gw_cli_frames *job;
  const gw_cli_source *src;
  int rank, size;
  gw_reader *rd;
  gw_frame *skipped; /* the headers of frames of other ranks */
  long k;            /* selected frames passed by the reader */
  slot *s;
  long ns, head, tail, next; /* window; sequence numbers to commit, to load, to compute */
  int ended;                 /* no more frames of mine: last says why (GW_END or an error) */
  result last;
  int inner;    /* threads one frame's own work takes */
  int nworkers; /* threads computing frames, 0: the main thread does */
  void **scratch;
  pthread_t *tid;
  int started, quit;
  pthread_mutex_t lock;
  pthread_cond_t work, done;
} stream;

static int unfinished; /* a stream across ranks that stopped part way (gw_cli_frames_finish) */

gw_status gw_cli_frame_error(gw_status st, const char *in, long index)
{
  char why[512];
  snprintf(why, sizeof why, "%s", gw_error_message());
  return gw_error(st, "%s: frame %ld: %s", in, index, why);
}

gw_status gw_cli_agree(gw_status st)
{
  if (gw_ranks_size() == 1) {
    return st;
  }
  int who, code = gw_ranks_agree(st != GW_OK ? (int)st : 0, &who), me = gw_ranks_rank();
  if (!code) {
    return GW_OK;
  }
  if (who > 0 && me == who) { /* rank 0 speaks for everyone */
    const char *why = gw_error_message();
    gw_ranks_send(0, why, strlen(why) + 1);
  }
  if (who > 0 && me == 0) {
    char *why = NULL;
    size_t cap = 0, n = 0;
    gw_status sr = gw_ranks_recv(who, &why, &cap, &n);
    st = gw_error((gw_status)code, "rank %d: %s", who, sr == GW_OK && n ? why : "failed");
    free(why);
    return st;
  }
  return me == who ? st : gw_error((gw_status)code, "rank %d failed", who);
}

/* ------------------------------------------------------------ one rank's frames */

/* Read on to this rank's next selected frame, into f; GW_END when there is none. */
static gw_status read_mine(stream *s, gw_frame *f, long *index)
{
  const gw_cli_source *src = s->src;
  for (;;) {
    if (src->idx && s->k >= src->nidx) {
      return GW_END;
    }
    long at = gw_reader_index(s->rd);
    int sel = !src->idx || src->idx[s->k] == at;
    int mine = sel && s->k % s->size == s->rank;
    gw_status st = mine ? gw_reader_next(s->rd, f) : gw_reader_skip(s->rd, s->skipped);
    if (st != GW_OK) {
      return st;
    }
    s->k += sel;
    if (mine) {
      *index = at;
      return GW_OK;
    }
  }
}

/* Fill the free slots of the window with frames of mine (main thread). */
static void load(stream *s)
{
  while (!s->ended && s->tail - s->head < s->ns) {
    slot *sl = &s->s[s->tail % s->ns];
    long index;
    gw_status st = read_mine(s, sl->f, &index);
    if (st != GW_OK) {
      s->ended = 1;
      s->last.st = st;
      s->last.index = gw_reader_index(s->rd);
      snprintf(s->last.why, WHY, "%s", st == GW_END ? "" : gw_error_message());
      return;
    }
    memset(&sl->r, 0, sizeof sl->r);
    sl->r.index = index;
    sl->done = 0;
    pthread_mutex_lock(&s->lock);
    s->tail++;
    pthread_cond_signal(&s->work);
    pthread_mutex_unlock(&s->lock);
  }
}

/* The command's compute on one frame, its outputs in memory (any thread). */
static void compute(stream *s, slot *sl, int worker)
{
  const gw_cli_frames *job = s->job;
  result *r = &sl->r;
  FILE *fp[NBUF] = {0};
  gw_status st = GW_OK;
  for (int k = 0; k < NBUF; k++) {
    if ((k == AUX || job->out[k]) && !(fp[k] = open_memstream(&r->buf[k], &r->len[k]))) {
      st = gw_error(GW_ERR_NOMEM, "out of memory for a frame's output");
    }
  }
  gw_cli_work w = {.aux = fp[AUX], .scratch = s->scratch[worker], .threads = s->inner};
  memcpy(w.out, fp, sizeof w.out);
  if (st == GW_OK) {
    st = job->compute(job->ctx, sl->f, r->index, &w);
  }
  for (int k = 0; k < NBUF; k++) {
    if (fp[k] && fclose(fp[k]) != 0 && st == GW_OK) {
      st = gw_error(GW_ERR_NOMEM, "out of memory for a frame's output");
    }
  }
  if (st != GW_OK) {
    gw_cli_frame_error(st, s->src->in, r->index);
    snprintf(r->why, WHY, "%s", gw_error_message());
  }
  r->st = st;
}

static void *worker(void *arg)
{
  void **a = arg;
  stream *s = a[0];
  int w = (int)(intptr_t)a[1];
  free(a);
  pthread_mutex_lock(&s->lock);
  for (;;) {
    while (!s->quit && s->next == s->tail) {
      pthread_cond_wait(&s->work, &s->lock);
    }
    if (s->quit) {
      break;
    }
    slot *sl = &s->s[s->next++ % s->ns];
    pthread_mutex_unlock(&s->lock);
    compute(s, sl, w);
    pthread_mutex_lock(&s->lock);
    sl->done = 1;
    pthread_cond_broadcast(&s->done);
  }
  pthread_mutex_unlock(&s->lock);
  return NULL;
}

/* This rank's next result in frame order; &s->last when its frames are over. */
static result *next_local(stream *s)
{
  load(s);
  if (s->head == s->tail) {
    return &s->last;
  }
  slot *sl = &s->s[s->head % s->ns];
  if (s->nworkers == 0) {
    compute(s, sl, 0);
    return &sl->r;
  }
  pthread_mutex_lock(&s->lock);
  while (!sl->done) {
    pthread_cond_wait(&s->done, &s->lock);
  }
  pthread_mutex_unlock(&s->lock);
  return &sl->r;
}

/* Free the oldest slot for the next frame. */
static void release(stream *s)
{
  result *r = &s->s[s->head % s->ns].r;
  for (int k = 0; k < NBUF; k++) {
    free(r->buf[k]);
    r->buf[k] = NULL;
  }
  s->head++;
}

/* Threads: the command's --threads (0: the node's cores shared by its ranks). */
static int thread_count(const gw_cli_frames *job)
{
  int cores = gw_core_count() / gw_ranks_local_size();
  return job->threads > 0 ? job->threads : (cores > 1 ? cores : 1);
}

/* Start the workers when frames are many: one frame in all keeps the command's threads for
 * its own work (as --threads always did), several run one per thread on their own. */
static gw_status start_workers(stream *s)
{
  int t = thread_count(s->job);
  load(s);
  int one = s->ended && s->k <= 1; /* the same answer on every rank */
  s->inner = one ? s->job->threads : 1;
  if (one || t < 2) {
    return GW_OK;
  }
  s->tid = malloc((size_t)t * sizeof *s->tid);
  for (int w = 1; s->tid && w <= t; w++) {
    void **a = malloc(2 * sizeof *a);
    if (!a) {
      break;
    }
    a[0] = s;
    a[1] = (void *)(intptr_t)w;
    if (pthread_create(&s->tid[s->started], NULL, worker, a) != 0) {
      free(a);
      break;
    }
    s->started++;
  }
  s->nworkers = s->started;
  return s->started ? GW_OK : gw_error(GW_ERR_NOMEM, "cannot start threads");
}

static void stream_close(stream *s)
{
  pthread_mutex_lock(&s->lock);
  s->quit = 1;
  pthread_cond_broadcast(&s->work);
  pthread_mutex_unlock(&s->lock);
  for (int t = 0; t < s->started; t++) {
    pthread_join(s->tid[t], NULL);
  }
  free(s->tid);
  while (s->head < s->tail) {
    release(s);
  }
  for (long k = 0; s->s && k < s->ns; k++) {
    gw_frame_free(s->s[k].f);
  }
  free(s->s);
  for (int w = 0; s->scratch && w <= thread_count(s->job); w++) {
    if (s->scratch[w] && s->job->scratch_free) {
      s->job->scratch_free(s->scratch[w]);
    }
  }
  free(s->scratch);
  gw_frame_free(s->skipped);
  gw_reader_close(s->rd);
  pthread_cond_destroy(&s->work);
  pthread_cond_destroy(&s->done);
  pthread_mutex_destroy(&s->lock);
}

/* Open the reader, the window and each thread's scratch (worker 0 is the main thread). */
static gw_status stream_open(stream *s, const gw_cli_source *src, const gw_cli_frames *job)
{
  memset(s, 0, sizeof *s);
  s->job = job;
  s->src = src;
  s->rank = gw_ranks_rank();
  s->size = gw_ranks_size();
  pthread_mutex_init(&s->lock, NULL);
  pthread_cond_init(&s->work, NULL);
  pthread_cond_init(&s->done, NULL);
  int t = thread_count(job);
  s->ns = t > 1 ? 2 * (long)t : 1;
  s->s = calloc((size_t)s->ns, sizeof *s->s);
  s->scratch = calloc((size_t)t + 1, sizeof *s->scratch);
  s->skipped = gw_frame_alloc();
  gw_status st = s->s && s->scratch && s->skipped ? GW_OK : GW_ERR_NOMEM;
  for (long k = 0; st == GW_OK && k < s->ns; k++) {
    st = (s->s[k].f = gw_frame_alloc()) ? GW_OK : GW_ERR_NOMEM;
  }
  for (int w = 0; st == GW_OK && job->scratch_new && w <= t; w++) {
    st = job->scratch_new(job->ctx, &s->scratch[w]);
  }
  if (st == GW_ERR_NOMEM) {
    st = gw_error(st, "out of memory for %ld frames in flight", s->ns);
  }
  return st == GW_OK ? gw_reader_open(src->in, &src->ro, &s->rd) : st;
}

/* ------------------------------------------------------------ across ranks */

/* A result as one message: a header of sizes, the buffers, the reason. */
typedef struct wire {
  int64_t st, index;
  uint64_t len[NBUF];
} wire;

static void send_result(const result *r)
{
  wire h = {.st = r->st, .index = r->index};
  size_t n = sizeof h, why = strlen(r->why) + 1;
  for (int k = 0; k < NBUF; k++) {
    h.len[k] = r->len[k];
    n += r->len[k];
  }
  char *m = malloc(n + why);
  if (!m) { /* say so in the place of the frame */
    char small[sizeof h + 64];
    wire e = {.st = GW_ERR_NOMEM, .index = r->index};
    memcpy(small, &e, sizeof e);
    int w = snprintf(small + sizeof e, 64, "frame %ld: out of memory to send it", r->index);
    gw_ranks_send(0, small, sizeof e + (size_t)w + 1);
    return;
  }
  memcpy(m, &h, sizeof h);
  size_t at = sizeof h;
  for (int k = 0; k < NBUF; k++) {
    if (r->len[k]) {
      memcpy(m + at, r->buf[k], r->len[k]);
    }
    at += r->len[k];
  }
  memcpy(m + at, r->why, why);
  gw_ranks_send(0, m, n + why);
  free(m);
}

/* The next result of rank src into r, its buffers pointing into *m. */
static gw_status receive_result(int src, result *r, char **m, size_t *cap)
{
  size_t n;
  gw_status st = gw_ranks_recv(src, m, cap, &n);
  wire h;
  if (st != GW_OK || n < sizeof h) {
    return st != GW_OK ? st : gw_error(GW_ERR_IO, "rank %d: a message too short", src);
  }
  memcpy(&h, *m, sizeof h);
  size_t at = sizeof h;
  r->st = (gw_status)h.st;
  r->index = (long)h.index;
  for (int k = 0; k < NBUF; k++) {
    r->buf[k] = *m + at;
    r->len[k] = (size_t)h.len[k];
    at += r->len[k];
  }
  snprintf(r->why, WHY, "%s", at < n ? *m + at : "");
  return GW_OK;
}

/* Rank above 0: every result of mine to rank 0, then the end (or the error). */
static gw_status send_all(stream *s)
{
  for (;;) {
    result *r = next_local(s);
    send_result(r);
    if (r->st != GW_OK) {
      return r->st == GW_END ? GW_OK : r->st;
    }
    release(s);
  }
}

/* Rank 0: write a frame's rows and hand its aux to the command. */
static gw_status commit(stream *s, const result *r)
{
  const gw_cli_frames *job = s->job;
  for (int k = 0; k < job->nout; k++) {
    if (job->out[k] && r->len[k]) {
      fwrite(r->buf[k], 1, r->len[k], job->out[k]); /* errors: at the file's commit */
    }
  }
  gw_status st = job->commit ? job->commit(job->ctx, r->index, r->buf[AUX], r->len[AUX]) : GW_OK;
  return st == GW_OK ? st : gw_cli_frame_error(st, s->src->in, r->index);
}

/* Rank 0: the results in frame order, selected frame g from rank g mod P. */
static gw_status gather(stream *s, long *nframes)
{
  gw_progress p;
  gw_progress_begin(&p, s->job->label, s->src->idx ? (double)s->src->nidx : 0, s->src->quiet);
  char *m = NULL;
  size_t cap = 0;
  result in;
  gw_status st = GW_OK;
  for (long g = 0; st == GW_OK; g++) {
    int owner = (int)(g % s->size);
    result *r = owner == 0 ? next_local(s) : &in;
    if (owner > 0 && (st = receive_result(owner, &in, &m, &cap)) != GW_OK) {
      break;
    }
    if (r->st == GW_END) { /* everyone else has sent its end too, or is about to */
      for (int k = 1; st == GW_OK && k < s->size; k++) {
        st = k == owner ? GW_OK : receive_result(k, &in, &m, &cap);
        if (st == GW_OK && in.st != GW_END) { /* a frame it could not even skip */
          st = gw_error(in.st, "rank %d: %s", k, in.why);
        }
      }
      break;
    }
    if (r->st != GW_OK) {
      st = s->size > 1 ? gw_error(r->st, "rank %d: %s", owner, r->why)
                       : gw_error(r->st, "%s", r->why);
      break;
    }
    st = commit(s, r);
    if (owner == 0) {
      release(s);
    }
    gw_progress_update(&p, (double)++*nframes);
  }
  gw_progress_end(&p);
  free(m);
  if (st == GW_OK && *nframes == 0) {
    st = gw_error(GW_ERR_RANGE, "%s: the selection matched no frames", s->src->in);
  }
  return st;
}

gw_status gw_cli_frames_run(const gw_cli_source *src, const gw_cli_frames *job, gw_status ready,
                            long *nframes)
{
  *nframes = 0;
  if ((ready = gw_cli_agree(ready)) != GW_OK) {
    return ready;
  }
  stream s;
  gw_status st = stream_open(&s, src, job);
  st = gw_cli_agree(st == GW_OK ? start_workers(&s) : st);
  if (st == GW_OK) {
    unfinished = s.size > 1;
    st = s.rank == 0 ? gather(&s, nframes) : send_all(&s);
  }
  stream_close(&s);
  if (s.rank > 0 && unfinished) {
    if (st != GW_OK) {
      gw_ranks_hold(); /* rank 0 reports this rank's error and ends the job */
    }
    gw_ranks_end(); /* rank 0 writes every output: this rank's part is done */
    exit(GW_EXIT_OK);
  }
  unfinished = unfinished && st != GW_OK;
  return st;
}

int gw_cli_frames_finish(int rc)
{
  if (unfinished) {
    gw_ranks_abort(rc); /* the other ranks are still at their frames */
  }
  return rc;
}

const char *gw_cli_out_path(const char *path)
{
  return path && gw_ranks_rank() > 0 ? "/dev/null" : path;
}

gw_status gw_cli_json_to_aux(FILE *aux, const cJSON *o)
{
  char *text = o ? cJSON_PrintUnformatted(o) : NULL;
  if (o && !text) {
    return gw_error(GW_ERR_NOMEM, "out of memory printing JSON");
  }
  if (text) {
    fputs(text, aux);
  }
  free(text);
  return GW_OK;
}

gw_status gw_cli_json_from_aux(cJSON *array, const char *aux, size_t n)
{
  if (n == 0) {
    return GW_OK;
  }
  cJSON *o = cJSON_ParseWithLength(aux, n);
  if (!o) {
    return gw_error(GW_ERR_NOMEM, "a frame's JSON summary could not be read back");
  }
  cJSON_AddItemToArray(array, o);
  return GW_OK;
}

gw_status gw_cli_aux_take(const char *aux, size_t n, void *dst, size_t size, const char *what)
{
  if (n != size) {
    return gw_error(GW_ERR_IO, "a frame's %s came back cut short (%zu of %zu bytes)", what, n,
                    size);
  }
  memcpy(dst, aux, size);
  return GW_OK;
}
