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
typedef struct gw_profile { size_t nlayer; double area; double *phi; long *count; size_t lost; ...; } gw_profile;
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
typedef struct gw_layer_order_params { ...; } gw_layer_order_params;
typedef enum gw_order_kind { GW_OF_Q, GW_OF_W, GW_OF_QBAR, GW_OF_WBAR, GW_OF_QW, GW_OF_WW,
  GW_OF_CLASS, GW_OF_SOLID, GW_OF_BONDS, GW_OF_PHI, GW_OF_SURF, GW_OF_PSI } gw_order_kind;
typedef struct gw_order_field { gw_order_kind kind; int l; char name[]; ...; } gw_order_field;
typedef struct gw_order_plan {
  int nf; gw_order_field f[]; gw_bond_params bp; gw_voronoi_params vp; gw_solid_params sp;
  gw_layer_order_params lop; ...;
} gw_order_plan;
typedef struct gw_order_frame { ...; } gw_order_frame;
gw_bond_params gw_bond_params_default(void);
gw_status gw_bond_mode_parse(const char *text, gw_bond_params *par);
gw_solid_params gw_solid_params_default(void);
gw_status gw_order_plan_add(gw_order_plan *p, const char *list);
void gw_order_plan_finish(gw_order_plan *p, int classes);
gw_status gw_order_frame_compute(const gw_order_plan *p, const gw_frame *f, gw_order_frame *o);
double gw_order_field_value(const gw_order_field *fd, const gw_order_frame *o, size_t i);
void gw_order_frame_release(gw_order_frame *o);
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
