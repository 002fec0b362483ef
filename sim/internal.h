/* sim/internal.h -- pieces shared by sim's own files; not part of the public interface. */
#ifndef GW_SIM_INTERNAL_H
#define GW_SIM_INTERNAL_H

#include "gw_sim.h"

/* Let sphere i fall and roll to rest among the spheres filed in s->cells (all at rest) and
 * record its supports; counted in st->frozen if it cannot rest on them. */
gw_status gw_sim_settle_one(const gw_sim_params *p, gw_sim_state *s, size_t i,
                            gw_recomp_stats *st);

/* Re-file every sphere if moves skipped the cell list (cooperative rounds with Verlet lists). */
gw_status gw_sim_fresh_cells(gw_sim_state *s);

/* Verlet lists (s->vl, s->nvl) of the MOBILE spheres (nmobile of them): every sphere
 * within r, sorted by index; a list longer than GW_VERLET_CAP is marked -1.  With keep,
 * lists of spheres still flagged in s->rigid keep their entries that are rigid too. */
gw_status gw_sim_verlet_build(gw_sim_state *s, double r, size_t nmobile, int keep);

/* Free the Verlet cells (NULL allowed). */
void gw_sim_verlet_free(struct gw_sim_vgrid *g);

#endif
