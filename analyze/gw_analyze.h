/* analyze/gw_analyze.h -- the analysis library (gw_analyze): exact layer densities, bulk
 * measures, ensemble statistics, smooth-step fronts, compaction-law fits, the consolidation-wave
 * model, small CSV tables and PLplot figures.
 *
 * Units as in gw_core.h: lengths in sphere diameters, heights of centres above the base,
 * time in shakes.  Packing fractions come from exact sphere-slab intersection volumes
 * (spherical caps), never from counting centres.  Every function that can fail returns a
 * gw_status and leaves a message in gw_error_message(); none calls exit().
 */
#ifndef GW_ANALYZE_H
#define GW_ANALYZE_H

#include <stddef.h>
#include <stdio.h>

#include "gw_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------ layer profile */

/* How to cut a frame into horizontal layers. */
typedef struct gw_profile_params {
  double dz;     /* layer thickness (default 0.5) */
  double zbase;  /* bottom of layer 0 (default 0, the base plane) */
  double radius; /* sphere radius (default 0.5) */
  size_t nfixed; /* use exactly this many layers (0: enough to hold every sphere) */
} gw_profile_params;

/* The layer profile of the last frame given to gw_profile_compute. */
typedef struct gw_profile {
  gw_profile_params par;
  size_t nlayer; /* layers in use */
  size_t cap;    /* allocated layers */
  double area;   /* lx * ly of the frame */
  double *phi;   /* nlayer, packing fraction of each layer */
  long *count;   /* nlayer, sphere centres in each layer */
  size_t lost;   /* spheres (partly) outside a fixed layer range */
} gw_profile;

/* Default profile parameters (dz 0.5 from the base, radius 0.5). */
gw_profile_params gw_profile_params_default(void);

/* Allocate a profile workspace; the parameters are checked and copied. */
gw_status gw_profile_alloc(const gw_profile_params *par, gw_profile **out);

/* Free a profile workspace. NULL is allowed. */
void gw_profile_free(gw_profile *pr);

/* Compute the exact layer packing fractions and centre counts of frame f. */
gw_status gw_profile_compute(gw_profile *pr, const gw_frame *f);

/* Height of the bottom of layer k. */
double gw_profile_zlo(const gw_profile *pr, size_t k);

/* --------------------------------------------------------------- bulk measures */

/* The central zone and sphere size for bulk measures. */
typedef struct gw_bulk_params {
  double zone_lo; /* lower zone plane as a multiple of Z (default 0.2) */
  double zone_hi; /* upper zone plane as a multiple of Z (default 1.8) */
  double radius;  /* sphere radius (default 0.5) */
} gw_bulk_params;

/* Bulk measures of one frame. */
typedef struct gw_bulk {
  size_t n;    /* spheres */
  double area; /* lx * ly */
  double Z;    /* mean centre height (volume-weighted for equal spheres) */
  double top;  /* top surface: highest sphere top, max z + r */
  double h0;   /* lower zone plane, zone_lo * Z */
  double h1;   /* upper zone plane, zone_hi * Z */
  double phi;  /* exact packing fraction between h0 and h1 */
  double phiZ; /* phi * Z */
} gw_bulk;

/* Default bulk parameters (zone 0.2Z to 1.8Z, radius 0.5). */
gw_bulk_params gw_bulk_params_default(void);

/* Compute Z, the top, the central-zone packing fraction and phi*Z of frame f. */
gw_status gw_bulk_compute(const gw_bulk_params *par, const gw_frame *f, gw_bulk *out);

/* Exact packing fraction of frame f between heights a < b (radius r). */
gw_status gw_phi_between(const gw_frame *f, double r, double a, double b, double *phi);

/* ------------------------------------------------------- ensemble statistics */

#define GW_ENS_TAGS 2 /* string tags kept per group (branch, ramp) */

/* Running means and variances of nvar observables, grouped by an integer key (shake). */
typedef struct gw_ensemble {
  int nvar;       /* observables per sample */
  size_t ngroup;  /* groups, sorted by key */
  size_t cap;     /* allocated groups */
  long long *key; /* ngroup, group keys in increasing order */
  long *count;    /* ngroup, samples per group */
  double *mean;   /* ngroup x nvar, running means */
  double *m2;     /* ngroup x nvar, sums of squared deviations (Welford) */
  char *tag;      /* ngroup x GW_ENS_TAGS x GW_KEY_MAX, tags of the group's first sample */
  size_t nref;    /* sphere count every sample must have (0 until the first check) */
} gw_ensemble;

/* Allocate an empty ensemble of nvar observables. */
gw_status gw_ensemble_alloc(int nvar, gw_ensemble **out);

/* Free an ensemble. NULL is allowed. */
void gw_ensemble_free(gw_ensemble *e);

/* Add one sample x (nvar values) to group key; tags (GW_ENS_TAGS strings) is nullable. */
gw_status gw_ensemble_add(gw_ensemble *e, long long key, const double *x, const char *const *tags);

/* Fail with GW_ERR_FORMAT unless every frame checked has the same sphere count n. */
gw_status gw_ensemble_require_n(gw_ensemble *e, size_t n, long frame);

/* Mean of observable v in group g. */
double gw_ensemble_mean(const gw_ensemble *e, size_t g, int v);

/* Standard error of the mean of v in group g (NaN with fewer than two samples). */
double gw_ensemble_stderr(const gw_ensemble *e, size_t g, int v);

/* Tag j of group g. */
const char *gw_ensemble_tag(const gw_ensemble *e, size_t g, int j);

/* Mean of observable v over the last k groups, with its standard error (*err may be NaN). */
gw_status gw_ensemble_late(const gw_ensemble *e, int v, size_t k, double *mean, double *err);

/* -------------------------------------------------------------- smooth steps */

/* Shape of a smooth step S(u) rising from 0 to 1 around u = 0. */
typedef enum gw_step_shape {
  GW_STEP_TANH = 0, /* S = (1 + tanh u) / 2 */
  GW_STEP_ERF = 1   /* S = (1 + erf u) / 2 */
} gw_step_shape;

/* Options of a smooth-step fit y = lo + (hi - lo) S((x - h) / w). */
typedef struct gw_step_params {
  gw_step_shape shape;     /* default tanh */
  double w0;               /* starting width (0: a tenth of the x range, at least two spacings) */
  int max_iter;            /* iterations of the trust-region solver (default 200) */
  double xtol, gtol, ftol; /* GSL stopping tolerances (1e-8, 1e-8, 1e-10) */
  int scale_cov;           /* scale the covariance by chi2/dof (default 1; always if no sigma) */
  int correlated;          /* widen errors for correlated residuals (default 1) */
  double corr_length;      /* known correlation length of the data in x (0: none; fronts: 1) */
  double w_min;            /* narrowest resolvable width (0: half the point spacing) */
} gw_step_params;

/* A fitted step: height h, width w and the plateaus below (lo) and above (hi). */
typedef struct gw_step_fit {
  double h, w, lo, hi;                 /* fitted parameters (w > 0) */
  double h_err, w_err, lo_err, hi_err; /* 1-sigma errors */
  double chi2;                         /* weighted (or plain) sum of squared residuals */
  int dof;                             /* n - 4 */
  double chi2_red;                     /* chi2 / dof */
  double rho1;                         /* lag-1 autocorrelation of the residuals */
  double inflate;                      /* factor applied to the errors for correlation */
  int w_fixed;                         /* width unresolved: refitted with w = w_min fixed */
  int iter;                            /* solver iterations */
} gw_step_fit;

/* Default step-fit options. */
gw_step_params gw_step_params_default(void);

/* Value of the step at x. */
double gw_step_eval(gw_step_shape shape, double x, double h, double w, double lo, double hi);

/* Fit a smooth step to n points (x increasing); sigma (n errors) is nullable.  Neighbouring
 * layers share spheres, so residuals are correlated: with par->correlated the errors are
 * widened by sqrt(1 + 2 sum_k rho_k) over the positive autocorrelations of the residuals,
 * and at least by the factor for averages over windows corr_length wide.  A step narrower
 * than w_min is refitted with its width fixed at w_min (w_err is then NaN). */
gw_status gw_step_fit_run(const gw_step_params *par, size_t n, const double *x, const double *y,
                          const double *sigma, gw_step_fit *out);

/* Model-free step height: where y smoothed over 2*half+1 points crosses the midpoint of
 * its plateaus (means of the lowest and highest quarters); of several crossings, the one
 * splitting y into the most different halves. */
gw_status gw_step_midpoint(size_t n, const double *x, const double *y, size_t half, double *h);

/* ---------------------------------------------------------------------- fronts */

/* Where to look for a front in a layer profile. */
typedef struct gw_front_params {
  gw_step_params step; /* the smooth-step fit */
  double base_skip;    /* leave out layers centred below this height (default 1) */
  double top_skip;     /* leave out layers centred within this of the surface (default 1.5) */
  double smooth;       /* smoothing length of the model-free estimate (default 1) */
  double min_signif;   /* least step height |lo - hi| in units of its error (default 5) */
  int denser_below;    /* 1: a front must have lo > hi (default); 0: either way */
} gw_front_params;

/* The front found in one profile. */
typedef struct gw_front {
  double z_lo, z_hi; /* fit window (layer centres) */
  size_t npts;       /* layers in the window */
  int fit_ok;        /* the fit converged, inside the window, with a significant step */
  gw_step_fit fit;   /* valid when fit_ok */
  int mid_ok;        /* the model-free estimate exists */
  double h_mid;      /* model-free front height */
  char why[160];     /* why the fit or the estimate failed ("" when both worked) */
} gw_front;

/* Default front options. */
gw_front_params gw_front_params_default(void);

/* Find the front in a profile (n layers at heights z, values y, errors sigma nullable)
 * below a surface height; a failed fit is reported in out, not as an error. */
gw_status gw_front_find(const gw_front_params *par, size_t n, const double *z, const double *y,
                        const double *sigma, double surface, gw_front *out);

/* Front speed at each of n times from a linear fit of h over the points with
 * |t - t_i| <= half_window (weighted by 1/err^2 if err is given); NaN where < 3 points. */
gw_status gw_front_speed(size_t n, const double *t, const double *h, const double *err,
                         double half_window, double *speed, double *speed_err);

/* Front speeds of n rows of several series: the rows of one realization, in their order,
 * are one series for gw_front_speed (h and err NaN where a row has no front). */
gw_status gw_front_speeds(size_t n, const long long *realization, const double *t, const double *h,
                          const double *err, double half_window, double *speed, double *speed_err);

/* The front of an ensemble's mean profile in group g (observables v0 .. v0 + n - 1 of e
 * are the layers at heights z), weighted by their standard errors when the group has two
 * samples or more and every error is finite; an empty layer, with no scatter, takes the
 * smallest error seen. */
gw_status gw_front_find_mean(const gw_front_params *par, const gw_ensemble *e, size_t g, int v0,
                             size_t n, const double *z, double surface, gw_front *out);

/* -------------------------------------------------------- compaction laws */

/* A compaction law phi(t) with four parameters. */
typedef enum gw_law {
  GW_LAW_KNIGHT = 0, /* phi_f - dphi / (1 + B ln(1 + t / tau)), Knight et al. 1995 */
  GW_LAW_KWW = 1     /* phi_inf - (phi_inf - phi_0) exp(-(t / tau)^beta) */
} gw_law;

#define GW_LAW_NP 4 /* parameters of every law */

/* A fitted compaction law. */
typedef struct gw_law_fit {
  gw_law law;
  size_t n;                          /* points fitted */
  double p[GW_LAW_NP];               /* parameters, in gw_law_param_name order */
  double err[GW_LAW_NP];             /* 1-sigma errors (covariance scaled by chi2/dof) */
  double cov[GW_LAW_NP * GW_LAW_NP]; /* covariance of p */
  double chi2;                       /* weighted (or plain) sum of squared residuals */
  int dof;                           /* n - 4 */
  double chi2_red;                   /* chi2 / dof */
  double aic;                        /* Akaike criterion (corrected for small n) */
  double bic;                        /* Bayesian criterion */
  int weighted;                      /* sigma was given */
  int iter;                          /* solver iterations of the final fit */
} gw_law_fit;

/* Value of a law with parameters p at time t. */
double gw_law_eval(gw_law law, const double *p, double t);

/* Short name of a law ("knight", "kww"). */
const char *gw_law_name(gw_law law);

/* Name of parameter k of a law ("phi_f", "dphi", "B", "tau"; "phi_inf", ...). */
const char *gw_law_param_name(gw_law law, int k);

/* Fit a law to n points (t >= 0); sigma (n errors) is nullable; needs n > 4. */
gw_status gw_law_fit_run(gw_law law, size_t n, const double *t, const double *y,
                         const double *sigma, gw_law_fit *out);

/* Akaike weights of m fits of the same data (w[m], summing to 1). */
void gw_law_akaike_weights(int m, const gw_law_fit *fits, double *w);

/* ------------------------------------------------- consolidation-wave model */

/* The consolidation-wave model of the seed (eqs. 1-7, eq. 8 with its first term squared). */
typedef struct gw_wave_params {
  double phi0;    /* initial uniform packing fraction, kept above the front */
  double phimax;  /* packing fraction below the front */
  double z00;     /* initial surface height z0(0) = 2 Z(0) */
  double zone_lo; /* central zone as multiples of Z (default 0.2 and 1.8) */
  double zone_hi;
} gw_wave_params;

/* The model bed with its front at zmax. */
typedef struct gw_wave_state {
  double zmax;    /* front height, clamped to [0, zfinal] */
  double z0;      /* surface height (eq. 1) */
  double Z;       /* mean height (eq. 2) */
  double h0, h1;  /* zone planes */
  double phi;     /* central-zone packing fraction (eqs. 3-5) */
  double product; /* phi Z / (phimax Z(inf)), normalised to 1 at t = inf */
  int regime;     /* 0: front below h0; 1: inside the zone; 2: above h1 */
} gw_wave_state;

/* Default model parameters for given phi0, phimax and z00 (zone 0.2Z to 1.8Z). */
gw_wave_params gw_wave_params_make(double phi0, double phimax, double z00);

/* Check the parameters (positive densities and height, zone inside [0, 2]). */
gw_status gw_wave_check(const gw_wave_params *par);

/* Front height at which the front meets the surface (the end of consolidation). */
double gw_wave_zfinal(const gw_wave_params *par);

/* Evaluate the model with the front at zmax (finite for every phimax, including phi0). */
void gw_wave_eval(const gw_wave_params *par, double zmax, gw_wave_state *out);

/* Eq. 8 with its first term squared: Z/Z(0) from the front, valid while zmax < h0. */
double gw_wave_eq8(const gw_wave_params *par, double zmax);

/* A front speed fitted to a simulation's central-zone phi(t). */
typedef struct gw_wave_speed_fit {
  double v;        /* front speed, diameters per shake (the front starts at the base at t = 0) */
  double v_err;    /* 1-sigma error from chi2 = min + chi2/dof (scaled like the other fits) */
  double chi2;     /* weighted (or plain) sum of squared residuals */
  int dof;         /* n - 1 */
  double chi2_red; /* chi2 / dof */
} gw_wave_speed_fit;

/* Fit the constant front speed of the model to n values phi(t) (sigma nullable). */
gw_status gw_wave_fit_speed(const gw_wave_params *par, size_t n, const double *t, const double *phi,
                            const double *sigma, gw_wave_speed_fit *out);

/* The front's path z_max(t) the model follows: measured heights, or a constant speed. */
typedef struct gw_wave_path {
  double speed;      /* with no points: z_max = speed * t from the base at t = 0 */
  size_t n;          /* points, in increasing t (one per shake) */
  double *t, *h;     /* n each */
  double tail_speed; /* beyond the last point: the mean speed of the last third, >= 0 */
} gw_wave_path;

/* A path from n measured front heights (rows with a non-finite t or h left out), averaged
 * per shake (t cut to an integer); out->n is 0 when no row is usable.  Free it after. */
gw_status gw_wave_path_points(size_t n, const double *t, const double *h, gw_wave_path *out);

/* The front height at t: linear between the points, from 0 at t = 0 before the first. */
double gw_wave_path_at(const gw_wave_path *p, double t);

/* Free a path's points (the struct itself is the caller's). */
void gw_wave_path_free(gw_wave_path *p);

/* ---------------------------------------------------------------- CSV tables */

/* A CSV table read whole (tables are small: one row per frame or shake). */
typedef struct gw_table {
  int ncol;    /* columns */
  size_t nrow; /* data rows */
  char **name; /* ncol, header names */
  char **cell; /* nrow x ncol, cell text */
  double *num; /* nrow x ncol, cell values (NaN if empty or not a number) */
  long *line;  /* nrow, the file line each row was read from (for messages) */
} gw_table;

/* Read a CSV file with a header row ("-" is standard input). */
gw_status gw_table_read(const char *path, gw_table **out);

/* Free a table. NULL is allowed. */
void gw_table_free(gw_table *t);

/* Index of the column named name, or -1. */
int gw_table_col(const gw_table *t, const char *name);

/* Value of column c in row r. */
double gw_table_num(const gw_table *t, size_t r, int c);

/* Text of column c in row r. */
const char *gw_table_str(const gw_table *t, size_t r, int c);

/* Write a header row from ncol names. */
void gw_csv_header(FILE *fp, int ncol, const char *const *names);

/* Write one number cell (shortest round-trip text; NaN as an empty cell); sep before it
 * unless first. */
void gw_csv_num(FILE *fp, double x, int first);

/* Significant digits that mean the shortest round-trip text of gw_csv_num. */
#define GW_CSV_EXACT 17

/* Write one number cell with digits significant digits ("%.*g", NaN as an empty cell);
 * digits >= GW_CSV_EXACT (or <= 0) writes the shortest round-trip text of gw_csv_num. */
void gw_csv_num_digits(FILE *fp, double x, int digits, int first);

/* Write one integer cell. */
void gw_csv_int(FILE *fp, long long x, int first);

/* Write one text cell, quoted if it holds a comma, quote or newline. */
void gw_csv_str(FILE *fp, const char *s, int first);

/* ---------------------------------------------------------------------- plots */

/* One curve of a plot. */
typedef struct gw_plot_series {
  const char *label;  /* legend text */
  size_t n;           /* points */
  const double *x;    /* n */
  const double *y;    /* n */
  const double *yerr; /* n 1-sigma errors, nullable; NaN entries are skipped */
  int symbol_only;    /* draw symbols without joining lines */
} gw_plot_series;

/* Layout of a figure. */
typedef struct gw_plot_params {
  const char *title; /* nullable */
  const char *xlabel;
  const char *ylabel;
  int width, height; /* pixels (default 1200 x 900) */
  int logx;          /* logarithmic x axis (x <= 0 skipped) */
  int legend_corner; /* 0 top right, 1 bottom right, 2 top left, 3 bottom left */
} gw_plot_params;

/* Default figure layout. */
gw_plot_params gw_plot_params_default(void);

/* Draw ns series into a PNG at path (written atomically) with PLplot's cairo driver
 * (PLplot keeps global state: one figure at a time, not thread-safe). */
gw_status gw_plot_png(const char *path, const gw_plot_params *par, int ns, const gw_plot_series *s);

#ifdef __cplusplus
}
#endif

#endif /* GW_ANALYZE_H */
