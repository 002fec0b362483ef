/* sim/recompress.c -- stage (c): the cooperative recompression and its sequential control.
 *
 * Cooperative (algorithm.md §3c): in rounds, every MOBILE sphere, lowest first, advances
 * along its exact descent path by at most delta.  At the end of a round the blocked set B
 * (on the base, or with a triple of current contacts passing the cone test) is pruned to
 * its greatest subset S in which every member still has a passing triple drawn from S, the
 * STABLE spheres and the base; S becomes STABLE at once.  Spheres in S that support each
 * other have landed together: an arch.  Moving spheres find their neighbours in Verlet
 * lists rebuilt every skin / (2 delta) rounds, and the contacts a move makes are shared with
 * the spheres it touched, so a round costs one short list scan per moving sphere.
 *
 * Sequential (the control): lowest first, each sphere falls and rolls all the way to rest
 * among the spheres already at rest only, so no sphere is ever supported by one still
 * moving and no arches can form.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

#define GW_PI 3.14159265358979323846
#define GW_SETTLE_MAX 100000 /* advances of one sphere in the sequential mode */

/* Make room for m neighbour images. */
static gw_status reserve_q(gw_sim_state *s, size_t m)
{
  if (m <= s->qcap) {
    return GW_OK;
  }
  size_t cap = 2 * m;
  double *q = realloc(s->qbuf, 3 * cap * sizeof *q);
  if (q) {
    s->qbuf = q;
  }
  int *ix = q ? realloc(s->qidx, cap * sizeof *ix) : NULL;
  if (!ix) {
    return gw_error(GW_ERR_NOMEM, "out of memory for %zu neighbours", m);
  }
  s->qidx = ix;
  s->qcap = cap;
  return GW_OK;
}

/* Which spheres a moving sphere sees: all (map NULL: the state's own cells, or with verlet
 * set each sphere's Verlet list), or those filed in a separate cell list whose entry k is
 * sphere map[k] (the sequential mode's spheres at rest). */
typedef struct rounds rounds;
typedef struct view {
  gw_cells *cells;
  const int *map;
  int verlet; /* 1: moving spheres search their Verlet lists instead (cooperative rounds) */
  int sorted; /* 1: neighbours in index order, as the Verlet lists give them */
  rounds *R;  /* the cooperative round under way, if spheres may sleep (else NULL) */
} view;

/* Sort key: height, then index, so the processing order is reproducible. */
typedef struct zkey {
  double z;
  int i;
} zkey;

static int cmp_zkey(const void *a, const void *b)
{
  const zkey *x = a, *y = b;
  if (x->z != y->z) {
    return x->z < y->z ? -1 : 1;
  }
  return (x->i > y->i) - (x->i < y->i);
}

/* One cooperative round's visiting order, and the sleepers woken during it. */
struct rounds {
  zkey *keys;  /* the awake MOBILE spheres in ascending (height, index) at the round's start */
  size_t m;
  zkey *done;  /* visited this round and still awake, in visiting order */
  size_t nd;
  zkey *late;  /* heap: sleepers woken to be visited later in this round */
  size_t nl;
  int *woke;   /* sleepers woken after their turn (this round's fall made): next round */
  size_t nw;
  zkey cur;    /* the sphere being visited */
  int dorm;    /* 1: spheres in lockstep may sleep (sim/dormant.c) */
  double warn; /* a mover that did not fall purely wakes sleepers this close to its start */
  int near[GW_VERLET_CAP]; /* MOBILE spheres within warn of the visited sphere (gathered) */
  int nnear;
  /* blocked spheres whose surroundings stand still repeat their last outcome (see idle) */
  long long tick;         /* visits so far in this recompression */
  long long *moved_at;    /* n: visit at which each sphere last changed position */
  long long *seen_at;     /* n: visit at which each sphere was last advanced */
  unsigned char *blocked; /* n: 1 if that advance moved it not at all (cleanly) */
  int *own;               /* n: the contacts that advance found (later movers append) */
};

/* Bring sphere j's height to the end of round upto: one subtraction of delta per round it
 * slept through, the arithmetic of repeat_fall, so the bits are those of a visit. */
static void catch_up(double delta, gw_sim_state *s, size_t j, long long upto)
{
  double z = s->pos[3 * j + 2];
  long long k = s->stamp[j];
  for (; k < upto; k++) {
    z -= delta;
  }
  s->pos[3 * j + 2] = z;
  s->stamp[j] = k;
}

/* Sleeper j where the sphere being visited sees it: fallen this round too if it comes first. */
static void catch_up_for(double delta, gw_sim_state *s, const rounds *R, size_t j)
{
  catch_up(delta, s, j, s->round - 1);
  zkey kj = {s->pos[3 * j + 2], (int)j};
  if (cmp_zkey(&kj, &R->cur) < 0) {
    catch_up(delta, s, j, s->round);
  }
}

/* Minimum-image separation b - a along a periodic axis of length l (|b - a| < 1.5 l). */
static double wrap1(double d, double l)
{
  if (d > 0.5 * l) {
    d -= l;
  } else if (d < -0.5 * l) {
    d += l;
  }
  return d;
}

/* x wrapped into [0, l) (a move never takes a centre further than one box away). */
static double wrap_into(double x, double l)
{
  if (x >= l) {
    x -= l;
  } else if (x < 0) {
    x += l;
  }
  return x >= l || x < 0 ? x - l * floor(x / l) : x;
}

/* Minimum image without branches (the same bits as wrap1: d - l, d + l or d). */
static double wrap_nb(double d, double l)
{
  double k = (double)(d > 0.5 * l) - (double)(d < -0.5 * l);
  return d - k * l;
}

/* Neighbours of sphere i within r from its Verlet list, as unwrapped images in s->qbuf
 * (sleepers brought up to date first: with R, delta is the fall of a round).  Written
 * without branches on the distances, which are unpredictable: every entry is stored and
 * only the ones within r are counted (a whole list fits: GW_QBUF_MIN). */
static int gather_verlet(gw_sim_state *s, rounds *R, double delta, size_t i, double r)
{
  const double *x = s->pos + 3 * i;
  const int *l = s->vl + i * GW_VERLET_CAP;
  double r2 = r * r, w2 = R ? R->warn * R->warn : -1;
  int m = 0, nn = 0, near_dummy[GW_VERLET_CAP], *near = R ? R->near : near_dummy;
  for (int k = 0; k < s->nvl[i]; k++) {
    int j = l[k];
    if (R && s->asleep[j]) {
      catch_up_for(delta, s, R, (size_t)j);
    }
    const double *y = s->pos + 3 * (size_t)j;
    double d0 = wrap_nb(y[0] - x[0], s->box.lx), d1 = wrap_nb(y[1] - x[1], s->box.ly);
    double d2z = y[2] - x[2];
    double d2 = d0 * d0 + d1 * d1 + d2z * d2z;
    near[nn] = j; /* for warn_near, should this advance not be a pure fall */
    nn += (d2 <= w2) & s->mobile[j];
    s->qbuf[3 * m] = x[0] + d0;
    s->qbuf[3 * m + 1] = x[1] + d1;
    s->qbuf[3 * m + 2] = x[2] + d2z;
    s->qidx[m] = j;
    m += d2 <= r2;
  }
  if (R) {
    R->nnear = nn;
  }
  return m;
}

/* Sort the m gathered neighbours by sphere index (insertion sort: a few tens). */
static void sort_by_index(gw_sim_state *s, int m)
{
  for (int k = 1; k < m; k++) {
    int j = s->qidx[k], b = k;
    double q[3] = {s->qbuf[3 * k], s->qbuf[3 * k + 1], s->qbuf[3 * k + 2]};
    while (b > 0 && s->qidx[b - 1] > j) {
      s->qidx[b] = s->qidx[b - 1];
      memcpy(s->qbuf + 3 * b, s->qbuf + 3 * (b - 1), sizeof q);
      b--;
    }
    s->qidx[b] = j;
    memcpy(s->qbuf + 3 * b, q, sizeof q);
  }
}

/* Neighbours of point x within r (skipping sphere skip) as unwrapped images in s->qbuf;
 * delta: the fall of a round, for sleepers met in a Verlet list. */
static gw_status gather(gw_sim_state *s, const view *v, const double x[3], double r, size_t skip,
                        double delta, int *m)
{
  if (v->verlet && s->nvl[skip] >= 0) {
    *m = gather_verlet(s, v->R, delta, skip, r);
    return GW_OK;
  }
  gw_status st = v->cells == s->cells ? gw_sim_fresh_cells(s) : GW_OK;
  if (st != GW_OK) {
    return st;
  }
  st = gw_cells_query(v->cells, x, r, v->map ? (size_t)-1 : skip, &s->nb);
  if (st == GW_OK) {
    st = reserve_q(s, s->nb.n);
  }
  if (st != GW_OK) {
    return st;
  }
  for (size_t k = 0; k < s->nb.n; k++) {
    for (int c = 0; c < 3; c++) {
      s->qbuf[3 * k + c] = x[c] + s->nb.d[3 * k + c];
    }
    s->qidx[k] = v->map ? v->map[s->nb.idx[k]] : (int)s->nb.idx[k];
  }
  *m = (int)s->nb.n;
  if (v->sorted) {
    sort_by_index(s, *m); /* the order a Verlet list gives, so lists change nothing */
  }
  return GW_OK;
}

/* A reproducible horizontal angle for the rare sphere balanced exactly on top: a hash of
 * the shake, the step k (the round, or the advance of a sphere in the sequential mode)
 * and the sphere, so it does not depend on which other spheres were advanced before. */
static double tie_angle(const gw_sim_state *s, size_t i, long long k)
{
  uint64_t h = (uint64_t)s->shake * 0x9E3779B97F4A7C15ULL ^ (uint64_t)k * 0xC2B2AE3D27D4EB4FULL ^
               (uint64_t)i * 0x165667B19E3779F9ULL;
  h ^= h >> 31; /* splitmix64's finaliser */
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBULL;
  h ^= h >> 31;
  return 2 * GW_PI * (double)(h >> 11) / 9007199254740992.0;
}

/* Add sphere i to the contact list of sphere j if it is not there yet. */
static void add_contact(gw_sim_state *s, size_t j, int i)
{
  int *c = s->cont + j * GW_MAX_CONTACTS;
  for (int k = 0; k < s->ncont[j]; k++) {
    if (c[k] == i) {
      return;
    }
  }
  if (s->ncont[j] < GW_MAX_CONTACTS) {
    c[s->ncont[j]++] = i;
  }
}

/* Contacts of sphere i at its new position x among the neighbours just gathered; spheres
 * that already moved this round learn of i too, so no second search is needed.  Lists may
 * keep a contact that later moved away: passes() checks distances. */
static void record_contacts(const gw_sim_params *p, gw_sim_state *s, size_t i, const double x[3],
                            int m)
{
  double lim = (1 + p->eps_c) * (1 + p->eps_c);
  int nc = 0;
  for (int k = 0; k < m && nc < GW_MAX_CONTACTS; k++) {
    const double *q = s->qbuf + 3 * k;
    double dx = x[0] - q[0], dy = x[1] - q[1], dz = x[2] - q[2];
    if (dx * dx + dy * dy + dz * dz <= lim) {
      int j = s->qidx[k];
      s->cont[i * GW_MAX_CONTACTS + (size_t)nc++] = j;
      if (s->mobile[j] && s->stamp[j] == s->round) {
        add_contact(s, (size_t)j, (int)i);
      }
    }
  }
  s->ncont[i] = nc;
  s->stamp[i] = s->round;
}

/* Move sphere i by at most budget among the m neighbours just gathered (step k of its
 * recompression, for the tie angle); re-file it. */
static gw_status move_sphere(const gw_sim_params *p, gw_sim_state *s, const view *v, size_t i,
                             double budget, int m, long long k, gw_advance *info)
{
  double *x = s->pos + 3 * i;
  gw_status st = GW_OK;
  double out[3];
  gw_geom_advance(x, s->qbuf, m, budget, p->eps_c, tie_angle(s, i, k), out, info);
  record_contacts(p, s, i, out, m);
  if (info->moved > 0) {
    x[0] = wrap_into(out[0], s->box.lx);
    x[1] = wrap_into(out[1], s->box.ly);
    x[2] = out[2];
    if (v->verlet) {
      s->cells_stale = 1; /* re-filed wholesale when the cells are next needed */
    } else if (i < s->filed) {
      st = gw_cells_update(s->cells, i);
    }
  }
  return st;
}

/* Gather the neighbours within reach of a move of at most budget, then move. */
static gw_status advance_sphere(const gw_sim_params *p, gw_sim_state *s, const view *v, size_t i,
                                double budget, long long k, gw_advance *info)
{
  int m;
  gw_status st = gather(s, v, s->pos + 3 * i, 1 + budget + 2 * p->eps_c, i, p->delta, &m);
  return st == GW_OK ? move_sphere(p, s, v, i, budget, m, k, info) : st;
}

/* Record the contacts of sphere i (centres within 1 + eps_c) in s->cont. */
static gw_status find_contacts(const gw_sim_params *p, gw_sim_state *s, const view *v, size_t i)
{
  int m;
  gw_status st = gather(s, v, s->pos + 3 * i, 1 + p->eps_c, i, p->delta, &m);
  if (st != GW_OK) {
    return st;
  }
  int nc = 0;
  for (int k = 0; k < m && nc < GW_MAX_CONTACTS; k++) {
    s->cont[i * GW_MAX_CONTACTS + (size_t)nc++] = s->qidx[k];
  }
  s->ncont[i] = nc;
  return GW_OK;
}

/* Which contacts may support: 0 any, 1 STABLE or in S, 2 STABLE only. */
enum { ALLOW_ANY = 0, ALLOW_S = 1, ALLOW_STABLE = 2 };

/* Does sphere i rest on the base or on a passing triple of its allowed contacts?  tri gets
 * the supports (sphere indices, or GW_SUP_BASE first). */
static int passes(const gw_sim_params *p, const gw_sim_state *s, size_t i, int allow, int tri[3])
{
  const double *x = s->pos + 3 * i;
  if (x[2] <= 0.5 + p->eps_c) {
    tri[0] = GW_SUP_BASE;
    tri[1] = tri[2] = GW_SUP_NONE;
    return 1;
  }
  int nc = s->ncont[i], ok[GW_MAX_CONTACTS], loc[3];
  if (nc < 3) {
    return 0; /* most moving spheres: nothing to test */
  }
  const int *c = s->cont + i * GW_MAX_CONTACTS;
  double nrm[3 * GW_MAX_CONTACTS];
  int usable = 0;
  for (int k = 0; k < nc; k++) {
    int j = c[k];
    const double *y = s->pos + 3 * (size_t)j; /* contacts: far inside half the box */
    double d[3] = {wrap1(x[0] - y[0], s->box.lx), wrap1(x[1] - y[1], s->box.ly), x[2] - y[2]};
    double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int a = 0; a < 3; a++) {
      nrm[3 * k + a] = d[a] / r;
    }
    ok[k] = r <= 1 + p->eps_c &&
            (allow == ALLOW_ANY || !s->mobile[j] || (allow == ALLOW_S && s->in_s[j]));
    usable += ok[k];
  }
  if (usable < 3) {
    return 0;
  }
  /* supports from below or the side first; a sphere wedged under others (its cone needs a
   * contact above -eps_lat) may use any contact when p->wedged allows it */
  if (!gw_geom_stable_triple(nrm, nc, ok, p->eps_lat, p->eps_f, loc) &&
      !(p->wedged && gw_geom_stable_triple(nrm, nc, ok, 1.0, p->eps_f, loc))) {
    return 0;
  }
  for (int k = 0; k < 3; k++) {
    tri[k] = c[loc[k]];
  }
  return 1;
}

/* Insertion sort of keys by (height, index): nearly linear on the previous round's order,
 * since spheres move at most delta per round. */
static void insertion_sort(zkey *keys, size_t m)
{
  for (size_t a = 1; a < m; a++) {
    zkey x = keys[a];
    size_t b = a;
    while (b > 0 && cmp_zkey(&keys[b - 1], &x) > 0) {
      keys[b] = keys[b - 1];
      b--;
    }
    keys[b] = x;
  }
}

/* The next round's order: this round's visited spheres still MOBILE and awake (nearly
 * sorted), merged with the woken ones (sorted here); then R->keys holds it. */
static void next_order(const gw_sim_state *s, rounds *R)
{
  size_t m = 0, nx = 0;
  for (size_t a = 0; a < R->nd; a++) {
    int i = R->done[a].i;
    if (s->mobile[i]) {
      R->keys[m].i = i;
      R->keys[m++].z = s->pos[3 * (size_t)i + 2];
    }
  }
  insertion_sort(R->keys, m);
  for (size_t a = 0; a < R->nw; a++) {
    int i = R->woke[a];
    if (s->mobile[i]) {
      R->late[nx].i = i; /* the heap is empty between rounds: scratch */
      R->late[nx++].z = s->pos[3 * (size_t)i + 2];
    }
  }
  qsort(R->late, nx, sizeof *R->late, cmp_zkey);
  size_t a = 0, b = 0, k = 0;
  while (a < m || b < nx) {
    int first = b >= nx || (a < m && cmp_zkey(&R->keys[a], &R->late[b]) < 0);
    R->done[k++] = first ? R->keys[a++] : R->late[b++];
  }
  zkey *t = R->keys;
  R->keys = R->done;
  R->done = t;
  R->m = k;
  R->nd = R->nw = 0;
}

/* The late heap: push and pop (a min-heap on (height, index)). */
static void late_push(rounds *R, zkey e)
{
  size_t k = R->nl++;
  while (k > 0 && cmp_zkey(&e, &R->late[(k - 1) / 2]) < 0) {
    R->late[k] = R->late[(k - 1) / 2];
    k = (k - 1) / 2;
  }
  R->late[k] = e;
}

static zkey late_pop(rounds *R)
{
  zkey top = R->late[0], e = R->late[--R->nl];
  size_t k = 0;
  for (;;) {
    size_t c = 2 * k + 1;
    if (c >= R->nl) {
      break;
    }
    if (c + 1 < R->nl && cmp_zkey(&R->late[c + 1], &R->late[c]) < 0) {
      c++;
    }
    if (cmp_zkey(&R->late[c], &e) >= 0) {
      break;
    }
    R->late[k] = R->late[c];
    k = c;
  }
  if (R->nl > 0) {
    R->late[k] = e;
  }
  return top;
}

/* The MOBILE spheres in ascending height into keys; returns their number. */
static size_t mobile_by_height(const gw_sim_state *s, zkey *keys)
{
  size_t m = 0;
  for (size_t i = 0; i < s->n; i++) {
    if (s->mobile[i]) {
      keys[m].z = s->pos[3 * i + 2];
      keys[m].i = (int)i;
      m++;
    }
  }
  qsort(keys, m, sizeof *keys, cmp_zkey);
  return m;
}

/* Every sphere MOBILE except those on the base, which are STABLE at once. */
static size_t start_recompression(const gw_sim_params *p, gw_sim_state *s)
{
  size_t nmob = 0;
  for (size_t i = 0; i < s->n; i++) {
    int *t = s->sup + 3 * i;
    s->in_s[i] = 0;
    s->fell[i] = 0;
    s->rigid[i] = 0; /* no list yet to keep */
    if (s->pos[3 * i + 2] <= 0.5 + p->eps_c) {
      s->pos[3 * i + 2] = 0.5; /* within contact of the base: on it */
      s->mobile[i] = 0;
      t[0] = GW_SUP_BASE;
      t[1] = t[2] = GW_SUP_NONE;
    } else {
      s->mobile[i] = 1;
      t[0] = t[1] = t[2] = GW_SUP_NONE;
      nmob++;
    }
  }
  return nmob;
}

/* Scratch of the pruning worklist, sized once per recompression. */
typedef struct prune_work {
  int *bpos;             /* n: position in B of each member */
  int *start;            /* n + 1: reverse contacts of B[k] are edge[start[k] .. start[k+1]) */
  int *edge;             /* positions in B of the members that list B[k] as a contact */
  size_t ecap;           /* capacity of edge */
  int *queue;            /* n: circular worklist of positions in B */
  unsigned char *queued; /* n: 1 while a position waits in the queue */
} prune_work;

static gw_status prune_work_alloc(prune_work *w, size_t n)
{
  n = n ? n : 1;
  w->bpos = malloc(n * sizeof *w->bpos);
  w->start = malloc((n + 1) * sizeof *w->start);
  w->queue = malloc(n * sizeof *w->queue);
  w->queued = malloc(n);
  w->ecap = 0;
  w->edge = NULL;
  return w->bpos && w->start && w->queue && w->queued
             ? GW_OK
             : gw_error(GW_ERR_NOMEM, "out of memory in recompression");
}

static void prune_work_free(prune_work *w)
{
  free(w->bpos);
  free(w->start);
  free(w->queue);
  free(w->queued);
  free(w->edge);
}

/* Reverse contacts within B: who would need re-testing if B[k] left S.  Members of B are
 * exactly the spheres with in_s set (in_s is cleared at the end of every round). */
static gw_status reverse_contacts(const gw_sim_state *s, const int *B, size_t nb, prune_work *w)
{
  for (size_t k = 0; k < nb; k++) {
    w->bpos[B[k]] = (int)k;
    w->start[k] = 0;
  }
  w->start[nb] = 0;
  size_t ne = 0;
  for (size_t k = 0; k < nb; k++) {
    const int *c = s->cont + (size_t)B[k] * GW_MAX_CONTACTS;
    for (int a = 0; a < s->ncont[B[k]]; a++) {
      if (s->in_s[c[a]]) {
        w->start[w->bpos[c[a]] + 1]++;
        ne++;
      }
    }
  }
  if (ne > w->ecap) {
    int *e = realloc(w->edge, 2 * ne * sizeof *e);
    if (!e) {
      return gw_error(GW_ERR_NOMEM, "out of memory in recompression");
    }
    w->edge = e;
    w->ecap = 2 * ne;
  }
  for (size_t k = 0; k < nb; k++) {
    w->start[k + 1] += w->start[k];
    w->queue[k] = w->start[k]; /* fill cursor; the queue is set up after */
  }
  for (size_t k = 0; k < nb; k++) {
    const int *c = s->cont + (size_t)B[k] * GW_MAX_CONTACTS;
    for (int a = 0; a < s->ncont[B[k]]; a++) {
      if (s->in_s[c[a]]) {
        w->edge[w->queue[w->bpos[c[a]]]++] = (int)k;
      }
    }
  }
  return GW_OK;
}

/* Greatest fixed point: drop members of B until each keeps a triple within S, STABLE, base.
 * The fixed point is unique (dropping a sphere can only make others fail), so a worklist
 * that re-tests only the members touching a dropped sphere gives the same S as repeated
 * sweeps over all of B -- which at N = 10^5 took as many sweeps as the longest chain. */
static gw_status prune_to_fixed_point(const gw_sim_params *p, gw_sim_state *s, const int *B,
                                      size_t nb, prune_work *w)
{
  gw_status rc = reverse_contacts(s, B, nb, w);
  if (rc != GW_OK || nb == 0) {
    return rc;
  }
  for (size_t k = 0; k < nb; k++) {
    w->queue[k] = (int)k;
    w->queued[k] = 1;
  }
  size_t head = 0, len = nb;
  int tri[3];
  while (len > 0) {
    int k = w->queue[head];
    head = head + 1 == nb ? 0 : head + 1;
    len--;
    w->queued[k] = 0;
    size_t i = (size_t)B[k];
    if (!s->in_s[i] || passes(p, s, i, ALLOW_S, tri)) {
      continue;
    }
    s->in_s[i] = 0;
    for (int e = w->start[k]; e < w->start[k + 1]; e++) {
      int kk = w->edge[e];
      if (s->in_s[B[kk]] && !w->queued[kk]) {
        w->queue[(head + len) % nb] = kk;
        w->queued[kk] = 1;
        len++;
      }
    }
  }
  return GW_OK;
}

/* Verlet lists of the m mobile spheres: every sphere within 1 + delta + skin, so the
 * searches of the next rounds stay exact while no two spheres together moved more than skin
 * (sim/verlet.c; sorted by index, so how they are built cannot change a trajectory). */
static gw_status build_verlet(const gw_sim_params *p, gw_sim_state *s, size_t m, double skin)
{
  return gw_sim_verlet_build(s, 1 + p->delta + 2 * p->eps_c + skin, m, p->lockstep);
}

/* The Verlet skin: p->skin as far as the box allows; 0 turns the lists off. */
static double verlet_skin(const gw_sim_params *p, const gw_sim_state *s)
{
  double room = 0.5 * fmin(s->box.lx, s->box.ly) - (1 + p->delta + 2 * p->eps_c) - 1e-6;
  double skin = fmin(p->skin, room);
  return skin >= 4 * p->delta ? skin : 0; /* lists pay off only if they last a few rounds */
}

/* Can sphere i repeat last round's free fall without looking?  It fell the full delta
 * touching nothing, and every sphere in its Verlet list (a superset of all it can reach) is
 * moving in lockstep: it fell the full delta touching nothing in the same relative order
 * (this round if already processed, else last round).  Then i sees exactly the relative
 * configuration of its last advance, and that advance -- a pure fall by delta -- repeats
 * bit for bit.  This skips the search and geometry for the bulk of a falling bed. */
static int fell_last_round(const gw_sim_params *p, const gw_sim_state *s, size_t i)
{
  return s->fell[i] && s->pos[3 * i + 2] - p->delta > 0.5 + p->eps_c;
}

static int in_lockstep(const gw_sim_params *p, const gw_sim_state *s, size_t i)
{
  if (!fell_last_round(p, s, i) || s->nvl[i] < 0) {
    return 0;
  }
  /* j is in lockstep iff it is MOBILE and fell purely this round if already processed,
   * else last round.  Every MOBILE sphere is advanced every round and one at rest has
   * fell = 0, so that is fell[j]: one byte per neighbour */
  const int *l = s->vl + i * GW_VERLET_CAP;
  unsigned char all = 1;
  for (int k = 0; k < s->nvl[i]; k++) {
    all &= s->fell[l[k]];
  }
  return all;
}

/* The same test on the m neighbours within reach just gathered, when a neighbour further
 * out (in the list, not in reach) broke the lockstep: the advance sees only these, at the
 * relative places of its last advance (they fell with it), so that pure fall repeats. */
static int reach_in_lockstep(const gw_sim_params *p, const gw_sim_state *s, size_t i, int m)
{
  if (!fell_last_round(p, s, i)) {
    return 0;
  }
  for (int k = 0; k < m; k++) {
    if (!s->fell[s->qidx[k]]) {
      return 0;
    }
  }
  return 1;
}

/* Sphere i repeats its free fall by delta (see in_lockstep). */
static void repeat_fall(const gw_sim_params *p, gw_sim_state *s, size_t i)
{
  s->pos[3 * i + 2] -= p->delta; /* exactly what the fall path gives: p0 + delta * (-1) */
  s->ncont[i] = 0;
  s->stamp[i] = s->round;
  s->fell[i] = 1;
  s->cells_stale = 1;
}

/* Note the spheres that sphere i's move may let pass the stability test: i itself when on
 * the base or with three contacts, and the spheres it touched that now have three.  Only
 * these can pass, so the test runs on them and not on every moving sphere; in_s marks
 * them (2) so none is listed twice. */
static void note_candidates(const gw_sim_params *p, gw_sim_state *s, size_t i, int *cand,
                            size_t *nc)
{
  if ((s->pos[3 * i + 2] <= 0.5 + p->eps_c || s->ncont[i] >= 3) && !s->in_s[i]) {
    s->in_s[i] = 2;
    cand[(*nc)++] = (int)i;
  }
  const int *c = s->cont + i * GW_MAX_CONTACTS;
  for (int k = 0; k < s->ncont[i]; k++) {
    size_t j = (size_t)c[k];
    if (s->mobile[j] && s->stamp[j] == s->round && s->ncont[j] >= 3 && !s->in_s[j]) {
      s->in_s[j] = 2;
      cand[(*nc)++] = (int)j;
    }
  }
}

/* Sleeper j is woken: visited later in this round if its turn has not come, else from the
 * next round on (its fall of this round made).  Its list is the last build's. */
static void wake(double delta, gw_sim_state *s, rounds *R, size_t j)
{
  s->asleep[j] = 0;
  R->moved_at[j] = R->tick; /* it fell while asleep */
  if (s->vat[j] != s->vbuild) {
    gw_sim_verlet_one(s, j);
  }
  catch_up_for(delta, s, R, j);
  if (s->stamp[j] == s->round) {
    R->woke[R->nw++] = (int)j;
  } else {
    zkey e = {s->pos[3 * j + 2], (int)j};
    late_push(R, e);
  }
}

/* Sphere i just moved in some way other than a pure fall, so the spheres near it can no
 * longer count on lockstep: sleepers wake, the awake ones may not fall asleep this round.
 * Near: within reach + 2 delta of where i started (R->near, found by the gather), which
 * holds every sphere within reach + delta of where it ended -- enough for this round and
 * for the next one's approach before i moves again (sim/dormant.c).  The lists reach that
 * far (see recompress_coop). */
static void warn_near(const gw_sim_params *p, gw_sim_state *s, rounds *R)
{
  for (int k = 0; k < R->nnear; k++) {
    size_t j = (size_t)R->near[k];
    if (s->asleep[j]) {
      wake(p->delta, s, R, j);
    } else {
      gw_sim_dorm_warn(s, j, s->round);
    }
  }
}

/* The next sphere of the round: the lower of the sorted order and the woken sleepers. */
static int next_visit(rounds *R, size_t *k, zkey *e)
{
  if (R->nl > 0 && (*k >= R->m || cmp_zkey(&R->late[0], &R->keys[*k]) < 0)) {
    *e = late_pop(R);
  } else if (*k < R->m) {
    *e = R->keys[(*k)++];
  } else {
    return 0;
  }
  return 1;
}

/* Has nothing in sphere i's list moved (or slept, which is falling) since i was last
 * advanced, by a move that went nowhere?  Then that advance repeats exactly: the same
 * blocked outcome and the same contacts, for the same neighbours at the same places.
 * Sleeping spheres count as moving, so no sleeper can come near unwarned meanwhile. */
static int still_blocked(const gw_sim_state *s, const rounds *R, size_t i)
{
  if (!R->blocked[i] || s->nvl[i] < 0) {
    return 0;
  }
  const int *l = s->vl + i * GW_VERLET_CAP;
  long long since = R->seen_at[i];
  int changed = 0;
  for (int k = 0; k < s->nvl[i]; k++) {
    changed |= s->asleep[l[k]] | (R->moved_at[l[k]] >= since);
  }
  return !changed;
}

/* Sphere i repeats its last advance, which went nowhere (see still_blocked): its contacts
 * are its own ones again, shared as record_contacts would, and it is a candidate again. */
static void repeat_blocked(const gw_sim_params *p, gw_sim_state *s, rounds *R, size_t i,
                           size_t *nc)
{
  s->ncont[i] = R->own[i]; /* drop what later movers appended */
  const int *c = s->cont + i * GW_MAX_CONTACTS;
  for (int k = 0; k < s->ncont[i]; k++) {
    size_t j = (size_t)c[k];
    if (s->mobile[j] && s->stamp[j] == s->round) {
      add_contact(s, j, (int)i);
    }
  }
  s->stamp[i] = s->round;
  s->rigid[i] = 0;
  note_candidates(p, s, i, s->cand, nc);
}

/* Visit sphere i: repeat its fall in lockstep or its blocked stay, or gather and advance
 * it exactly. */
static gw_status visit(const gw_sim_params *p, gw_sim_state *s, rounds *R, size_t i, int verlet,
                       gw_recomp_stats *st, size_t *nc, double *moved)
{
  view all = {s->cells, NULL, verlet, 1, R->dorm ? R : NULL};
  long long now = ++R->tick;
  if (R->dorm && still_blocked(s, R, i)) {
    repeat_blocked(p, s, R, i, nc);
    R->seen_at[i] = now;
    st->idle_moves++;
    return GW_OK;
  }
  int m_near = 0, repeat = verlet && p->lockstep && in_lockstep(p, s, i);
  if (!repeat) {
    gw_status rc = gather(s, &all, s->pos + 3 * i, 1 + p->delta + 2 * p->eps_c, i, p->delta,
                          &m_near);
    if (rc != GW_OK) {
      return rc;
    }
    repeat = p->lockstep && reach_in_lockstep(p, s, i, m_near);
  }
  if (repeat) {
    repeat_fall(p, s, i);
    R->moved_at[i] = now;
    R->blocked[i] = 0;
    *moved += p->delta;
    st->lockstep_moves++;
    return GW_OK;
  }
  gw_advance info;
  gw_status rc = move_sphere(p, s, &all, i, p->delta, m_near, st->rounds, &info);
  *moved += info.moved;
  R->seen_at[i] = now;
  R->moved_at[i] = info.moved > 0 ? now : R->moved_at[i];
  R->blocked[i] = info.moved == 0 && info.overlap_rejects == 0 && !info.stuck;
  R->own[i] = s->ncont[i];
  /* a single free-fall segment of the full step, touching nothing at its end */
  int pure = info.mode == GW_MODE_FALL && info.nsteps == 1 && info.moved == p->delta &&
             s->ncont[i] == 0;
  s->fell[i] = (unsigned char)pure;
  s->rigid[i] &= (unsigned char)pure;
  st->idle_moves += info.moved == 0;
  st->overlap_rejects += info.overlap_rejects;
  st->stuck_moves += info.stuck;
  note_candidates(p, s, i, s->cand, nc);
  if (R->dorm && !pure) {
    warn_near(p, s, R);
  }
  return rc;
}

/* Stabilise the greatest self-supporting part of the blocked set (the nc candidates);
 * *newly gets how many became STABLE. */
static gw_status stabilise(const gw_sim_params *p, gw_sim_state *s, const rounds *R, size_t nc,
                           int *B, prune_work *w, size_t *newly)
{
  size_t nb = 0;
  int tri[3];
  for (size_t k = 0; k < nc; k++) {
    size_t i = (size_t)s->cand[k];
    s->in_s[i] = passes(p, s, i, ALLOW_ANY, tri);
    if (s->in_s[i]) {
      B[nb++] = (int)i;
    }
  }
  gw_status rc = prune_to_fixed_point(p, s, B, nb, w);
  if (rc != GW_OK) {
    return rc;
  }
  *newly = 0;
  for (size_t k = 0; k < nb; k++) {
    size_t i = (size_t)B[k];
    if (s->in_s[i]) {
      passes(p, s, i, ALLOW_S, s->sup + 3 * i);
    }
  }
  for (size_t k = 0; k < nb; k++) {
    size_t i = (size_t)B[k];
    if (s->in_s[i]) {
      s->mobile[i] = 0;
      s->fell[i] = 0; /* at rest: never in lockstep (in_lockstep relies on this) */
      (*newly)++;
      if (R->dorm) {
        gw_sim_dorm_landed(s, i);
      }
    }
    s->in_s[i] = 0;
  }
  return GW_OK;
}

/* One cooperative round: visit the awake MOBILE spheres (and the sleepers woken on the way)
 * lowest first, count the sleepers' falls (nmob - visits of them), then stabilise. */
static gw_status coop_round(const gw_sim_params *p, gw_sim_state *s, rounds *R, size_t nmob,
                            int *B, prune_work *w, gw_recomp_stats *st, size_t *newly,
                            double *moved, int verlet)
{
  gw_status rc = GW_OK;
  size_t nc = 0, k = 0, visits = 0;
  zkey e;
  *moved = 0;
  while (rc == GW_OK && next_visit(R, &k, &e)) {
    size_t i = (size_t)e.i;
    R->cur = e;
    st->moves++;
    visits++;
    rc = visit(p, s, R, i, verlet, st, &nc, moved);
    if (rc == GW_OK && R->dorm && s->fell[i] && gw_sim_dorm_may_sleep(s, i, s->round)) {
      rc = gw_sim_dorm_sleep(s, i, s->round);
    } else {
      R->done[R->nd++] = e;
    }
  }
  size_t slept = nmob - visits; /* fell by delta in lockstep, unvisited */
  st->moves += (long)slept;
  st->lockstep_moves += (long)slept;
  st->slept_moves += (long)slept;
  *moved += (double)slept * p->delta;
  for (size_t a = 0; a < nc && rc != GW_OK; a++) {
    s->in_s[s->cand[a]] = 0;
  }
  return rc == GW_OK ? stabilise(p, s, R, nc, B, w, newly) : rc;
}

/* Spheres still MOBILE at the end are frozen where they are (a counted diagnostic). */
static long freeze_rest(gw_sim_state *s)
{
  long frozen = 0;
  for (size_t i = 0; i < s->n; i++) {
    if (s->mobile[i]) {
      s->mobile[i] = 0;
      frozen++;
    }
  }
  return frozen;
}

/* Every sleeper's height up to the end of round upto; with wake, they are all awake. */
static void catch_up_all(const gw_sim_params *p, gw_sim_state *s, long long upto, int wake)
{
  for (size_t i = 0; i < s->n; i++) {
    if (s->asleep[i]) {
      catch_up(p->delta, s, i, upto);
      s->asleep[i] = (unsigned char)!wake;
    }
  }
}

/* Before a round: wake the sleepers that near the STABLE spheres and order the awake ones;
 * with rebuild, their lists are made by the build that follows, else here. */
static void start_round(const gw_sim_params *p, gw_sim_state *s, rounds *R, int rebuild)
{
  if (R->dorm) {
    size_t w0 = R->nw;
    R->nw += gw_sim_dorm_wake_low(s, s->round, R->woke + R->nw);
    for (size_t a = w0; a < R->nw; a++) {
      size_t j = (size_t)R->woke[a];
      catch_up(p->delta, s, j, s->round);
      R->moved_at[j] = R->tick;
      if (!rebuild && s->vat[j] != s->vbuild) {
        gw_sim_verlet_one(s, j);
      }
    }
  }
  next_order(s, R);
}

/* Build the lists of the awake spheres.  A list that overflowed (never seen: it would take
 * more than GW_VERLET_CAP spheres within the list radius) cannot warn its neighbours, so
 * then every sleeper wakes and sleeping stops for this recompression. */
static gw_status rebuild_lists(const gw_sim_params *p, gw_sim_state *s, rounds *R, double skin)
{
  if (R->dorm) {
    catch_up_all(p, s, s->round, 0);
    gw_sim_dorm_compact(s);
  }
  gw_status rc = build_verlet(p, s, R->m, skin);
  for (size_t k = 0; rc == GW_OK && R->dorm && k < R->m; k++) {
    if (s->nvl[R->keys[k].i] < 0) {
      R->dorm = 0;
      catch_up_all(p, s, s->round, 1);
      R->m = mobile_by_height(s, R->keys);
      rc = build_verlet(p, s, R->m, skin);
    }
  }
  return rc;
}

static gw_status rounds_alloc(rounds *R, size_t n)
{
  memset(R, 0, sizeof *R);
  n = n ? n : 1;
  R->keys = malloc(n * sizeof *R->keys);
  R->done = malloc(n * sizeof *R->done);
  R->late = malloc(n * sizeof *R->late);
  R->woke = malloc(n * sizeof *R->woke);
  R->moved_at = calloc(n, sizeof *R->moved_at);
  R->seen_at = calloc(n, sizeof *R->seen_at);
  R->blocked = calloc(n, 1);
  R->own = calloc(n, sizeof *R->own);
  return R->keys && R->done && R->late && R->woke && R->moved_at && R->seen_at &&
                 R->blocked && R->own
             ? GW_OK
             : gw_error(GW_ERR_NOMEM, "out of memory in recompression");
}

static void rounds_free(rounds *R)
{
  free(R->keys);
  free(R->done);
  free(R->late);
  free(R->woke);
  free(R->moved_at);
  free(R->seen_at);
  free(R->blocked);
  free(R->own);
}

static gw_status recompress_coop(const gw_sim_params *p, gw_sim_state *s, gw_recomp_stats *st)
{
  size_t nmob = start_recompression(p, s);
  rounds R;
  int *B = malloc((s->n ? s->n : 1) * sizeof *B);
  gw_status rc = rounds_alloc(&R, s->n);
  rc = rc == GW_OK && !B ? gw_error(GW_ERR_NOMEM, "out of memory in recompression") : rc;
  prune_work w;
  gw_status wr = prune_work_alloc(&w, s->n);
  rc = rc == GW_OK ? wr : rc;
  double skin = verlet_skin(p, s);
  /* sleepers need the lists to reach the warning distance too (see warn_near) */
  R.dorm = skin > 0 && p->lockstep;
  R.warn = 1 + 3 * p->delta + 2 * p->eps_c; /* reach + 2 delta */
  double need = R.dorm ? skin - 2 * p->delta : skin;
  if (rc == GW_OK && R.dorm) {
    rc = gw_sim_dorm_start(s, 1 + p->delta + 2 * p->eps_c, p->delta);
  }
  R.m = rc == GW_OK ? mobile_by_height(s, R.keys) : 0;
  long since = 1000000; /* rounds since the Verlet lists were built (none yet) */
  while (rc == GW_OK && nmob > 0 && st->rounds < p->max_rounds) {
    size_t newly = 0;
    /* lists built k rounds ago are exact for this round while 2 (k + 1) delta <= need */
    int rebuild = skin > 0 && 2 * (double)(since + 1) * p->delta > need;
    if (st->rounds > 0) {
      start_round(p, s, &R, rebuild);
    }
    if (rebuild) {
      rc = rebuild_lists(p, s, &R, skin);
      since = 0;
    }
    double moved = 0;
    s->round++;
    rc = rc == GW_OK ? coop_round(p, s, &R, nmob, B, &w, st, &newly, &moved, skin > 0) : rc;
    since++;
    st->rounds++;
    nmob -= newly;
    if (moved == 0 && newly == 0) {
      break; /* nothing can change any more: the rest are stuck */
    }
  }
  catch_up_all(p, s, s->round, 1);
  rounds_free(&R);
  free(B);
  prune_work_free(&w);
  st->frozen = freeze_rest(s);
  gw_status cr = gw_sim_fresh_cells(s);
  return rc != GW_OK ? rc : cr;
}

/* Sequential mode: let sphere i fall and roll until it cannot descend. */
static gw_status settle(const gw_sim_params *p, gw_sim_state *s, const view *v, size_t i,
                        gw_recomp_stats *st)
{
  for (int it = 0; it < GW_SETTLE_MAX; it++) {
    gw_advance info;
    gw_status rc = advance_sphere(p, s, v, i, p->seg_max, it, &info);
    st->moves++;
    st->overlap_rejects += info.overlap_rejects;
    st->stuck_moves += info.stuck;
    if (rc != GW_OK) {
      return rc;
    }
    if (info.mode == GW_MODE_BLOCKED || info.mode == GW_MODE_BASE || info.moved == 0 ||
        info.stuck) {
      return GW_OK;
    }
  }
  return GW_OK;
}

/* Sequential mode: settle sphere i among the spheres of v (all STABLE) and keep it if it
 * rests on them or the base; otherwise it is frozen where it stopped (counted). */
static gw_status settle_and_keep(const gw_sim_params *p, gw_sim_state *s, const view *v, size_t i,
                                 gw_recomp_stats *st)
{
  gw_status rc = settle(p, s, v, i, st);
  if (rc == GW_OK) {
    rc = find_contacts(p, s, v, i);
  }
  if (rc == GW_OK && !passes(p, s, i, ALLOW_STABLE, s->sup + 3 * i)) {
    st->frozen++;
  }
  s->mobile[i] = 0;
  return rc;
}

/* Sequential mode: raise sphere i straight up until it clears every sphere of v. */
static gw_status lift_clear(gw_sim_state *s, const view *v, size_t i)
{
  double *x = s->pos + 3 * i;
  for (int it = 0; it < 10000; it++) {
    int m;
    gw_status rc = gather(s, v, x, 1, i, 0, &m);
    if (rc != GW_OK) {
      return rc;
    }
    double need = x[2];
    for (int k = 0; k < m; k++) {
      const double *q = s->qbuf + 3 * k;
      double dx = x[0] - q[0], dy = x[1] - q[1], dz = x[2] - q[2];
      if (dx * dx + dy * dy + dz * dz < 1) {
        double h = q[2] + sqrt(fmax(0, 1 - dx * dx - dy * dy));
        need = h > need ? h : need;
      }
    }
    if (need == x[2]) {
      return gw_cells_update(s->cells, i);
    }
    x[2] = need;
  }
  return gw_error(GW_ERR_NUMERIC, "sequential recompression: cannot clear sphere %zu", i);
}

/* Sequential mode, the control (after Jullien-Meakin): lowest first, each sphere is dropped
 * among the spheres already at rest only -- those not yet processed are out of the way, as
 * in a deposition one sphere at a time -- so none can rest on a moving one. */
static gw_status recompress_seq(const gw_sim_params *p, gw_sim_state *s, gw_recomp_stats *st)
{
  start_recompression(p, s);
  size_t n = s->n ? s->n : 1, k = 0;
  zkey *keys = malloc(n * sizeof *keys);
  double *cpos = malloc(3 * n * sizeof *cpos);
  int *cmap = malloc(n * sizeof *cmap);
  gw_cells *cc = gw_cells_alloc(&s->box, s->cell_h);
  gw_status rc = keys && cpos && cmap && cc ? GW_OK
                                           : gw_error(GW_ERR_NOMEM, "out of memory in recompression");
  for (size_t i = 0; i < s->n && rc == GW_OK; i++) {
    if (!s->mobile[i]) {
      memcpy(cpos + 3 * k, s->pos + 3 * i, 3 * sizeof *cpos);
      cmap[k++] = (int)i;
    }
  }
  rc = rc == GW_OK ? gw_cells_build(cc, k, cpos) : rc;
  view rest = {cc, cmap, 0, 0, NULL};
  size_t m = rc == GW_OK ? mobile_by_height(s, keys) : 0;
  for (size_t a = 0; a < m && rc == GW_OK; a++) {
    size_t i = (size_t)keys[a].i;
    rc = lift_clear(s, &rest, i);
    if (rc == GW_OK) {
      rc = settle_and_keep(p, s, &rest, i, st);
    }
    if (rc == GW_OK) {
      memcpy(cpos + 3 * k, s->pos + 3 * i, 3 * sizeof *cpos);
      cmap[k++] = (int)i;
      rc = gw_cells_append(cc, k, cpos);
    }
  }
  st->rounds = 1;
  gw_cells_free(cc);
  free(keys);
  free(cpos);
  free(cmap);
  return rc;
}

gw_status gw_sim_recompress(const gw_sim_params *p, gw_sim_state *s, gw_recomp_stats *st)
{
  gw_recomp_stats local;
  st = st ? st : &local;
  memset(st, 0, sizeof *st);
  gw_status rc = p->recomp == GW_RECOMP_SEQUENTIAL ? recompress_seq(p, s, st)
                                                   : recompress_coop(p, s, st);
  s->last = *st;
  return rc;
}

gw_status gw_sim_settle_one(const gw_sim_params *p, gw_sim_state *s, size_t i,
                           gw_recomp_stats *st)
{
  view all = {s->cells, NULL, 0, 0, NULL};
  return settle_and_keep(p, s, &all, i, st);
}
