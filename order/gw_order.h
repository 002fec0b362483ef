/* order/gw_order.h -- the order library (gw_order): Voronoi cells of a bed through CGAL
 * (order/voronoi_cgal.cpp, the one C++ file; no C++ type crosses this header), neighbour
 * bonds, Steinhardt q_l and normalised w_l (l = 2..12), the Lechner-Dellago average, the Voronoi-facet-weighted
 * (Minkowski) q'_l of Mickel et al. 2013, ten Wolde solid bonds, fcc / hcp / bcc /
 * icosahedral classes by nearest reference, per-layer class fractions and the crystalline
 * front; layer-resolved order (areal density, in-plane psi_4 / psi_6, slabs or layers cut
 * at the minima of the centre profile, the ordered front; docs/ORDER.md).  Definitions
 * and reference values: docs/ORDER.md, 'Bond-orientational order'.
 *
 * Units as in gw_core.h.  Every function that can fail returns a gw_status and leaves a
 * message in gw_error_message(); none calls exit().
 */
#ifndef GW_ORDER_H
#define GW_ORDER_H

#include <stddef.h>
#include <stdint.h>

#include "gw_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Voronoi cells: periodic in x and y, cut by the base z = 0 and by a plane a
 * margin above the highest sphere; CGAL Delaunay_triangulation_3 with exact predicates. ---- */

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
  long slab_spheres;     /* most spheres per slab triangulated at a time; 0 (default):
                            n / 25000 slabs (at least one per thread from 10 000 spheres),
                            at most 4 across z, or slabs at least 8 halos wide across x, y */
  int threads;           /* slabs triangulated at once, one per thread (default 0: all
                            online CPUs); each holds a slab's triangulation in memory */
  int slab_axis;         /* the slabs cut across x (0), y (1) or z (2); -1 (default): the
                            longest of lx, ly and the top plane's height */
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
  size_t n;              /* spheres */
  double lx, ly, ztop;   /* the cut box [0, lx) x [0, ly) x [0, ztop] */
  double halo[3];        /* image layer widths used: sides (widest slab), below the base,
                          above the top */
  int widenings;         /* times the halo had to be widened (most of any slab) */
  double *pos;           /* n x 3, centres wrapped into the box (the faces refer to these) */
  double *volume;        /* n, cell volumes */
  double *area;          /* n, cell surface areas (base and top faces included) */
  double *phi;           /* n, local packing fraction (pi/6) / volume */
  int *surface;          /* n, 1 when the cell has a face (above the threshold) on the top */
  int *nface;            /* n, faces towards spheres (not walls) at or above the threshold */
  size_t *face_start;    /* n + 1, faces of sphere i are face[face_start[i] .. face_start[i+1]) */
  gw_vface *face;        /* face_start[n] faces (NULL unless keep_faces) */
  double face_threshold; /* the relative threshold used */
} gw_voronoi;

/* Default parameters (halo 2, top margin 0.5, face threshold 1e-8, faces kept, automatic
 * slabs). */
gw_voronoi_params gw_voronoi_params_default(void);

/* Compute the cells of frame f; at least one sphere, all centres finite with z > 0. */
gw_status gw_voronoi_compute(const gw_voronoi_params *par, const gw_frame *f, gw_voronoi **out);

/* Free cells. NULL is allowed. */
void gw_voronoi_free(gw_voronoi *v);

/* Unit normal of face fc of sphere i (towards the neighbour's image) into n. */
void gw_voronoi_normal(const gw_voronoi *v, size_t i, const gw_vface *fc, double n[3]);

/* True when face fc of sphere i reaches the relative area threshold. */
int gw_voronoi_kept(const gw_voronoi *v, size_t i, const gw_vface *fc);

/* ---- Bond-orientational order ---- */

#define GW_LMIN 2  /* smallest supported l */
#define GW_LMAX 12 /* largest supported l */

/* ------------------------------------------------------------------ bonds */

/* Which spheres count as neighbours. */
typedef enum gw_nbmode {
  GW_NB_NEAREST = 0,         /* the nnn nearest (minimum image), "12nn" */
  GW_NB_CUTOFF = 1,          /* all within a radius, "cutoff:R" */
  GW_NB_VORONOI = 2,         /* Voronoi faces above the relative threshold, "voronoi" */
  GW_NB_VORONOI_WEIGHTED = 3 /* every Voronoi face, weighted by its area, "voronoi-weighted" */
} gw_nbmode;

/* How to find the bonds. */
typedef struct gw_bond_params {
  gw_nbmode mode; /* default GW_NB_NEAREST */
  int nnn;        /* GW_NB_NEAREST: neighbour count (default 12) */
  double cutoff;  /* GW_NB_CUTOFF: radius, at most half the smaller box side (default 1.4) */
} gw_bond_params;

/* The bonds of every sphere, in compressed rows. */
typedef struct gw_bonds {
  size_t n;      /* spheres */
  size_t *start; /* n + 1, bonds of sphere i are start[i] .. start[i+1] */
  int32_t *nb;   /* start[n], neighbour index */
  double *dir;   /* start[n] x 3, unit vectors from the sphere to the neighbour (image) */
  double *w;     /* start[n], weights (1, or face area over the sphere faces' area) */
  double wmin;   /* bonds with w < wmin are no neighbours for averages and solid bonds */
  int32_t *rev;  /* start[n] or NULL: position in row nb[k] of the opposite bond, whose
                    direction is exactly -dir[k], or -1 (q_lm then evaluates Y_lm once a pair) */
} gw_bonds;

/* Default bond parameters (12 nearest). */
gw_bond_params gw_bond_params_default(void);

/* Parse "12nn" (any count), "cutoff:R", "voronoi" or "voronoi-weighted" into par. */
gw_status gw_bond_mode_parse(const char *text, gw_bond_params *par);

/* Name of a mode as gw_bond_mode_parse reads it ("12nn", "cutoff:1.4", ...) into buf. */
const char *gw_bond_mode_name(const gw_bond_params *par, char *buf, size_t size);

/* True when the mode needs Voronoi cells. */
int gw_bond_needs_voronoi(const gw_bond_params *par);

/* Find the bonds of frame f; vor (cells of f) is required by the Voronoi modes only. */
gw_status gw_bonds_build(const gw_bond_params *par, const gw_frame *f, const gw_voronoi *vor,
                         gw_bonds **out);

/* Free bonds. NULL is allowed. */
void gw_bonds_free(gw_bonds *b);

/* ----------------------------------------------------- q_lm, q_l and w_l */

/* The complex vectors q_lm of one l for every sphere (m >= 0; q_l,-m = (-1)^m q*_lm). */
typedef struct gw_qlm {
  int l;
  size_t n;           /* spheres */
  double *re;         /* n x (l + 1), real parts for m = 0..l (NaN for a sphere without bonds) */
  double *im;         /* n x (l + 1), imaginary parts */
  struct gw_w3j *w3j; /* Wigner 3j table of this l (private) */
} gw_qlm;

/* q_lm(i) = sum_b w_b Y_lm(dir_b) / sum_b w_b for each of nl values l[k] into out[k]. */
gw_status gw_qlm_compute(const gw_bonds *b, int nl, const int *l, gw_qlm **out);

/* The Lechner-Dellago average (q_lm(i) + sum over neighbours q_lm(j)) / (N_b + 1). */
gw_status gw_qlm_average(const gw_qlm *q, const gw_bonds *b, gw_qlm **out);

/* Free q_lm. NULL is allowed. */
void gw_qlm_free(gw_qlm *q);

/* q_l(i) = sqrt(4 pi / (2l + 1) sum_m |q_lm(i)|^2). */
double gw_qlm_ql(const gw_qlm *q, size_t i);

/* Normalised w_l(i): sum (l l l; m1 m2 m3) q_lm1 q_lm2 q_lm3 / (sum_m |q_lm|^2)^(3/2). */
double gw_qlm_wl(const gw_qlm *q, size_t i);

/* Normalised bond product Re sum_m q_lm(i) q*_lm(j) / (|q_l(i)| |q_l(j)|). */
double gw_qlm_dot(const gw_qlm *q, size_t i, size_t j);

/* Frame-global Q_l and normalised W_l of the mean q_lm over the spheres with mask[i]
 * nonzero (mask nullable: all); NaN when none. */
void gw_qlm_global(const gw_qlm *q, const int *mask, double *Ql, double *Wl);

/* ------------------------------------------------------------------ classes */

/* Local structure classes. */
typedef enum gw_class {
  GW_CLASS_DISORDERED = 0,
  GW_CLASS_FCC = 1,
  GW_CLASS_HCP = 2,
  GW_CLASS_BCC = 3,
  GW_CLASS_ICO = 4,
  GW_NCLASS = GW_CLASS_COUNT /* names: gw_class_label in core */
} gw_class;

/* The ten Wolde solid-bond criterion. */
typedef struct gw_solid_params {
  double d_c; /* a bond is solid when its normalised q6 product exceeds this (default 0.7) */
  int xi_c;   /* a sphere is solid-like with at least this many solid bonds (default 7) */
} gw_solid_params;

/* Default solid-bond parameters (0.7, 7). */
gw_solid_params gw_solid_params_default(void);

/* Solid bonds xi[i] and solid-like flags solid[i] (both n, solid nullable) from q6. */
gw_status gw_solid_bonds(const gw_solid_params *par, const gw_qlm *q6, const gw_bonds *b, int *xi,
                         int *solid);

/* Name of a class ("disordered", "fcc", "hcp", "bcc", "ico"). */
const char *gw_class_name(gw_class c);

/* Reference (q4, q6, w4, w6) of class c for a neighbour mode (docs/ORDER.md, 'Classes'). */
void gw_class_reference(gw_class c, gw_nbmode mode, double ref[4]);

/* Class of a solid-like sphere: the nearest reference in (q4, q6, w4, w6) (w4 is not
 * compared for icosahedral order, where q4 = 0 leaves it undefined). */
gw_class gw_class_nearest(gw_nbmode mode, double q4, double q6, double w4, double w6);

/* Class fractions in layers of centre height [k dz, (k + 1) dz), leaving out spheres with
 * skip[i] nonzero (nullable).  count is nlayer, frac is nlayer x GW_NCLASS; both are
 * allocated here for the layers up to the highest counted sphere. */
gw_status gw_class_layers(const gw_frame *f, const int *cls, const int *skip, double dz,
                          size_t *nlayer, long **count, double **frac);

/* The crystalline front, reported as gw_front_find reports it. */
typedef struct gw_crystal_front {
  double h, h_err; /* fitted front height and its 1-sigma error (NaN without a fit) */
  double w, w_err; /* fitted width */
  double h_mid;    /* model-free midpoint height (NaN without one) */
  int fit_ok;      /* the smooth-step fit converged inside the window */
  char why[160];   /* why the fit or the midpoint failed ("" when both worked) */
} gw_crystal_front;

/* Fit a smooth step (analyze's gw_front_find) to the crystalline (fcc + hcp + bcc)
 * fraction of nlayer layers of thickness dz below the surface height. */
gw_status gw_crystal_front_find(size_t nlayer, double dz, const long *count, const double *frac,
                                double surface, gw_crystal_front *out);

/* ------------------------------------------------------ layer-resolved order */

/* How to cut a bed into horizontal layers.  A zeroed struct means the defaults (the
 * automatic cut); gw_layer_params_default() gives them explicitly. */
typedef struct gw_layer_params {
  double dz;        /* > 0: slabs [k dz, (k + 1) dz) from the base; 0: cut at the minima of
                       the centre-height profile (close-packed layers are 0.816 apart, which
                       aliases against 1-diameter slabs) */
  double bin;       /* automatic cut: histogram bin of centre heights (default 0.05) */
  double smooth;    /* automatic cut: Gaussian smoothing length of the histogram (0.1) */
  double depth;     /* automatic cut: a minimum separates two peaks when it lies below
                       (1 - depth) x the lower peak (default 0.5) */
  double max_thick; /* automatic cut: thicker stretches without such a minimum are split
                       into equal parts no thicker than this (default 1.2) */
} gw_layer_params;

/* Default layer parameters: the automatic cut. */
gw_layer_params gw_layer_params_default(void);

/* Layers as their boundaries: layer k holds centre heights in [z[k], z[k + 1]). */
typedef struct gw_layers {
  size_t n;  /* layers */
  double *z; /* n + 1 boundaries, increasing */
  double dz; /* slab thickness, 0 for the automatic cut */
} gw_layers;

/* Cut the n centre heights z (non-finite ones ignored) into layers reaching every one of
 * them: slabs from 0, or the automatic cut from min(0.5, lowest centre). */
gw_status gw_layers_cut(const gw_layer_params *par, size_t n, const double *z, gw_layers *out);

/* Layer of height z, or -1 outside them all. */
long gw_layers_index(const gw_layers *L, double z);

/* Free the boundaries (not L itself). */
void gw_layers_free(gw_layers *L);

/* What an ordered layer is, for the ordered front. */
typedef enum gw_front_by {
  GW_FRONT_CRYSTAL = 0, /* fcc + hcp fraction (default) */
  GW_FRONT_SOLID = 1    /* ten Wolde solid-like fraction */
} gw_front_by;

/* Layer-resolved order.  A zeroed struct means the defaults. */
typedef struct gw_layer_order_params {
  gw_layer_params cut;
  double cutoff;  /* lateral (x-y) neighbour cutoff of psi_n within a layer (default 1.4) */
  gw_front_by by; /* which fraction makes a layer ordered */
  double level;   /* a layer is ordered when that fraction exceeds this (default 0.5) */
} gw_layer_order_params;

/* Default layer-order parameters (automatic cut, cutoff 1.4, fcc + hcp above 0.5). */
gw_layer_order_params gw_layer_order_params_default(void);

/* What one layer holds.  Means are over the counted spheres (skip[i] zero). */
typedef struct gw_layer_stats {
  double z_lo, z_hi;  /* boundaries */
  double z;           /* height of the layer: the slab middle, or (automatic cut) the
                              mean centre height of its counted spheres */
  long count;         /* counted centres */
  double areal;       /* count / (lx ly) */
  double areal_rel;   /* areal / (2 / sqrt 3), the close-packed (triangular) value */
  long psi_count;     /* counted spheres with at least one in-layer neighbour */
  double psi6_local;  /* mean |psi_6(i)| over those */
  double psi6_global; /* |mean psi_6(i)| over those */
  double psi4_local, psi4_global;
  double solid;           /* solid-like fraction (NaN without solid flags) */
  double frac[GW_NCLASS]; /* class fractions (NaN without classes) */
} gw_layer_stats;

/* The ordered front: the top of the contiguous run of ordered layers from the base. */
typedef struct gw_ordered_front {
  double h;     /* where the ordered fraction falls through the level, interpolated
                    linearly between the layer heights on either side; the top boundary of
                    the highest layer when every layer is ordered; NaN when the base layer
                    is not */
  double h_err; /* 1 sigma: the layer-resolution term (gap between those layer heights)
                    / sqrt(12) and a binomial bootstrap of the layer fractions, in
                    quadrature */
  int nordered; /* layers in the run */
  char why[96]; /* "" or why there is no front ("the base layer is not ordered", ...) */
} gw_ordered_front;

/* The layer-resolved order of one frame. */
typedef struct gw_layer_order {
  gw_layers cut;         /* the layers (reaching every sphere) */
  size_t nlayer;         /* layers in stats: up to the highest counted sphere */
  gw_layer_stats *stats; /* nlayer */
  double spacing;        /* mean distance between the heights of consecutive non-empty
                             layers (NaN with fewer than two) */
  size_t n;              /* spheres */
  long *layer;           /* n, layer of each sphere (-1: none) */
  double *psi6, *psi4;   /* n, |psi_n(i)| (0 without in-layer neighbours) */
  gw_ordered_front front;
} gw_layer_order;

/* psi_n(i) = (1/N_i) sum_j exp(i n theta_ij) over the N_i spheres j of the same layer
 * within the lateral cutoff (theta_ij: angle of the minimum-image bond in the x-y plane),
 * per-layer areal density, psi_4 and psi_6, solid and class fractions, and the ordered
 * front of frame f.  solid, cls and skip (n each) are nullable; spheres with skip[i]
 * nonzero are left out of every layer statistic but still count as neighbours. */
gw_status gw_layer_order_compute(const gw_layer_order_params *par, const gw_frame *f,
                                 const int *solid, const int *cls, const int *skip,
                                 gw_layer_order **out);

/* Free a layer order. NULL is allowed. */
void gw_layer_order_free(gw_layer_order *lo);

/* The crystalline front of gw_crystal_front_find fitted on these layers at their heights. */
gw_status gw_crystal_front_layers(const gw_layer_order *lo, double surface, gw_crystal_front *out);

/* ------------------------------------------------------- per-sphere fields */

/* What a per-sphere order field is. */
typedef enum gw_order_kind {
  GW_OF_Q,
  GW_OF_W,
  GW_OF_QBAR,
  GW_OF_WBAR,
  GW_OF_QW,
  GW_OF_WW,
  GW_OF_CLASS,
  GW_OF_SOLID,
  GW_OF_BONDS,
  GW_OF_PHI,
  GW_OF_SURF,
  GW_OF_PSI
} gw_order_kind;

/* One requested field: its kind, its l and its name. */
typedef struct gw_order_field {
  gw_order_kind kind;
  int l;
  char name[16];
} gw_order_field;

/* Most fields one plan holds. */
#define GW_ORDER_MAX_FIELDS 40

/* What to compute for every frame. */
typedef struct gw_order_plan {
  int nf;
  gw_order_field f[GW_ORDER_MAX_FIELDS];
  gw_bond_params bp;
  gw_voronoi_params vp;
  gw_solid_params sp;
  unsigned lmode, lbar, lw; /* bit l: q_lm needed with the mode's bonds, averaged, weighted */
  int need_vor, need_solid, need_class;
  int need_layers;           /* layer-resolved order (psi fields, layer tables) */
  gw_layer_order_params lop; /* its parameters (zeroed: the defaults) */
} gw_order_plan;

/* Per-frame working data. */
typedef struct gw_order_frame {
  gw_voronoi *vor;
  gw_bonds *b, *bw;          /* the mode's bonds, the weighted Voronoi bonds */
  gw_qlm *q[GW_LMAX + 1];    /* with the mode's bonds */
  gw_qlm *qbar[GW_LMAX + 1]; /* averaged */
  gw_qlm *qw[GW_LMAX + 1];   /* weighted */
  int *xi, *solid, *cls;     /* n each */
  gw_layer_order *lay;       /* layer-resolved order (plan's need_layers) */
} gw_order_frame;

/* Parse one field name ("q6", "w4bar", "q6w", "class", "phi", "psi6", ...) into f; 1 if
 * known. */
int gw_order_field_parse(const char *s, gw_order_field *f);

/* Add a comma list of fields to p (which starts zeroed, with its parameters set). */
gw_status gw_order_plan_add(gw_order_plan *p, const char *list);

/* Finish p: classes need q4, q6, w4, w6 and solid bonds; classes != 0 forces them and the
 * layer-resolved order on (layer tables, summaries, fronts). */
void gw_order_plan_finish(gw_order_plan *p, int classes);

/* Compute everything p asks for on frame f into o (release it after). */
gw_status gw_order_frame_compute(const gw_order_plan *p, const gw_frame *f, gw_order_frame *o);

/* Value of field fd for sphere i (a class as its gw_class number). */
double gw_order_field_value(const gw_order_field *fd, const gw_order_frame *o, size_t i);

/* Add p's fields to f as columns (integers for class, solid, bonds and surface), replacing
 * columns of the same names: what analyze order --xyz-out writes. */
gw_status gw_order_frame_columns(const gw_order_plan *p, const gw_order_frame *o, gw_frame *f);

/* Free what gw_order_frame_compute allocated. */
void gw_order_frame_release(gw_order_frame *o);

/* The frame-global order of a computed frame: what analyze order --summary writes. */
typedef struct gw_order_summary {
  size_t n;                              /* spheres counted: all but the surface cells */
  double Q[GW_LMAX + 1], W[GW_LMAX + 1]; /* global Q_l, W_l for the plan's lmode; NaN else */
  double frac[GW_NCLASS];                /* class fractions of those counted; NaN if none */
} gw_order_summary;

/* Summarise frame f's computed order o (surface cells, when cells exist, left out). */
gw_status gw_order_frame_summary(const gw_order_plan *p, const gw_frame *f, const gw_order_frame *o,
                                 gw_order_summary *s);

#ifdef __cplusplus
}
#endif

#endif /* GW_ORDER_H */
