/* sim/internal.h -- pieces shared by sim's own files; not part of the public interface. */
#ifndef GW_SIM_INTERNAL_H
#define GW_SIM_INTERNAL_H

#include "gw_sim.h"

/* Room for neighbour images in s->qbuf from the start: a whole Verlet list fits. */
#define GW_QBUF_MIN 256
_Static_assert(GW_VERLET_CAP <= GW_QBUF_MIN, "a Verlet list must fit the neighbour buffer");

/* Let sphere i fall and roll to rest among the spheres filed in s->cells (all at rest) and
 * record its supports; counted in st->frozen if it cannot rest on them. */
gw_status gw_sim_settle_one(const gw_sim_params *p, gw_sim_state *s, size_t i,
                            gw_recomp_stats *st);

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
