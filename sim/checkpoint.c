/* sim/checkpoint.c -- exact checkpoints: a text file with every position as a C99 hex float,
 * the supports, the generator's raw state and how far the outputs got, so a resumed run
 * continues bit for bit.  Its last line is a checksum of all the bytes before it, so a
 * file cut short or edited is told apart from the checkpoint of another run. */
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gw_sim.h"

#define GW_CKPT_MAGIC "granwave-checkpoint 3"
#define GW_CKPT_MAX_BYTES (1L << 30) /* 10^7 spheres at ~90 bytes each */
#define FNV_BASIS 0xcbf29ce484222325ULL

/* FNV-1a over a byte string. */
static uint64_t fnv(uint64_t h, const void *data, size_t len)
{
  const unsigned char *b = data;
  for (size_t i = 0; i < len; i++) {
    h ^= b[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

static uint64_t fnv_text(uint64_t h, const char *fmt_value)
{
  return fnv(h, fmt_value, strlen(fmt_value));
}

uint64_t gw_sim_fingerprint(const gw_sim_params *p, const gw_run *r, size_t n)
{
  char buf[512];
  uint64_t h = FNV_BASIS;
  snprintf(buf, sizeof buf, "%a %a %zu %llu %s %d %a %d %a %a %a %a %d %ld %a|", p->box.lx,
           p->box.ly, n, (unsigned long long)r->seed, p->rng_name ? p->rng_name : "mt19937",
           p->n_sweeps, p->g_mc, (int)p->recomp, p->delta, p->eps_c, p->eps_lat, p->eps_f,
           p->wedged, p->max_rounds, p->seg_max);
  h = fnv_text(h, buf);
  snprintf(buf, sizeof buf, "mc %d %a %a %d|", (int)p->mc_rule, p->mc_reach, p->mc_accept,
           p->mc_max_sweeps);
  h = fnv_text(h, buf);
  const gw_schedule *s = &r->sched;
  snprintf(buf, sizeof buf, "%d %a %lld %lld %lld %d|", s->nends, s->step, s->total, r->every,
           r->realization, r->nat);
  h = fnv_text(h, buf);
  for (int k = 0; k < s->nends; k++) {
    snprintf(buf, sizeof buf, "%a,", s->ends[k]);
    h = fnv_text(h, buf);
  }
  for (int k = 0; k < r->nat; k++) {
    snprintf(buf, sizeof buf, "%a;", r->at[k]);
    h = fnv_text(h, buf);
  }
  return h;
}

/* the body of a checkpoint, into a memory stream (its checksum is known once it is whole) */
static gw_status write_body(FILE *fp, const gw_sim_params *p, const gw_sim_state *s,
                            const gw_run *r, long traj_bytes, long log_bytes)
{
  fprintf(fp, "%s\nfingerprint %016" PRIx64 "\nshake %lld\nn %zu\n", GW_CKPT_MAGIC,
          gw_sim_fingerprint(p, r, s->n), s->shake, s->n);
  fprintf(fp, "traj_bytes %ld\nlog_bytes %ld\nrng ", traj_bytes, log_bytes);
  gw_status st = gw_rng_save(s->rng, fp);
  for (size_t i = 0; i < s->n && st == GW_OK; i++) {
    const double *x = s->pos + 3 * i;
    const int *t = s->sup + 3 * i;
    fprintf(fp, "%lld %a %a %a %d %d %d\n", s->id[i], x[0], x[1], x[2], t[0], t[1], t[2]);
  }
  fputs("end\n", fp);
  return st;
}

gw_status gw_sim_checkpoint_save(const char *path, const gw_sim_params *p, const gw_sim_state *s,
                                 const gw_run *r, long traj_bytes, long log_bytes)
{
  char *buf = NULL;
  size_t len = 0;
  FILE *mem = open_memstream(&buf, &len);
  if (!mem) {
    return gw_error(GW_ERR_NOMEM, "out of memory writing a checkpoint");
  }
  gw_status st = write_body(mem, p, s, r, traj_bytes, log_bytes);
  if (fclose(mem) != 0 && st == GW_OK) {
    st = gw_error(GW_ERR_NOMEM, "out of memory writing a checkpoint");
  }
  gw_afile af;
  if (st == GW_OK && (st = gw_afile_open(path, &af)) == GW_OK) {
    fwrite(buf, 1, len, af.fp);
    fprintf(af.fp, "checksum %016" PRIx64 "\n", fnv(FNV_BASIS, buf, len));
    st = gw_afile_commit(&af);
  }
  free(buf);
  return st;
}

/* ------------------------------------------------------------------ reading */

static gw_status corrupt(const char *path, const char *why)
{
  return gw_error_at(GW_ERR_FORMAT, path, 0, "corrupt or truncated checkpoint file (%s)", why);
}

/* the whole file, NUL-terminated; a NUL inside makes it corrupt */
static gw_status slurp(const char *path, char **out, size_t *len)
{
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    return gw_error_at(GW_ERR_IO, path, 0, "cannot open checkpoint: %s", strerror(errno));
  }
  size_t cap = 1 << 16, n = 0;
  char *buf = malloc(cap + 1);
  gw_status st = buf ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory reading a checkpoint");
  while (st == GW_OK) {
    n += fread(buf + n, 1, cap - n, fp);
    if (n < cap) {
      break;
    }
    char *b = cap >= GW_CKPT_MAX_BYTES ? NULL : realloc(buf, 2 * cap + 1);
    if (!b) {
      st = cap >= GW_CKPT_MAX_BYTES ? corrupt(path, "larger than any checkpoint")
                                    : gw_error(GW_ERR_NOMEM, "out of memory reading a checkpoint");
    }
    buf = b ? b : buf;
    cap *= 2;
  }
  if (st == GW_OK && ferror(fp)) {
    st = gw_error_at(GW_ERR_IO, path, 0, "cannot read checkpoint");
  }
  fclose(fp);
  if (st == GW_OK && memchr(buf, '\0', n)) {
    st = corrupt(path, "NUL byte");
  }
  if (st != GW_OK) {
    free(buf);
    return st;
  }
  buf[n] = '\0';
  *out = buf;
  *len = n;
  return GW_OK;
}

/* the magic line, then the checksum line at the end over everything before it; returns the
 * length of the body the checksum covers */
static gw_status check_integrity(const char *path, const char *buf, size_t len, size_t *body)
{
  size_t m = strlen(GW_CKPT_MAGIC);
  if (len == 0 || (len <= m && !memchr(buf, '\n', len) && !strncmp(buf, GW_CKPT_MAGIC, len))) {
    return corrupt(path, len ? "it ends inside the first line" : "empty file");
  }
  if (strncmp(buf, GW_CKPT_MAGIC, m) != 0 || buf[m] != '\n') {
    int older = strncmp(buf, "granwave-checkpoint ", 20) == 0;
    return gw_error_at(GW_ERR_FORMAT, path, 1,
                       older ? "checkpoint of another granwave version (this one reads format 3)"
                             : "not a granwave checkpoint");
  }
  /* the last line: "checksum" and 16 hex digits */
  static const char key[] = "checksum ";
  size_t tl = sizeof key - 1 + 16 + 1;
  const char *t = len < m + 1 + tl ? NULL : buf + len - tl;
  char *end;
  if (!t || t[-1] != '\n' || strncmp(t, key, sizeof key - 1) != 0 || buf[len - 1] != '\n' ||
      strspn(t + sizeof key - 1, "0123456789abcdef") != 16) {
    return corrupt(path, "no checksum line at its end: the file was cut short or edited");
  }
  uint64_t want = strtoull(t + sizeof key - 1, &end, 16);
  *body = (size_t)(t - buf);
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION /* let a fuzzer reach the parser below */
  if (fnv(FNV_BASIS, buf, *body) != want) {
    return corrupt(path, "its checksum does not match its contents");
  }
#else
  (void)want;
#endif
  return GW_OK;
}

/* a cursor over the body: whitespace-separated words, NUL-terminated in place */
typedef struct cursor {
  char *p, *end;
} cursor;

static char *word(cursor *c)
{
  while (c->p < c->end && (*c->p == ' ' || *c->p == '\n')) {
    c->p++;
  }
  if (c->p >= c->end) {
    return NULL;
  }
  char *w = c->p;
  while (c->p < c->end && *c->p != ' ' && *c->p != '\n') {
    c->p++;
  }
  if (c->p < c->end) {
    *c->p++ = '\0';
  }
  return w;
}

/* "key value" with an integer value in [lo, hi] */
static int key_ll(cursor *c, const char *key, long long lo, long long hi, long long *out)
{
  const char *k = word(c), *v = k && !strcmp(k, key) ? word(c) : NULL;
  return v && gw_parse_ll(v, out) == GW_OK && *out >= lo && *out <= hi;
}

static int word_ll(cursor *c, long long lo, long long hi, long long *out)
{
  const char *v = word(c);
  return v && gw_parse_ll(v, out) == GW_OK && *out >= lo && *out <= hi;
}

static int word_double(cursor *c, double *out)
{
  const char *v = word(c);
  return v && gw_parse_double(v, out) == GW_OK;
}

static gw_status read_spheres(cursor *c, const char *path, gw_sim_state *s)
{
  for (size_t i = 0; i < s->n; i++) {
    double *x = s->pos + 3 * i;
    int *t = s->sup + 3 * i;
    long long sup[3];
    if (!word_ll(c, LLONG_MIN, LLONG_MAX, &s->id[i]) || !word_double(c, &x[0]) ||
        !word_double(c, &x[1]) || !word_double(c, &x[2])) {
      return gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: bad line for sphere %zu", i);
    }
    for (int k = 0; k < 3; k++) {
      if (!word_ll(c, GW_SUP_NONE, (long long)s->n - 1, &sup[k])) {
        return gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: bad support of sphere %zu", i);
      }
      t[k] = (int)sup[k];
    }
    if (!(x[0] >= 0 && x[0] < s->box.lx && x[1] >= 0 && x[1] < s->box.ly && x[2] >= 0.5 - 1e-9)) {
      return gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: sphere %zu is outside the box", i);
    }
  }
  const char *end = word(c);
  if (!end || strcmp(end, "end") != 0 || word(c)) {
    return gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: no end marker after the spheres");
  }
  return GW_OK;
}

/* "rng NAME HEX" up to its newline, through the generator's own reader */
static gw_status read_rng(cursor *c, const char *path, gw_sim_state *s)
{
  const char *k = word(c);
  char *nl = memchr(c->p, '\n', (size_t)(c->end - c->p));
  if (!k || strcmp(k, "rng") != 0 || !nl) {
    return gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: missing generator state");
  }
  FILE *mem = fmemopen(c->p, (size_t)(nl + 1 - c->p), "r");
  if (!mem) {
    return gw_error(GW_ERR_NOMEM, "out of memory reading a checkpoint");
  }
  gw_status st = gw_rng_load(s->rng, mem);
  fclose(mem);
  c->p = nl + 1;
  return st == GW_OK ? GW_OK : gw_error_prefix(GW_ERR_FORMAT, path, 0);
}

static gw_status parse(char *body, size_t len, const char *path, const gw_sim_params *p,
                       gw_sim_state *s, const gw_run *r, long *traj_bytes, long *log_bytes)
{
  cursor c = {body + strlen(GW_CKPT_MAGIC) + 1, body + len};
  const char *k = word(&c), *v = k && !strcmp(k, "fingerprint") ? word(&c) : NULL;
  char *end = NULL;
  uint64_t fp_have = v ? strtoull(v, &end, 16) : 0;
  long long shake, n, tb, lb;
  if (!v || *end || strlen(v) != 16 || !key_ll(&c, "shake", 0, LLONG_MAX, &shake) ||
      !key_ll(&c, "n", 0, LLONG_MAX, &n) || !key_ll(&c, "traj_bytes", 0, LONG_MAX, &tb) ||
      !key_ll(&c, "log_bytes", 0, LONG_MAX, &lb)) {
    return corrupt(path, "malformed header");
  }
  if ((unsigned long long)n != s->n || fp_have != gw_sim_fingerprint(p, r, s->n)) {
    return gw_error_at(GW_ERR_ARG, path, 0,
                       "checkpoint does not match this run (different input, parameters, "
                       "schedule or seed)");
  }
  if (shake > r->sched.total) {
    return gw_error_at(GW_ERR_ARG, path, 0, "checkpoint at shake %lld is outside the schedule",
                       shake);
  }
  gw_status st = read_rng(&c, path, s);
  if (st == GW_OK) {
    st = read_spheres(&c, path, s);
  }
  if (st == GW_OK) {
    s->shake = shake;
    *traj_bytes = (long)tb;
    *log_bytes = (long)lb;
  }
  return st;
}

gw_status gw_sim_checkpoint_load(const char *path, const gw_sim_params *p, gw_sim_state *s,
                                 const gw_run *r, long *traj_bytes, long *log_bytes)
{
  char *buf = NULL;
  size_t len = 0, body = 0;
  gw_status st = slurp(path, &buf, &len);
  if (st != GW_OK) {
    return st;
  }
  st = check_integrity(path, buf, len, &body);
  if (st == GW_OK) {
    st = parse(buf, body, path, p, s, r, traj_bytes, log_bytes);
  }
  free(buf);
  return st == GW_OK ? gw_sim_rebuild_cells(s) : st;
}
