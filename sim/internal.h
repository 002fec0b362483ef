/* sim/internal.h -- pieces shared by sim's own files; not part of the public interface. */
#ifndef GW_SIM_INTERNAL_H
#define GW_SIM_INTERNAL_H

#include "gw_sim.h"

/* Room for neighbour images in s->qbuf from the start: a whole Verlet list fits. */
#define GW_QBUF_MIN 256
_Static_assert(GW_VERLET_CAP <= GW_QBUF_MIN, "a Verlet list must fit the neighbour buffer");

/* ---- what a moving sphere sees and touches (sim/contacts.c) */

/* Spheres seen through a cell list: all (map NULL: the state's own cells), or those filed
 * in a separate cell list whose entry k is sphere map[k]; sorted: in index order. */
typedef struct gw_sim_view {
  gw_cells *cells;
  const int *map;
  int sorted;
} gw_sim_view;

/* Neighbours of point x within r (skipping sphere skip) from the cells of v, as unwrapped
 * images in s->qbuf and their indices in s->qidx; *m gets their number. */
gw_status gw_sim_gather_cells(gw_sim_state *s, const gw_sim_view *v, const double x[3], double r,
                              size_t skip, int *m);

/* Add sphere i to the contact list of sphere j if it is not there yet. */
void gw_sim_add_contact(gw_sim_state *s, size_t j, int i);

/* Move sphere i by at most budget among the m neighbours in s->qbuf (step k of its
 * recompression, for the tie angle), record its contacts and re-file it (lazy: only mark
 * the cells stale, as while Verlet lists are in use). */
gw_status gw_sim_move(const gw_sim_params *p, gw_sim_state *s, size_t i, double budget, int m,
                      long long k, int lazy, gw_advance *info);

/* Which contacts may support: any, STABLE or in S (s->in_s), STABLE only. */
enum { GW_ALLOW_ANY = 0, GW_ALLOW_S = 1, GW_ALLOW_STABLE = 2 };

/* Does sphere i rest on the base or on a passing triple of its allowed contacts?  tri gets
 * the supports (sphere indices, or GW_SUP_BASE first). */
int gw_sim_passes(const gw_sim_params *p, const gw_sim_state *s, size_t i, int allow, int tri[3]);

/* Sort key: height, then index, so the processing order is reproducible. */
typedef struct gw_sim_zkey {
  double z;
  int i;
} gw_sim_zkey;

/* qsort comparison of two gw_sim_zkey. */
int gw_sim_cmp_zkey(const void *a, const void *b);

/* The MOBILE spheres in ascending height into keys; returns their number. */
size_t gw_sim_mobile_by_height(const gw_sim_state *s, gw_sim_zkey *keys);

/* Every sphere MOBILE except those on the base, which are STABLE at once; returns how many
 * are MOBILE. */
size_t gw_sim_start_recompression(const gw_sim_params *p, gw_sim_state *s);

/* ---- the sequential control (sim/sequential.c) */

/* Stage (c) as the control: lowest first, each sphere falls and rolls to rest among those
 * already at rest. */
gw_status gw_sim_recompress_seq(const gw_sim_params *p, gw_sim_state *s, gw_recomp_stats *st);

/* Let sphere i fall and roll to rest among the spheres filed in s->cells (all at rest) and
 * record its supports; counted in st->frozen if it cannot rest on them. */
gw_status gw_sim_settle_one(const gw_sim_params *p, gw_sim_state *s, size_t i, gw_recomp_stats *st);

/* Re-file every sphere if moves skipped the cell list (cooperative rounds with Verlet lists). */
gw_status gw_sim_fresh_cells(gw_sim_state *s);

/* Verlet lists (s->vl, s->nvl) of the MOBILE spheres that are awake (nawake of them):
 * every sphere within r, sorted by index; a list longer than GW_VERLET_CAP is marked -1.
 * With keep, lists of spheres still flagged in s->rigid keep their entries that are rigid
 * too.  s->vat of each listed sphere gets the build's number, s->vbuild. */
gw_status gw_sim_verlet_build(gw_sim_state *s, double r, size_t nawake, int keep);

/* The list of sphere i as the last build would have made it (a sphere that just woke). */
void gw_sim_verlet_one(gw_sim_state *s, size_t i);

/* Free the Verlet cells (NULL allowed). */
void gw_sim_verlet_free(struct gw_sim_vgrid *g);

/* ---- sleeping spheres (sim/dormant.c) */

/* Start a recompression's sleepers: none asleep, the STABLE heights from the spheres at
 * rest; reach is how far an advance looks, delta the fall of a round. */
gw_status gw_sim_dorm_start(gw_sim_state *s, double reach, double delta);

/* Sphere i became STABLE: raise the STABLE height of its column and those around it. */
void gw_sim_dorm_landed(gw_sim_state *s, size_t i);

/* Sphere i (awake) must not fall asleep in this round: a mover came close. */
void gw_sim_dorm_warn(gw_sim_state *s, size_t i, long long round);

/* May sphere i, having just fallen purely in this round, fall asleep? */
int gw_sim_dorm_may_sleep(const gw_sim_state *s, size_t i, long long round);

/* Sphere i falls asleep after its fall of this round (s->stamp[i] == round). */
gw_status gw_sim_dorm_sleep(gw_sim_state *s, size_t i, long long round);

/* Before a round, with rounds up to done complete: wake the sleepers that come near the
 * STABLE spheres; they go to out (asleep cleared, heights not yet brought up to date). */
size_t gw_sim_dorm_wake_low(gw_sim_state *s, long long done, int *out);

/* Drop the stale entries of spheres woken since they fell asleep. */
void gw_sim_dorm_compact(gw_sim_state *s);

/* Free the sleepers' columns (NULL allowed). */
void gw_sim_dorm_free(struct gw_sim_dgrid *g);

#endif
