/* order/nbgrid.h -- the neighbour grid of the distance bonds (inside order/ only): the
 * spheres sorted cell by cell with their positions copied in that order, queried by runs
 * of contiguous memory; and large arrays in huge pages. */
#ifndef GW_NBGRID_H
#define GW_NBGRID_H

#include <stddef.h>
#include <stdint.h>

#include "gw_core.h"

#define GW_NBGRID_MAXCOL 1024 /* most cells along x or y, as in the core cell list */

/* The spheres sorted cell by cell (x fastest, then y, then z) with their positions copied
 * in that order: a query reads a few contiguous runs of memory, and visiting the spheres
 * in this order keeps consecutive queries on cells already in cache. */
typedef struct gw_nbgrid {
  gw_box box;
  int mx, my, mz;     /* cells along x, y, z */
  double hx, hy, hz;  /* cell edges */
  double z0;          /* layer 0 starts here (and holds anything below) */
  uint32_t *cstart;   /* mx my mz + 1: entries of cell c are cstart[c] .. cstart[c + 1] */
  double *pos;        /* n x 3, the positions in cell order */
  int32_t *idx;       /* n, the sphere of each entry */
} gw_nbgrid;

/* Neighbours found by one query: all of them, or the keep nearest by (distance, index). */
typedef struct gw_hit {
  double r2;
  int32_t idx; /* sphere */
  uint32_t t;  /* grid entry */
} gw_hit;

typedef struct gw_hits {
  gw_hit *h;
  size_t n, cap;  /* held, room */
  size_t keep;    /* 0: keep all, else the nearest keep */
  size_t found;   /* within the radius, kept or not */
} gw_hits;

/* What one query covers along the periodic axes: columns lo .. lo + cnt - 1 (unwrapped)
 * with the squared gap from the query point to each. */
typedef struct gw_nbspan {
  int x0, nx, y0, ny;
  double gx[GW_NBGRID_MAXCOL + 1], gy[GW_NBGRID_MAXCOL + 1];
} gw_nbspan;

/* Room for size bytes, in transparent huge pages for large arrays where Linux offers them;
 * freed with free(). */
void *gw_big_alloc(size_t size);

/* Sort the n spheres at pos into cells of edge about h. */
gw_status gw_nbgrid_build(gw_nbgrid *g, const gw_box *box, size_t n, const double *pos, double h);

/* Free the grid's arrays (not g itself). */
void gw_nbgrid_free(gw_nbgrid *g);

/* Minimum-image separation p - q into d, and its square, as the core cell list computes it. */
double gw_nbgrid_delta(const gw_box *box, const double q[3], const double p[3], double d[3]);

/* The spheres within r of q (sphere self left out) into s: all, or the s->keep nearest. */
gw_status gw_nbgrid_query(const gw_nbgrid *g, const double q[3], double r, int32_t self,
                          gw_hits *s, gw_nbspan *sp);

/* qsort order of hits: distance, then the lower index. */
int gw_hit_cmp(const void *a, const void *b);

#endif /* GW_NBGRID_H */
