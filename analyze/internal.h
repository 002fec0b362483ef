/* analyze/internal.h -- internal: constants shared by the analysis sources. */
#ifndef GW_ANALYZE_INTERNAL_H
#define GW_ANALYZE_INTERNAL_H

/* pi; strict C11 does not promise M_PI */
#define GW_PI 3.14159265358979323846

#endif /* GW_ANALYZE_INTERNAL_H */
