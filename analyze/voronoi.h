/* analyze/voronoi.h -- Voronoi cells of a bed: periodic in x and y, cut by the base z = 0
 * and by a plane a margin above the highest sphere.
 *
 * The cells come from CGAL's Delaunay_triangulation_3 (exact predicates) on image points,
 * in analyze/voronoi_cgal.cpp; this header is plain C and no C++ type crosses it.  Every
 * function that can fail returns a gw_status and leaves a message in gw_error_message().
 */
#ifndef GW_VORONOI_H
#define GW_VORONOI_H

#include <stddef.h>
#include <stdint.h>

#include "gw_core.h"

#ifdef __cplusplus
extern "C" {
#endif

#define GW_VOR_BASE (-1) /* neighbour of a face on the base plane z = 0 */
#define GW_VOR_TOP (-2)  /* neighbour of a face on the top cut plane */

/* How to build the cells. */
typedef struct gw_voronoi_params {
  double halo;           /* starting width of the image layer around the box (default 2);
                            widened automatically until every real cell is exact */
  double top_margin;     /* the top plane is this far above the highest centre (default 0.5) */
  double face_threshold; /* faces below this fraction of the cell surface are not
                            neighbours (default 1e-8); weights still include them */
  int keep_faces;        /* store the faces (default 1); 0 keeps volumes and flags only */
  long slab_spheres;     /* most spheres per horizontal slab triangulated at a time; 0
                            (default): n / 25000 slabs, at least 1 and at most 4 */
  int threads;           /* slabs triangulated at once, one per thread (default 1; 0: all
                            online CPUs); each holds a slab's triangulation in memory */
} gw_voronoi_params;

/* One face of a cell.  Its normal points from the sphere to the neighbour's image,
 * pos[nb] + (sx lx, sy ly, 0); gw_voronoi_normal computes it. */
typedef struct gw_vface {
  int32_t nb;     /* neighbour sphere index, or GW_VOR_BASE / GW_VOR_TOP */
  int16_t sx, sy; /* periodic shift of the neighbour's image, in boxes */
  double area;    /* face area */
} gw_vface;

/* The cells of one frame. */
typedef struct gw_voronoi {
  size_t n;            /* spheres */
  double lx, ly, ztop; /* the cut box [0, lx) x [0, ly) x [0, ztop] */
  double halo[3];      /* image layer widths used: sides (widest slab), below the base,
                          above the top */
  int widenings;       /* times the halo had to be widened (most of any slab) */
  double *pos;         /* n x 3, centres wrapped into the box (the faces refer to these) */
  double *volume;      /* n, cell volumes */
  double *area;        /* n, cell surface areas (base and top faces included) */
  double *phi;         /* n, local packing fraction (pi/6) / volume */
  int *surface;        /* n, 1 when the cell has a face (above the threshold) on the top */
  int *nface;          /* n, faces towards spheres (not walls) at or above the threshold */
  size_t *face_start;  /* n + 1, faces of sphere i are face[face_start[i] .. face_start[i+1]) */
  gw_vface *face;      /* face_start[n] faces (NULL unless keep_faces) */
  double face_threshold; /* the relative threshold used */
} gw_voronoi;

/* Default parameters (halo 2, top margin 0.5, face threshold 1e-8, faces kept, automatic
 * slabs). */
gw_voronoi_params gw_voronoi_params_default(void);

/* Compute the cells of frame f; at least one sphere, all centres finite with z > 0. */
gw_status gw_voronoi_compute(const gw_voronoi_params *par, const gw_frame *f,
                             gw_voronoi **out);

/* Free cells. NULL is allowed. */
void gw_voronoi_free(gw_voronoi *v);

/* Unit normal of face fc of sphere i (towards the neighbour's image) into n. */
void gw_voronoi_normal(const gw_voronoi *v, size_t i, const gw_vface *fc, double n[3]);

/* True when face fc of sphere i reaches the relative area threshold. */
int gw_voronoi_kept(const gw_voronoi *v, size_t i, const gw_vface *fc);

#ifdef __cplusplus
}
#endif

#endif /* GW_VORONOI_H */
