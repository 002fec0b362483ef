/* sim/internal.h -- pieces shared by sim's own files; not part of the public interface. */
#ifndef GW_SIM_INTERNAL_H
#define GW_SIM_INTERNAL_H

#include "gw_sim.h"

/* Let sphere i fall and roll to rest among the spheres filed in s->cells (all at rest) and
 * record its supports; counted in st->frozen if it cannot rest on them. */
gw_status gw_sim_settle_one(const gw_sim_params *p, gw_sim_state *s, size_t i,
                            gw_recomp_stats *st);

#endif
