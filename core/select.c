/* core/select.c -- choosing frames by index range, by shake, or by amplitude on a branch. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gw_core.h"

void gw_select_init(gw_select *s)
{
  memset(s, 0, sizeof *s);
  s->stop = -1;
  s->step = 1;
  s->tol = 1e-6;
}

void gw_select_free(gw_select *s)
{
  free(s->shakes);
  free(s->amps);
  s->shakes = NULL;
  s->amps = NULL;
  s->nshake = s->namp = 0;
}

int gw_select_is_all(const gw_select *s)
{
  return !s->by_index && s->nshake == 0 && s->namp == 0;
}

static int parse_part(const char *p, size_t len, long *out)
{
  char buf[32];
  long long v;
  if (len == 0 || len >= sizeof buf) {
    return 0;
  }
  memcpy(buf, p, len);
  buf[len] = '\0';
  if (gw_parse_ll(buf, &v) != GW_OK || v < 0) {
    return 0;
  }
  *out = (long)v;
  return 1;
}

gw_status gw_select_parse_range(gw_select *s, const char *text)
{
  const char *c1 = strchr(text, ':');
  long start = 0, stop = -1, step = 1;
  int ok;
  if (!c1) {
    ok = parse_part(text, strlen(text), &start);
    stop = start + 1;
  } else {
    const char *c2 = strchr(c1 + 1, ':');
    size_t l2 = c2 ? (size_t)(c2 - c1 - 1) : strlen(c1 + 1);
    ok = (c1 == text || parse_part(text, (size_t)(c1 - text), &start)) &&
         (l2 == 0 || parse_part(c1 + 1, l2, &stop)) &&
         (!c2 || parse_part(c2 + 1, strlen(c2 + 1), &step));
    ok = ok && step > 0 && (stop < 0 || stop > start);
  }
  if (!ok) {
    return gw_error(GW_ERR_ARG, "bad frame range \"%s\" (use I, I:J or I:J:K, 0-based, J > I)",
                    text);
  }
  s->by_index = 1;
  s->start = start;
  s->stop = stop;
  s->step = step;
  return GW_OK;
}

/* split a comma list into doubles; integers when as_ll */
static gw_status split_list(const char *text, int as_ll, void **out, int *n)
{
  int cap = 1;
  for (const char *p = text; *p; p++) {
    cap += *p == ',';
  }
  void *v = calloc((size_t)cap, 8);
  char *copy = strdup(text);
  if (!v || !copy) {
    free(v);
    free(copy);
    return gw_error(GW_ERR_NOMEM, "out of memory");
  }
  int k = 0;
  /* every item counts: "1,,2" and a trailing comma are errors, not shorter lists */
  char *t = copy;
  for (;;) {
    char *comma = strchr(t, ',');
    if (comma) {
      *comma = '\0';
    }
    gw_status st = as_ll ? gw_parse_ll(t, (long long *)v + k) : gw_parse_double(t, (double *)v + k);
    if (st != GW_OK) {
      st = *t ? gw_error(GW_ERR_ARG, "bad number \"%s\" in list \"%s\"", t, text)
              : gw_error(GW_ERR_ARG, "empty item %d in list \"%s\"", k + 1, text);
      free(v);
      free(copy);
      return st;
    }
    k++;
    if (!comma) {
      break;
    }
    t = comma + 1;
  }
  free(copy);
  *out = v;
  *n = k;
  return GW_OK;
}

gw_status gw_parse_doubles(const char *text, double **out, int *n)
{
  *out = NULL;
  *n = 0;
  return split_list(text, 0, (void **)out, n);
}

gw_status gw_select_parse_shakes(gw_select *s, const char *text)
{
  free(s->shakes);
  s->shakes = NULL;
  s->nshake = 0;
  return split_list(text, 1, (void **)&s->shakes, &s->nshake);
}

gw_status gw_select_parse_amps(gw_select *s, const char *text)
{
  free(s->amps);
  s->amps = NULL;
  s->namp = 0;
  return split_list(text, 0, (void **)&s->amps, &s->namp);
}

/* ----------------------------------------------------------------- resolve */

typedef struct frame_tag {
  unsigned set;
  long long shake;
  double a;
  char branch[GW_KEY_MAX];
  char ramp[GW_KEY_MAX];
} frame_tag;

/* read every frame header once; positions are skipped, not parsed */
static gw_status scan_tags(const char *path, const gw_read_opts *opts, frame_tag **tags, long *n)
{
  gw_reader *r;
  gw_status st = gw_reader_open(path, opts, &r);
  if (st != GW_OK) {
    return st;
  }
  gw_frame *f = gw_frame_alloc();
  long cap = 64;
  frame_tag *t = malloc((size_t)cap * sizeof *t);
  *n = 0;
  if (!f || !t) {
    st = gw_error(GW_ERR_NOMEM, "out of memory scanning %s", path);
  }
  while (st == GW_OK && (st = gw_reader_skip(r, f)) == GW_OK) {
    if (*n == cap) {
      frame_tag *g = realloc(t, (size_t)(cap *= 2) * sizeof *t);
      if (!g) {
        st = gw_error(GW_ERR_NOMEM, "out of memory scanning %s", path);
        break;
      }
      t = g;
    }
    frame_tag *x = &t[(*n)++];
    x->set = f->meta.set;
    x->shake = f->meta.shake;
    x->a = f->meta.amplitude;
    memcpy(x->branch, f->meta.branch, GW_KEY_MAX);
    memcpy(x->ramp, f->meta.ramp, GW_KEY_MAX);
  }
  gw_frame_free(f);
  gw_reader_close(r);
  if (st != GW_END) {
    free(t);
    return st;
  }
  *tags = t;
  return GW_OK;
}

static int matches_branch(const gw_select *s, const frame_tag *t)
{
  if (!(t->set & GW_META_A)) {
    return 0;
  }
  if (s->branch[0] && strcmp(s->branch, t->branch) != 0) {
    return 0;
  }
  return !s->ramp[0] || strcmp(s->ramp, t->ramp) == 0;
}

static gw_status pick_amplitude(const gw_select *s, const char *path, const frame_tag *t, long n,
                                double a, char *mark)
{
  long best = -1;
  for (long k = 0; k < n; k++) {
    if (matches_branch(s, &t[k]) && (best < 0 || fabs(t[k].a - a) < fabs(t[best].a - a))) {
      best = k;
    }
  }
  const char *b = s->branch[0] ? s->branch : "any", *r = s->ramp[0] ? s->ramp : "any";
  if (best < 0) {
    return gw_error_at(GW_ERR_RANGE, path, 0, "no frame with an amplitude on branch %s, ramp %s", b,
                       r);
  }
  if (fabs(t[best].a - a) > s->tol) {
    char near[32];
    return gw_error_at(
        GW_ERR_RANGE, path, 0,
        "no frame within %g of A=%g on branch %s, ramp %s (nearest: A=%s, frame %ld)", s->tol, a, b,
        r, gw_format_double(t[best].a, near, sizeof near), best);
  }
  mark[best] = 1;
  return GW_OK;
}

static gw_status mark_frames(const gw_select *s, const char *path, const frame_tag *t, long n,
                             char *mark)
{
  if (s->by_index) {
    long stop = s->stop < 0 || s->stop > n ? n : s->stop;
    if (s->start >= n) {
      return gw_error_at(GW_ERR_RANGE, path, 0, "frame %ld asked for, the file has %ld", s->start,
                         n);
    }
    for (long k = s->start; k < stop; k += s->step) {
      mark[k] = 1;
    }
  }
  for (int j = 0; j < s->nshake; j++) {
    int found = 0;
    for (long k = 0; k < n; k++) {
      if ((t[k].set & GW_META_SHAKE) && t[k].shake == s->shakes[j]) {
        mark[k] = 1;
        found = 1;
      }
    }
    if (!found) {
      return gw_error_at(GW_ERR_RANGE, path, 0, "no frame with shake=%lld", s->shakes[j]);
    }
  }
  for (int j = 0; j < s->namp; j++) {
    gw_status st = pick_amplitude(s, path, t, n, s->amps[j], mark);
    if (st != GW_OK) {
      return st;
    }
  }
  return GW_OK;
}

/* the sorted indices of the frames of tags t that s selects */
static gw_status resolve_one(const gw_select *s, const char *path, const frame_tag *t, long n,
                             long **idx, long *nidx)
{
  char *mark = calloc((size_t)n + 1, 1);
  long *out = malloc(((size_t)n + 1) * sizeof *out);
  gw_status st = GW_OK;
  if (!mark || !out) {
    st = gw_error(GW_ERR_NOMEM, "out of memory");
  } else if (gw_select_is_all(s)) {
    memset(mark, 1, (size_t)n);
  } else {
    st = mark_frames(s, path, t, n, mark);
  }
  long m = 0;
  for (long k = 0; st == GW_OK && k < n; k++) {
    if (mark[k]) {
      out[m++] = k;
    }
  }
  free(mark);
  if (st != GW_OK) {
    free(out);
    return st;
  }
  *idx = out;
  *nidx = m;
  return GW_OK;
}

gw_status gw_select_resolve_many(const gw_select *const *sel, int ns, const char *path,
                                 const gw_read_opts *opts, long **idx, long *nidx, int *bad)
{
  for (int k = 0; k < ns; k++) {
    idx[k] = NULL;
    nidx[k] = 0;
  }
  *bad = -1;
  frame_tag *t = NULL;
  long n;
  gw_status st = scan_tags(path, opts, &t, &n);
  for (int k = 0; st == GW_OK && k < ns; k++) {
    st = resolve_one(sel[k], path, t, n, &idx[k], &nidx[k]);
    *bad = st == GW_OK ? -1 : k;
  }
  free(t);
  for (int k = 0; st != GW_OK && k < ns; k++) {
    free(idx[k]);
    idx[k] = NULL;
    nidx[k] = 0;
  }
  return st;
}

gw_status gw_select_resolve(const gw_select *s, const char *path, const gw_read_opts *opts,
                            long **idx, long *nidx)
{
  int bad;
  return gw_select_resolve_many(&s, 1, path, opts, idx, nidx, &bad);
}
