/* sim/checkpoint.c -- exact checkpoints: a text file with every position as a C99 hex float,
 * the supports, the generator's raw state and how far the outputs got, so a resumed run
 * continues bit for bit. */
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "gw_sim.h"

#define GW_CKPT_MAGIC "granwave-checkpoint 2"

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
  uint64_t h = 0xcbf29ce484222325ULL;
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

gw_status gw_sim_checkpoint_save(const char *path, const gw_sim_params *p, const gw_sim_state *s,
                                 const gw_run *r, long traj_bytes, long log_bytes)
{
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st != GW_OK) {
    return st;
  }
  FILE *fp = af.fp;
  fprintf(fp, "%s\nfingerprint %016" PRIx64 "\nshake %lld\nn %zu\n", GW_CKPT_MAGIC,
          gw_sim_fingerprint(p, r, s->n), s->shake, s->n);
  fprintf(fp, "traj_bytes %ld\nlog_bytes %ld\nrng ", traj_bytes, log_bytes);
  st = gw_rng_save(s->rng, fp);
  for (size_t i = 0; i < s->n && st == GW_OK; i++) {
    const double *x = s->pos + 3 * i;
    const int *t = s->sup + 3 * i;
    fprintf(fp, "%lld %a %a %a %d %d %d\n", s->id[i], x[0], x[1], x[2], t[0], t[1], t[2]);
  }
  fputs("end\n", fp);
  if (st != GW_OK) {
    gw_afile_abort(&af);
    return st;
  }
  return gw_afile_commit(&af);
}

/* Read the next word and check that it is key. */
static int key_is(FILE *fp, const char *key)
{
  char k[64];
  return fscanf(fp, "%63s", k) == 1 && strcmp(k, key) == 0;
}

static gw_status read_spheres(FILE *fp, const char *path, gw_sim_state *s)
{
  for (size_t i = 0; i < s->n; i++) {
    double *x = s->pos + 3 * i;
    int *t = s->sup + 3 * i;
    if (fscanf(fp, "%lld %la %la %la %d %d %d", &s->id[i], &x[0], &x[1], &x[2], &t[0], &t[1],
               &t[2]) != 7) {
      return gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: bad line for sphere %zu", i);
    }
    for (int k = 0; k < 3; k++) {
      if (t[k] >= (int)s->n || t[k] < GW_SUP_NONE) {
        return gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: bad support of sphere %zu", i);
      }
    }
  }
  char end[8];
  if (fscanf(fp, "%7s", end) != 1 || strcmp(end, "end") != 0) {
    return gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: truncated (no end marker)");
  }
  return GW_OK;
}

gw_status gw_sim_checkpoint_load(const char *path, const gw_sim_params *p, gw_sim_state *s,
                                 const gw_run *r, long *traj_bytes, long *log_bytes)
{
  FILE *fp = fopen(path, "r");
  if (!fp) {
    return gw_error_at(GW_ERR_IO, path, 0, "cannot open checkpoint");
  }
  char magic[64] = "";
  uint64_t fp_have = 0;
  long long shake = 0;
  size_t n = 0;
  gw_status st = GW_OK;
  if (!fgets(magic, sizeof magic, fp) || strncmp(magic, GW_CKPT_MAGIC, strlen(GW_CKPT_MAGIC))) {
    int older = strncmp(magic, "granwave-checkpoint ", 20) == 0;
    st = gw_error_at(GW_ERR_FORMAT, path, 1,
                     older ? "checkpoint of another granwave version (this one reads format 2)"
                           : "not a granwave checkpoint");
  } else if (!key_is(fp, "fingerprint") || fscanf(fp, "%" SCNx64, &fp_have) != 1 ||
             !key_is(fp, "shake") || fscanf(fp, "%lld", &shake) != 1 || !key_is(fp, "n") ||
             fscanf(fp, "%zu", &n) != 1 ||
             !key_is(fp, "traj_bytes") || fscanf(fp, "%ld", traj_bytes) != 1 ||
             !key_is(fp, "log_bytes") || fscanf(fp, "%ld", log_bytes) != 1) {
    st = gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: malformed header");
  } else if (n != s->n || fp_have != gw_sim_fingerprint(p, r, s->n)) {
    st = gw_error_at(GW_ERR_ARG, path, 0,
                     "checkpoint does not match this run (different input, parameters, "
                     "schedule or seed)");
  } else if (shake < 0 || shake > r->sched.total) {
    st = gw_error_at(GW_ERR_ARG, path, 0, "checkpoint at shake %lld is outside the schedule", shake);
  } else {
    char key[8];
    if (fscanf(fp, "%7s", key) != 1 || strcmp(key, "rng") != 0 || fgetc(fp) != ' ') {
      st = gw_error_at(GW_ERR_FORMAT, path, 0, "checkpoint: missing generator state");
    } else {
      st = gw_rng_load(s->rng, fp);
    }
  }
  if (st == GW_OK) {
    st = read_spheres(fp, path, s);
  }
  fclose(fp);
  if (st == GW_OK) {
    s->shake = shake;
    st = gw_sim_rebuild_cells(s);
  }
  return st;
}
