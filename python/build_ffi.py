"""Emit the C source of granwave's Python extension (granwave._gw) with cffi's API mode.

CMake runs `python3 build_ffi.py OUT.c` and compiles OUT.c against the project's static
libraries, so the extension calls the same C code as the command line.  The declarations
below are the part of the public headers the module uses; '...' lets the C compiler fill in
struct layouts, so they cannot drift from the headers."""
import sys

import cffi

CDEF = r"""
typedef enum gw_status { GW_OK = 0, GW_END = 1, GW_ERR_IO = -1, GW_ERR_FORMAT = -2,
  GW_ERR_NOMEM = -3, GW_ERR_ARG = -4, GW_ERR_RANGE = -5, GW_ERR_NUMERIC = -6 } gw_status;
const char *gw_error_message(void);
void gw_error_clear(void);
const char *gw_version(void);

#define GW_KEY_MAX ...
#define GW_STR_MAX ...
enum { GW_META_SHAKE, GW_META_A, GW_META_BRANCH, GW_META_RAMP, GW_META_REALIZATION,
       GW_META_SEED };
typedef struct gw_box { double lx, ly, lz; int pbc[3]; } gw_box;
typedef struct gw_kv { char key[]; char *value; ...; } gw_kv;
typedef struct gw_meta {
  unsigned set; long long shake; double amplitude; char branch[]; char ramp[];
  long long realization; unsigned long long seed; int nextra; gw_kv *extra; ...;
} gw_meta;
typedef enum gw_coltype { GW_COL_REAL = 'R', GW_COL_INT = 'I', GW_COL_STR = 'S',
                          GW_COL_BOOL = 'L' } gw_coltype;
typedef struct gw_column {
  char name[]; gw_coltype type; int width; double *real; long long *integer; char *str; ...;
} gw_column;
typedef struct gw_frame {
  size_t n; gw_box box; double *pos; long long *id; gw_meta meta; int ncol;
  gw_column col[]; ...;
} gw_frame;
gw_frame *gw_frame_alloc(void);
void gw_frame_free(gw_frame *f);
gw_status gw_frame_resize(gw_frame *f, size_t n);
gw_status gw_frame_copy(gw_frame *dst, const gw_frame *src);
int gw_frame_add_column(gw_frame *f, const char *name, gw_coltype type, int width);
int gw_frame_find_column(const gw_frame *f, const char *name);
gw_status gw_meta_set(gw_meta *m, const char *key, const char *value);

typedef enum gw_format { GW_FORMAT_AUTO = 0, GW_FORMAT_XYZ, GW_FORMAT_LAMMPS } gw_format;
typedef struct gw_read_opts { gw_format format; double diameter; ...; } gw_read_opts;
typedef struct gw_reader gw_reader;
gw_read_opts gw_read_opts_default(void);
gw_status gw_reader_open(const char *path, const gw_read_opts *opts, gw_reader **out);
gw_status gw_reader_next(gw_reader *r, gw_frame *f);
gw_status gw_reader_skip(gw_reader *r, gw_frame *f);
void gw_reader_close(gw_reader *r);
gw_format gw_reader_format(const gw_reader *r);
const char *gw_format_name(gw_format fmt);

typedef struct gw_afile { FILE *fp; ...; } gw_afile;
gw_status gw_afile_open(const char *path, gw_afile *af);
gw_status gw_afile_finish(gw_afile *af, int ok);
gw_status gw_xyz_write(FILE *fp, const gw_frame *f);

/* analyze */
typedef struct gw_profile_params { double dz, zbase, radius; size_t nfixed; ...; } gw_profile_params;
typedef struct gw_profile { gw_profile_params par; size_t nlayer; double area; double *phi; long *count; size_t lost; ...; } gw_profile;
gw_profile_params gw_profile_params_default(void);
gw_status gw_profile_alloc(const gw_profile_params *par, gw_profile **out);
void gw_profile_free(gw_profile *pr);
gw_status gw_profile_compute(gw_profile *pr, const gw_frame *f);
double gw_profile_zlo(const gw_profile *pr, size_t k);
typedef struct gw_bulk_params { double zone_lo, zone_hi, radius; ...; } gw_bulk_params;
typedef struct gw_bulk { size_t n; double area, Z, top, h0, h1, phi, phiZ; ...; } gw_bulk;
gw_bulk_params gw_bulk_params_default(void);
gw_status gw_bulk_compute(const gw_bulk_params *par, const gw_frame *f, gw_bulk *out);
double gw_slab_volume(double zc, double r, double a, double b);
typedef struct gw_ensemble { int nvar; size_t ngroup; long long *key; long *count; ...; } gw_ensemble;
gw_status gw_ensemble_alloc(int nvar, gw_ensemble **out);
void gw_ensemble_free(gw_ensemble *e);
gw_status gw_ensemble_add(gw_ensemble *e, long long key, const double *x, const char *const *tags);
gw_status gw_ensemble_require_n(gw_ensemble *e, size_t n, long frame);
double gw_ensemble_mean(const gw_ensemble *e, size_t g, int v);
typedef enum gw_step_shape { GW_STEP_TANH = 0, GW_STEP_ERF = 1 } gw_step_shape;
typedef struct gw_step_params { gw_step_shape shape; ...; } gw_step_params;
typedef struct gw_step_fit {
  double h, w, lo, hi, h_err, w_err, lo_err, hi_err, chi2; int dof; double chi2_red;
  int w_fixed; ...;
} gw_step_fit;
typedef struct gw_front_params {
  gw_step_params step; double base_skip, top_skip, smooth, min_signif; ...;
} gw_front_params;
typedef struct gw_front {
  double z_lo, z_hi; size_t npts; int fit_ok; gw_step_fit fit; int mid_ok; double h_mid;
  char why[]; ...;
} gw_front;
gw_front_params gw_front_params_default(void);
gw_status gw_front_find(const gw_front_params *par, size_t n, const double *z, const double *y,
                        const double *sigma, double surface, gw_front *out);
gw_status gw_front_speed(size_t n, const double *t, const double *h, const double *err,
                         double half_window, double *speed, double *speed_err);
gw_status gw_front_speeds(size_t n, const long long *realization, const double *t,
                          const double *h, const double *err, double half_window, double *speed,
                          double *speed_err);
gw_status gw_front_find_mean(const gw_front_params *par, const gw_ensemble *e, size_t g, int v0,
                             size_t n, const double *z, double surface, gw_front *out);
typedef enum gw_law { GW_LAW_KNIGHT = 0, GW_LAW_KWW = 1 } gw_law;
#define GW_LAW_NP ...
typedef struct gw_law_fit {
  gw_law law; size_t n; double p[]; double err[]; double cov[]; double chi2; int dof;
  double chi2_red, aic, bic; int weighted, iter; ...;
} gw_law_fit;
double gw_law_eval(gw_law law, const double *p, double t);
const char *gw_law_name(gw_law law);
const char *gw_law_param_name(gw_law law, int k);
gw_status gw_law_fit_run(gw_law law, size_t n, const double *t, const double *y,
                         const double *sigma, gw_law_fit *out);
void gw_law_akaike_weights(int m, const gw_law_fit *fits, double *w);
typedef struct gw_wave_params { double phi0, phimax, z00, zone_lo, zone_hi; ...; } gw_wave_params;
typedef struct gw_wave_state {
  double zmax, z0, Z, h0, h1, phi, product; int regime; ...;
} gw_wave_state;
gw_wave_params gw_wave_params_make(double phi0, double phimax, double z00);
gw_status gw_wave_check(const gw_wave_params *par);
double gw_wave_zfinal(const gw_wave_params *par);
void gw_wave_eval(const gw_wave_params *par, double zmax, gw_wave_state *out);
typedef struct gw_wave_speed_fit { double v, v_err, chi2; int dof; double chi2_red; ...; } gw_wave_speed_fit;
gw_status gw_wave_fit_speed(const gw_wave_params *par, size_t n, const double *t, const double *phi,
                            const double *sigma, gw_wave_speed_fit *out);
typedef struct gw_wave_path { double speed; size_t n; double *t, *h; double tail_speed; ...; } gw_wave_path;
gw_status gw_wave_path_points(size_t n, const double *t, const double *h, gw_wave_path *out);
double gw_wave_path_at(const gw_wave_path *p, double t);
void gw_wave_path_free(gw_wave_path *p);
typedef struct gw_table { int ncol; size_t nrow; char **name; ...; } gw_table;
gw_status gw_table_read(const char *path, gw_table **out);
void gw_table_free(gw_table *t);
int gw_table_col(const gw_table *t, const char *name);
double gw_table_num(const gw_table *t, size_t r, int c);
const char *gw_table_str(const gw_table *t, size_t r, int c);

/* order */
typedef struct gw_voronoi_params {
  double halo, top_margin, face_threshold; int keep_faces; long slab_spheres; int threads; ...;
} gw_voronoi_params;
typedef struct gw_voronoi {
  size_t n; double lx, ly, ztop; double *pos, *volume, *area, *phi; int *surface, *nface; ...;
} gw_voronoi;
gw_voronoi_params gw_voronoi_params_default(void);
gw_status gw_voronoi_compute(const gw_voronoi_params *par, const gw_frame *f, gw_voronoi **out);
void gw_voronoi_free(gw_voronoi *v);

typedef struct gw_bond_params { ...; } gw_bond_params;
typedef struct gw_solid_params { double d_c; int xi_c; ...; } gw_solid_params;
typedef struct gw_layer_params { double dz; ...; } gw_layer_params;
typedef enum gw_front_by { GW_FRONT_CRYSTAL = 0, GW_FRONT_SOLID = 1 } gw_front_by;
typedef struct gw_layer_order_params {
  gw_layer_params cut; double cutoff; gw_front_by by; double level; ...;
} gw_layer_order_params;
gw_layer_order_params gw_layer_order_params_default(void);
typedef struct gw_layer_stats {
  double z_lo, z_hi, z; long count; double areal, areal_rel; long psi_count;
  double psi6_local, psi6_global, psi4_local, psi4_global, solid; double frac[]; ...;
} gw_layer_stats;
typedef struct gw_ordered_front { double h, h_err; int nordered; char why[]; ...; } gw_ordered_front;
typedef struct gw_layer_order {
  size_t nlayer; gw_layer_stats *stats; double spacing; gw_ordered_front front; ...;
} gw_layer_order;
typedef struct gw_crystal_front { double h, h_err, w, w_err, h_mid; int fit_ok; char why[]; ...; } gw_crystal_front;
gw_status gw_crystal_front_layers(const gw_layer_order *lo, double surface, gw_crystal_front *out);
typedef struct gw_qlm gw_qlm;
void gw_qlm_global(const gw_qlm *q, const int *mask, double *Ql, double *Wl);
#define GW_LMIN ...
#define GW_LMAX ...
typedef enum gw_order_kind { GW_OF_Q, GW_OF_W, GW_OF_QBAR, GW_OF_WBAR, GW_OF_QW, GW_OF_WW,
  GW_OF_CLASS, GW_OF_SOLID, GW_OF_BONDS, GW_OF_PHI, GW_OF_SURF, GW_OF_PSI } gw_order_kind;
typedef struct gw_order_field { gw_order_kind kind; int l; char name[]; ...; } gw_order_field;
typedef struct gw_order_plan {
  int nf; gw_order_field f[]; gw_bond_params bp; gw_voronoi_params vp; gw_solid_params sp;
  unsigned lmode; int need_vor; gw_layer_order_params lop; ...;
} gw_order_plan;
typedef struct gw_order_frame { gw_voronoi *vor; gw_qlm *q[]; int *cls; gw_layer_order *lay; ...; } gw_order_frame;
gw_bond_params gw_bond_params_default(void);
gw_status gw_bond_mode_parse(const char *text, gw_bond_params *par);
gw_solid_params gw_solid_params_default(void);
gw_status gw_order_plan_add(gw_order_plan *p, const char *list);
void gw_order_plan_finish(gw_order_plan *p, int classes);
gw_status gw_order_frame_compute(const gw_order_plan *p, const gw_frame *f, gw_order_frame *o);
double gw_order_field_value(const gw_order_field *fd, const gw_order_frame *o, size_t i);
void gw_order_frame_release(gw_order_frame *o);
typedef struct gw_order_summary { size_t n; double Q[]; double W[]; double frac[]; ...; } gw_order_summary;
gw_status gw_order_frame_summary(const gw_order_plan *p, const gw_frame *f,
                                 const gw_order_frame *o, gw_order_summary *s);
gw_status gw_order_frame_columns(const gw_order_plan *p, const gw_order_frame *o, gw_frame *f);
int gw_order_field_parse(const char *s, gw_order_field *f);
#define GW_CLASS_COUNT ...
const char *gw_class_label(int k);

/* render */
typedef struct gw_image { int w, h; uint8_t *px; ...; } gw_image;
void gw_image_free(gw_image *img);
typedef enum gw_backend { GW_BACKEND_OSMESA = 0, GW_BACKEND_EGL = 1 } gw_backend;
gw_status gw_backend_parse(const char *name, gw_backend *out);
typedef enum gw_view_kind { GW_VIEW_SIDE = 0, GW_VIEW_TOP = 1, GW_VIEW_PERSPECTIVE = 2 } gw_view_kind;
gw_status gw_view_parse(const char *name, gw_view_kind *out);
typedef enum gw_cmap { GW_CMAP_VIRIDIS = 0, GW_CMAP_CATEGORICAL = 1 } gw_cmap;
gw_status gw_cmap_parse(const char *name, gw_cmap *out);
typedef struct gw_render_params {
  int width, height, aa; gw_view_kind view; double azimuth, elevation, distance, fov, zmax;
  int ao; int outline; float background[3]; ...;
} gw_render_params;
typedef struct gw_renderer gw_renderer;
gw_status gw_renderer_alloc(gw_backend b, gw_renderer **out);
void gw_renderer_free(gw_renderer *r);
const char *gw_renderer_describe(const gw_renderer *r);
typedef struct gw_panel {
  const gw_frame *frame; char *label; char field[]; gw_cmap cmap; int cmap_set;
  double range[2]; int range_set; gw_view_kind view; double used_range[2]; ...;
} gw_panel;
typedef struct gw_strip {
  gw_render_params params; char *title; int columns; int colorbar; int npanel; ...;
} gw_strip;
#define GW_STRIP_MAX_PANELS ...
void gw_strip_init(gw_strip *s);
gw_panel *gw_strip_add_panel(gw_strip *s);
gw_status gw_strip_check(gw_strip *s);
gw_status gw_strip_render(gw_renderer *r, gw_strip *s, gw_image *out);
typedef struct gw_png_text { const char *key; const char *value; ...; } gw_png_text;
gw_status gw_png_write(const char *path, const gw_image *img, const gw_png_text *text, int ntext);
gw_status gw_png_read(const char *path, gw_image *img, int nkeys, const char *const *keys,
                      char **vals);

/* sim */
typedef int... sig_atomic_t;
typedef enum gw_recomp_mode { GW_RECOMP_COOPERATIVE = 0, GW_RECOMP_SEQUENTIAL = 1 } gw_recomp_mode;
typedef enum gw_mc_rule { GW_MC_REACH = 0, GW_MC_FIXED = 1 } gw_mc_rule;
typedef struct gw_sim_params {
  gw_box box; size_t n; unsigned long long seed; const char *rng_name; gw_mc_rule mc_rule;
  int n_sweeps; double mc_reach, mc_accept; int mc_max_sweeps; double g_mc;
  gw_recomp_mode recomp; double delta, eps_c, eps_lat, eps_f; int wedged; long max_rounds;
  double seg_max, skin; int lockstep; double gas_phi; gw_recomp_mode deposit; int check; ...;
} gw_sim_params;
void gw_sim_params_default(gw_sim_params *p);
gw_status gw_sim_params_check(const gw_sim_params *p);
gw_status gw_sim_memory_check(size_t n, long long copies);
#define GW_MAX_RAMP_ENDS ...
#define GW_MAX_AT ...
typedef struct gw_schedule { int nends; double ends[]; double step; long long total; ...; } gw_schedule;
gw_status gw_schedule_constant(gw_schedule *s, double A, long long shakes);
gw_status gw_schedule_ramps(gw_schedule *s, const double *ends, int nends, double step);
gw_status gw_schedule_check_at(const gw_schedule *s, const double *at, int nat);
typedef struct gw_run {
  gw_schedule sched; long long every; int nat; double at[]; long long checkpoint_every;
  sig_atomic_t *stop; ...;
} gw_run;
typedef struct gw_sim_job {
  gw_sim_params p; unsigned long long master; gw_run run; const gw_frame *const *beds;
  long nbeds; ...;
} gw_sim_job;
typedef gw_status (*gw_realization_fn)(long long r, FILE *traj, FILE *log, void *ctx);
gw_status gw_sim_ensemble(long long r0, long long count, int nthreads, gw_realization_fn fn,
                          void *ctx, FILE *traj, FILE *log);
int gw_sim_default_threads(void);
const char *gw_sim_log_header(void);
gw_status gw_sim_run_deposit_task(long long r, FILE *traj, FILE *log, void *job);
gw_status gw_sim_run_task(long long r, FILE *traj, FILE *log, void *job);
typedef struct gw_progress gw_progress;
gw_status gw_sim_run_single(const gw_sim_job *j, long long r, const char *out, const char *log,
                            const char *resume, const char *ckpt, gw_progress *prog,
                            long long *shake);
int fputs(const char *s, FILE *fp);
"""

SOURCE = r"""
#include "gw_core.h"
#include "gw_analyze.h"
#include "gw_order.h"
#include "gw_render.h"
#include "gw_sim.h"
"""


def main(out):
    ffi = cffi.FFI()
    ffi.cdef(CDEF)
    ffi.set_source("granwave._gw", SOURCE)
    ffi.emit_c_code(out)


if __name__ == "__main__":
    main(sys.argv[1])
