/* sim/recompress.c -- stage (c), cooperative (sim/README.md); the sequential control is
 * in sequential.c, what a move sees and touches in contacts.c.
 *
 * In rounds, every MOBILE sphere, lowest first, advances along its exact descent path by at
 * most delta.  At the end of a round the blocked set B (on the base, or with a triple of
 * current contacts passing the cone test) is pruned to its greatest subset S in which every
 * member still has a passing triple drawn from S, the STABLE spheres and the base; S becomes
 * STABLE at once.  Spheres in S that support each other have landed together: an arch.
 * Moving spheres find their neighbours in Verlet lists rebuilt every skin / (2 delta)
 * rounds, and the contacts a move makes are shared with the spheres it touched, so a round
 * costs one short list scan per moving sphere.  Spheres falling in lockstep repeat their
 * fall without a search, and most of them sleep through it unvisited (dormant.c).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* How the spheres of a cooperative round find their neighbours: Verlet lists (verlet) or
 * the cells, and the round under way if spheres may sleep (else R is NULL). */
typedef struct rounds rounds;
typedef struct view {
  int verlet;
  rounds *R;
} view;

/* One cooperative round's visiting order, and the sleepers woken during it. */
struct rounds {
  gw_sim_zkey *keys; /* the awake MOBILE spheres in ascending (height, index), round start */
  size_t m;
  gw_sim_zkey *done; /* visited this round and still awake, in visiting order */
  size_t nd;
  gw_sim_zkey *late; /* heap: sleepers woken to be visited later in this round */
  size_t nl;
  int *woke; /* sleepers woken after their turn (this round's fall made): next round */
  size_t nw;
  gw_sim_zkey cur; /* the sphere being visited */
  int dorm;        /* 1: spheres in lockstep may sleep (sim/dormant.c) */
  double warn;     /* a mover that did not fall purely wakes sleepers this close to its start */
  int near[GW_VERLET_CAP]; /* MOBILE spheres within warn of the visited sphere (gathered) */
  int nnear;
  /* blocked spheres whose surroundings stand still repeat their last outcome (still_blocked) */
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
  gw_sim_zkey kj = {s->pos[3 * j + 2], (int)j};
  if (gw_sim_cmp_zkey(&kj, &R->cur) < 0) {
    catch_up(delta, s, j, s->round);
  }
}

/* Neighbours of sphere i within r from its Verlet list, as unwrapped images in s->qbuf
 * (sleepers brought up to date first: with R, delta is the fall of a round).  Written
 * without branches on the distances, which are unpredictable: every entry is stored and
 * only the ones within r are counted (a whole list fits: GW_QBUF_MIN). */
static int gather_verlet(gw_sim_state *s, rounds *R, double delta, size_t i, double r)
{
  const double *x = s->pos + 3 * i;
  const int *l = s->vl + i * GW_VERLET_CAP;
  double r2 = r * r, w2 = R ? R->warn * R->warn : -1, hx = 0.5 * s->box.lx, hy = 0.5 * s->box.ly;
  int m = 0, nn = 0, near_dummy[GW_VERLET_CAP], *near = R ? R->near : near_dummy;
  for (int k = 0; k < s->nvl[i]; k++) {
    int j = l[k];
    if (R && s->asleep[j]) {
      catch_up_for(delta, s, R, (size_t)j);
    }
    const double *y = s->pos + 3 * (size_t)j;
    double d0 = gw_box_near(y[0] - x[0], s->box.lx, hx);
    double d1 = gw_box_near(y[1] - x[1], s->box.ly, hy);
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

/* Neighbours within r of sphere i: its Verlet list, or the cells when it has none (a list
 * that overflowed, or lists off). */
static gw_status gather(gw_sim_state *s, const view *v, size_t i, double r, double delta, int *m)
{
  if (v->verlet && s->nvl[i] >= 0) {
    *m = gather_verlet(s, v->R, delta, i, r);
    return GW_OK;
  }
  gw_sim_view cv = {s->cells, NULL, 1}; /* in index order, as a list gives them */
  return gw_sim_gather_cells(s, &cv, s->pos + 3 * i, r, i, m);
}

/* Insertion sort of keys by (height, index): nearly linear on the previous round's order,
 * since spheres move at most delta per round. */
static void insertion_sort(gw_sim_zkey *keys, size_t m)
{
  for (size_t a = 1; a < m; a++) {
    gw_sim_zkey x = keys[a];
    size_t b = a;
    while (b > 0 && gw_sim_cmp_zkey(&keys[b - 1], &x) > 0) {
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
  qsort(R->late, nx, sizeof *R->late, gw_sim_cmp_zkey);
  size_t a = 0, b = 0, k = 0;
  while (a < m || b < nx) {
    int first = b >= nx || (a < m && gw_sim_cmp_zkey(&R->keys[a], &R->late[b]) < 0);
    R->done[k++] = first ? R->keys[a++] : R->late[b++];
  }
  gw_sim_zkey *t = R->keys;
  R->keys = R->done;
  R->done = t;
  R->m = k;
  R->nd = R->nw = 0;
}

/* The late heap: push and pop (a min-heap on (height, index)). */
static void late_push(rounds *R, gw_sim_zkey e)
{
  size_t k = R->nl++;
  while (k > 0 && gw_sim_cmp_zkey(&e, &R->late[(k - 1) / 2]) < 0) {
    R->late[k] = R->late[(k - 1) / 2];
    k = (k - 1) / 2;
  }
  R->late[k] = e;
}

static gw_sim_zkey late_pop(rounds *R)
{
  gw_sim_zkey top = R->late[0], e = R->late[--R->nl];
  size_t k = 0;
  for (;;) {
    size_t c = 2 * k + 1;
    if (c >= R->nl) {
      break;
    }
    if (c + 1 < R->nl && gw_sim_cmp_zkey(&R->late[c + 1], &R->late[c]) < 0) {
      c++;
    }
    if (gw_sim_cmp_zkey(&R->late[c], &e) >= 0) {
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
 * sweeps over all of B -- which at N = 10^5 took as many sweeps as the longest chain.
 * A member's last test comes after the last drop among its contacts, so the triple it
 * finds there is its triple in the final S: it goes straight to s->sup. */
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
  while (len > 0) {
    int k = w->queue[head];
    head = head + 1 == nb ? 0 : head + 1;
    len--;
    w->queued[k] = 0;
    size_t i = (size_t)B[k];
    if (!s->in_s[i] || gw_sim_passes(p, s, i, GW_ALLOW_S, s->sup + 3 * i)) {
      continue;
    }
    s->in_s[i] = 0;
    s->sup[3 * i] = s->sup[3 * i + 1] = s->sup[3 * i + 2] = GW_SUP_NONE; /* MOBILE again */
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
    gw_sim_zkey e = {s->pos[3 * j + 2], (int)j};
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
static int next_visit(rounds *R, size_t *k, gw_sim_zkey *e)
{
  if (R->nl > 0 && (*k >= R->m || gw_sim_cmp_zkey(&R->late[0], &R->keys[*k]) < 0)) {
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
static void repeat_blocked(const gw_sim_params *p, gw_sim_state *s, rounds *R, size_t i, size_t *nc)
{
  s->ncont[i] = R->own[i]; /* drop what later movers appended */
  const int *c = s->cont + i * GW_MAX_CONTACTS;
  for (int k = 0; k < s->ncont[i]; k++) {
    size_t j = (size_t)c[k];
    if (s->mobile[j] && s->stamp[j] == s->round) {
      gw_sim_add_contact(s, j, (int)i);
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
  view all = {verlet, R->dorm ? R : NULL};
  long long now = ++R->tick;
  if (R->dorm && still_blocked(s, R, i)) {
    repeat_blocked(p, s, R, i, nc);
    R->seen_at[i] = now;
    st->idle_moves++;
    return GW_OK;
  }
  int m_near = 0, repeat = verlet && p->lockstep && in_lockstep(p, s, i);
  if (!repeat) {
    gw_status rc = gather(s, &all, i, 1 + p->delta + 2 * p->eps_c, p->delta, &m_near);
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
  gw_status rc = gw_sim_move(p, s, i, p->delta, m_near, st->rounds, verlet, &info);
  *moved += info.moved;
  R->seen_at[i] = now;
  R->moved_at[i] = info.moved > 0 ? now : R->moved_at[i];
  R->blocked[i] = info.moved == 0 && info.overlap_rejects == 0 && !info.stuck;
  R->own[i] = s->ncont[i];
  /* a single free-fall segment of the full step, touching nothing at its end */
  int pure =
      info.mode == GW_MODE_FALL && info.nsteps == 1 && info.moved == p->delta && s->ncont[i] == 0;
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
    s->in_s[i] = gw_sim_passes(p, s, i, GW_ALLOW_ANY, tri);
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
static gw_status coop_round(const gw_sim_params *p, gw_sim_state *s, rounds *R, size_t nmob, int *B,
                            prune_work *w, gw_recomp_stats *st, size_t *newly, double *moved,
                            int verlet)
{
  gw_status rc = GW_OK;
  size_t nc = 0, k = 0, visits = 0;
  gw_sim_zkey e;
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
      R->m = gw_sim_mobile_by_height(s, R->keys);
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
  return R->keys && R->done && R->late && R->woke && R->moved_at && R->seen_at && R->blocked &&
                 R->own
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
  size_t nmob = gw_sim_start_recompression(p, s);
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
  R.m = rc == GW_OK ? gw_sim_mobile_by_height(s, R.keys) : 0;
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

gw_status gw_sim_recompress(const gw_sim_params *p, gw_sim_state *s, gw_recomp_stats *st)
{
  gw_recomp_stats local;
  st = st ? st : &local;
  memset(st, 0, sizeof *st);
  gw_status rc = p->recomp == GW_RECOMP_SEQUENTIAL ? gw_sim_recompress_seq(p, s, st)
                                                   : recompress_coop(p, s, st);
  s->last = *st;
  return rc;
}
