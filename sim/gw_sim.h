/* sim/gw_sim.h -- granwave simulator: loose packings, the Barker-Mehta shake cycle,
 * constant and annealed protocols, ensembles and checkpoints.
 *
 * The algorithm is a reconstruction of the seed's outline, written up in sim/README.md
 * ("The algorithm as built") and docs/CALIBRATION.md (stage b); every
 * choice that the seed leaves open is a named field of gw_sim_params with its default
 * documented beside it.  Units: sphere diameter 1, centres at z >= 0.5 above a hard
 * base, x and y periodic.  Functions return a gw_status and never exit.
 */
#ifndef GW_SIM_H
#define GW_SIM_H

#include <stddef.h>
#include <stdint.h>
#include <signal.h>
#include <stdio.h>

#include "gw_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- geometry */

#define GW_MAX_CONTACTS 24      /* contacts kept per sphere (hard spheres touch <= 12) */
#define GW_ADVANCE_MAX_STEPS 64 /* cap on primitive segments in one advance */
#define GW_OVERLAP_TOL 1e-10    /* a move may not bring centres closer than 1 - this */
#define GW_VERLET_CAP 48        /* neighbours kept per moving sphere between list rebuilds */

/* What ends a motion primitive by itself. */
enum { GW_END_NONE = 0, GW_END_EQUATOR = 1, GW_END_RELEASE = 2 };

/* Events that end one segment of an advance. */
enum { GW_EV_BUDGET = 0, GW_EV_CONTACT, GW_EV_BASE, GW_EV_EQUATOR, GW_EV_RELEASE };

/* Descent modes: free fall, rolling on one or two contacts, cannot descend, on the base. */
enum {
  GW_MODE_FALL = 0,
  GW_MODE_ROLL1 = 1,
  GW_MODE_ROLL2 = 2,
  GW_MODE_BLOCKED = 3,
  GW_MODE_BASE = 4
};

/* The path of a moving centre, parametrised by arc length s >= 0. */
typedef struct gw_path {
  int arc;       /* 0: straight line p0 + s dir; 1: circle c + r (cos e1 + sin e2)(s / r) */
  double p0[3];  /* start point */
  double dir[3]; /* line: unit direction */
  double c[3];   /* arc: centre of the circle */
  double e1[3];  /* arc: unit vector from c to p0 */
  double e2[3];  /* arc: unit tangent at p0, the direction of motion */
  double r;      /* arc: radius */
  double smax;   /* arc length at which the primitive ends by itself (INFINITY for a fall) */
  int end;       /* GW_END_* reason for smax */
} gw_path;

/* Result of gw_geom_advance. */
typedef struct gw_advance {
  double moved;        /* arc length travelled */
  int mode;            /* GW_MODE_* at the end (BLOCKED or BASE when it came to rest) */
  int stuck;           /* 1 if it stopped on a degenerate or zero-length loop */
  int nsteps;          /* primitive segments used */
  int overlap_rejects; /* segments refused because they would overlap (expected 0) */
} gw_advance;

/* Smallest phi in [0, pi] where K + P cos(phi) + Q sin(phi) enters <= 0 (INFINITY if none). */
double gw_geom_arc_entry(double K, double P, double Q);

/* Point of a path at arc length s. */
void gw_geom_path_at(const gw_path *path, double s, double out[3]);

/* Arc length at which the path first touches a unit-diameter sphere centred at q (INFINITY if never). */
double gw_geom_path_hit(const gw_path *path, const double q[3]);

/* Arc length at which the path's centre first reaches the base height 0.5. */
double gw_geom_path_base(const gw_path *path);

/* Free fall from p: straight down. */
void gw_geom_path_fall(const double p[3], gw_path *out);

/* Roll from p on the sphere at q, in the vertical plane, down to the equator; tie is the
 * horizontal angle used when p is exactly on top.  Returns -1 if p is not above q. */
int gw_geom_path_roll1(const double p[3], const double q[3], double tie, gw_path *out);

/* Roll from p on the spheres at qj and qk along the circle of constant distances, downhill,
 * until one contact force vanishes; *keep = 0 (qj) or 1 (qk) names the contact that stays. */
int gw_geom_path_roll2(const double p[3], const double qj[3], const double qk[3], double tie,
                       gw_path *out, int *keep);

/* Cone test: 1 if the vertical is a non-negative combination (each f_k >= -eps_f) of three
 * unit normals that are not coplanar; f (nullable) receives the combination. */
int gw_geom_cone(const double n1[3], const double n2[3], const double n3[3], double eps_f,
                 double f[3]);

/* First triple of the m unit normals nrm (m x 3, m <= GW_MAX_CONTACTS) passing the cone
 * test, using only normals with allowed[k] != 0 (allowed nullable) and n_z >= -eps_lat.
 * Returns 1 and tri, or 0. */
int gw_geom_stable_triple(const double *nrm, int m, const int *allowed, double eps_lat,
                          double eps_f, int tri[3]);

/* Steepest-descent mode at a point with m contact normals nrm (m x 3): the active set of the
 * non-negative projection of the vertical onto their cone.  Returns GW_MODE_FALL, ROLL1 (act[0]),
 * ROLL2 (act[0], act[1]) or BLOCKED; res gets the residual (minus the direction of motion). */
int gw_geom_descent(const double *nrm, int m, int act[2], double res[3]);

/* Move a sphere from p0 along its exact descent path by at most budget (arc length) among m fixed
 * neighbours q (m x 3, unwrapped images; all within 1 + budget of p0 must be given), touching
 * within 1 + eps_c counting as contact.  out gets the end point.  Returns 1 if stuck, else 0. */
int gw_geom_advance(const double p0[3], const double *q, int m, double budget, double eps_c,
                    double tie, double out[3], gw_advance *info);

/* -------------------------------------------------------------- parameters */

/* How stage (c) brings the bed down. */
typedef enum gw_recomp_mode {
  GW_RECOMP_COOPERATIVE = 0, /* rounds of step delta, lowest first, arches stabilised jointly */
  GW_RECOMP_SEQUENTIAL = 1   /* the control: each sphere falls to rest on stable ones alone */
} gw_recomp_mode;

/* How stage (b) chooses its sweeps and trial step. */
typedef enum gw_mc_rule {
  GW_MC_REACH = 0, /* step adapted to an acceptance target, sweeps until the reach is A (default) */
  GW_MC_FIXED = 1  /* the first wave's rule: n_sweeps sweeps of step A / sqrt(n_sweeps) */
} gw_mc_rule;

/* What stage (b) did in one shake. */
typedef struct gw_mc_stats {
  long tried, accepted; /* trial moves and acceptances */
  int sweeps;           /* sweeps run */
  double step;          /* trial step of the last sweep (half-width of the uniform cube) */
  double reach;         /* free-flight lateral r.m.s. path: sqrt(sum of accepted dx^2 + dy^2 / n) */
  double rms_xy, rms_z; /* r.m.s. displacement of a sphere over stage (b), lateral and vertical */
  double seconds;       /* wall time of stage (b) */
} gw_mc_stats;

/* Supports stored per sphere: a sphere index, the base, or none. */
enum { GW_SUP_BASE = -1, GW_SUP_NONE = -2 };

/* Read-only parameters of a simulation; gw_sim_params_default gives the documented defaults. */
typedef struct gw_sim_params {
  gw_box box;              /* lateral box: lx, ly periodic (default 10 x 10) */
  size_t n;                /* spheres to deposit (default 1300, the seed's N) */
  unsigned long long seed; /* seed of this realization's generator (default 1) */
  const char *rng_name;    /* GSL generator type (default "mt19937") */
  /* stage (b): Monte Carlo rearrangement in a field (sim/README.md, "Stage (b)") */
  gw_mc_rule mc_rule; /* how many sweeps and how large a step (GW_MC_REACH) */
  int n_sweeps;       /* GW_MC_FIXED: sweeps per shake (1); trial step s = A / sqrt(n_sweeps) */
  double mc_reach;    /* GW_MC_REACH: a sphere's free-flight lateral r.m.s. path per shake,
                               * in units of A: sweeps run until it is reached (0.4, calibrated
                               * against the seed's claims, docs/CALIBRATION.md) */
  double mc_accept;   /* GW_MC_REACH: acceptance the trial step adapts to, in (0, 1) (0.2;
                               * a cost knob: 0.2 and 0.5 give the same beds, 0.2 fewer trials) */
  int mc_max_sweeps;  /* GW_MC_REACH: cap on sweeps per shake (100) */
  double g_mc;        /* field: upward trial moves accepted with exp(-g_mc dz / A) (3) */
  /* stage (c): recompression */
  gw_recomp_mode recomp; /* cooperative (default) or sequential */
  double delta;          /* largest arc length a sphere moves in one round (0.02) */
  double eps_c;          /* centres within 1 + eps_c touch (1e-6; the first proposal was 1e-7,
                               * too tight for tight crystal layers, see sim/README.md) */
  double eps_lat;        /* contacts with n_z >= -eps_lat may support (0.1) */
  double eps_f;          /* cone test accepts force components >= -eps_f (1e-12) */
  int wedged;            /* a sphere with no such triple but jammed under others may rest on
                               * any contacts whose cone holds gravity (1; 0 freezes it) */
  long max_rounds;       /* cap on rounds of one recompression, frozen after (10000) */
  double seg_max;        /* sequential mode: longest single advance (0.5) */
  double skin;           /* Verlet skin of the cooperative rounds' neighbour lists (0.45; 0 off:
                               * a speed knob only, results identical bit for bit) */
  int lockstep;          /* with Verlet lists, repeat free falls of spheres whose whole
                               * neighbourhood falls in lockstep without searching, and keep
                               * the lists of spheres that only fell together (1; 0 off: a
                               * speed knob only, results identical bit for bit) */
  /* deposit */
  double gas_phi;         /* packing fraction of the random-addition gas (0.20; tuned so the
                               * central phi is 0.54-0.55; the first proposal was 0.10) */
  gw_recomp_mode deposit; /* cooperative deposit (default) or sequential deposition */
  int check;              /* check the invariants after every recompression (0) */
} gw_sim_params;

/* Diagnostics of one recompression. */
typedef struct gw_recomp_stats {
  long rounds;          /* rounds used */
  long frozen;          /* spheres frozen at the round cap or when no progress (expected 0) */
  long moves;           /* sphere advances performed */
  long overlap_rejects; /* advances refused because they would overlap (expected 0) */
  long stuck_moves;     /* advances that ended in a degenerate loop */
  long idle_moves;      /* advances of spheres that could not move (blocked, waiting) */
  long lockstep_moves;  /* advances that repeated a free fall in lockstep without search */
  long slept_moves;     /* of those, falls of sleeping spheres (not visited at all) */
} gw_recomp_stats;

/* Mutable state of one realization. */
typedef struct gw_sim_state {
  size_t n;              /* spheres */
  gw_box box;            /* the box (lx, ly used) */
  double *pos;           /* n x 3, sphere centres; x, y wrapped into [0, lx) x [0, ly) */
  long long *id;         /* n, sphere ids (kept from the input) */
  int *sup;              /* n x 3, supports: sphere index, GW_SUP_BASE or GW_SUP_NONE */
  unsigned char *mobile; /* n, 1 while a sphere moves in a recompression */
  unsigned char *in_s;   /* n, scratch: member of the candidate set of joint stabilisation */
  int *order;            /* n, scratch: the visiting order of a Monte Carlo sweep */
  int *ncont;            /* n, scratch: contacts found at the end of a round */
  int *cont;             /* n x GW_MAX_CONTACTS, scratch: those contacts (sphere indices) */
  long long *stamp;      /* n, scratch: round in which each sphere last moved */
  int *vl;               /* n x GW_VERLET_CAP, scratch: Verlet neighbour lists of moving spheres */
  int *nvl;              /* n, their lengths (-1: overflowed, search the cells) */
  unsigned char *rigid;  /* n, scratch: fell purely every round since its list was built */
  int *cand;             /* n, scratch: spheres that may pass the stability test this round */
  struct gw_sim_vgrid *vgrid; /* scratch: the cells the Verlet lists are swept from */
  unsigned char *fell;   /* n, scratch: 1 if its latest advance was a contact-free fall by delta */
  unsigned char *asleep; /* n, scratch: 1 while it falls in lockstep without being visited */
  int *vat;              /* n, scratch: the Verlet build its list is from */
  int vbuild;            /* Verlet builds so far */
  struct gw_sim_dgrid *dgrid; /* scratch: where sleeping spheres wait, and the stable heights */
  long long round;            /* rounds run so far, all recompressions together */
  double *qbuf;               /* qcap x 3, scratch: neighbour centres as unwrapped images */
  int *qidx;                  /* qcap, scratch: their indices */
  size_t qcap;                /* capacity of qbuf and qidx */
  gw_cells *cells;            /* cell list over pos */
  size_t filed;               /* spheres filed in the cells (all, except while depositing) */
  int cells_stale;            /* 1 if spheres moved without being re-filed (rebuilt before use) */
  double cell_h;              /* its cell size */
  gw_nblist nb;               /* scratch neighbour list */
  gw_rng *rng;                /* this realization's generator */
  long long shake;            /* shakes done */
  /* diagnostics of the last shake */
  gw_mc_stats mc;       /* stage (b) of the last shake */
  double rms_xy, rms_z; /* r.m.s. displacement of a sphere over the whole last shake */
  double *disp;         /* n x 3, scratch: unwrapped displacement of each sphere in stage (b) */
  double *pos0;         /* n x 3, scratch: positions at the start of the shake */
  gw_recomp_stats last; /* the last recompression */
} gw_sim_state;

/* Fill p with the documented defaults. */
void gw_sim_params_default(gw_sim_params *p);

/* Check parameters for sense (box sides >= 2.5, delta in (0, 0.2], tolerances, ...). */
gw_status gw_sim_params_check(const gw_sim_params *p);

/* Bytes a state of n spheres is estimated to take (about 1 KB a sphere; every grid of the
 * simulator is bounded by the spheres, not the box). */
double gw_sim_memory_estimate(size_t n);

/* GW_ERR_NOMEM, with the estimate in the message, if copies states of n spheres at once
 * need more memory than the machine has (sysconf _SC_PHYS_PAGES x _SC_PAGE_SIZE). */
gw_status gw_sim_memory_check(size_t n, long long copies);

/* Allocate a state of n spheres (positions zero) with its generator seeded from p->seed;
 * refused up front (gw_sim_memory_check) if the machine cannot hold it. */
gw_status gw_sim_state_alloc(const gw_sim_params *p, size_t n, gw_sim_state **out);

/* Free a state. NULL is allowed. */
void gw_sim_state_free(gw_sim_state *s);

/* Re-file every sphere in the cell list after positions changed wholesale. */
gw_status gw_sim_rebuild_cells(gw_sim_state *s);

/* Load a bed from a frame: checks no overlap (names the first pair and its distance) and no
 * sphere below the base; reads a "supports" column of ids if present. */
gw_status gw_sim_from_frame(const gw_sim_params *p, const gw_frame *f, gw_sim_state **out);

/* Write the state into a frame (positions, ids, and a supports:I:3 column of ids; -1 base). */
gw_status gw_sim_to_frame(const gw_sim_state *s, gw_frame *f);

/* ------------------------------------------------------------ measurements */

/* Mean centre height Z and the exact packing fraction between 0.2 Z and 1.8 Z. */
double gw_sim_central_phi(const gw_sim_state *s, double *Z);

/* Exact packing fraction of the slab [z0, z1] (spherical caps). */
double gw_sim_slab_phi(const gw_sim_state *s, double z0, double z1);

/* Number of spheres that support and are supported by some other sphere (arches). */
long gw_sim_count_arches(const gw_sim_state *s);

/* Mean number of contacts (centres within 1 + eps_c, the base counting as one). */
double gw_sim_mean_contacts(const gw_sim_params *p, gw_sim_state *s);

/* Invariants: no pair closer than 1 - tol, no centre below 0.5, every sphere resting on the
 * base or on a stored triple passing the cone test, n spheres.  GW_ERR_NUMERIC names the
 * first violation. */
gw_status gw_sim_check(const gw_sim_params *p, gw_sim_state *s, size_t n, double tol);

/* ------------------------------------------------------------ the algorithm */

/* Stage (c): bring every sphere not on the base to rest (cooperatively or sequentially). */
gw_status gw_sim_recompress(const gw_sim_params *p, gw_sim_state *s, gw_recomp_stats *st);

/* Initial packing of p->n spheres: random addition into a tall gas, then one cooperative
 * recompression; or sequential deposition one sphere at a time (p->deposit). */
gw_status gw_sim_deposit(const gw_sim_params *p, gw_sim_state **out);

/* Stage (a): z <- 0.5 + (1 + A)(z - 0.5). */
void gw_sim_dilate(gw_sim_state *s, double A);

/* Stage (b): Monte Carlo sweeps of trial moves in the field, as p->mc_rule says; s->mc gets
 * what they did. */
gw_status gw_sim_mc(const gw_sim_params *p, gw_sim_state *s, double A);

/* One shake cycle (a, b, c) at amplitude A. */
gw_status gw_sim_shake(const gw_sim_params *p, gw_sim_state *s, double A);

/* -------------------------------------------------------------- protocols */

#define GW_MAX_RAMP_ENDS 64 /* end points of an annealing schedule */
#define GW_MAX_AT 64        /* amplitudes at which frames are also written */
/* The most shakes one schedule may imply: 10^8 shakes of a 1300-sphere bed take about two
 * weeks of one core; a longer schedule is almost surely a typo (--step 1e-12). */
#define GW_MAX_SHAKES 100000000LL

/* An amplitude schedule: constant A for T shakes, or linear ramps through end points. */
typedef struct gw_schedule {
  int nends;                       /* 1: constant amplitude; >= 2: ramps between ends */
  double ends[GW_MAX_RAMP_ENDS];   /* the constant, or the ramp end points */
  double step;                     /* ramps: amplitude change per shake */
  long long total;                 /* shakes in the whole schedule */
  long long seg[GW_MAX_RAMP_ENDS]; /* ramps: shakes in ramp k (from ends[k] to ends[k+1]) */
} gw_schedule;

/* Constant amplitude A (finite, >= 0) for 0 <= shakes <= GW_MAX_SHAKES shakes. */
gw_status gw_schedule_constant(gw_schedule *s, double A, long long shakes);

/* Ramps through nends >= 2 amplitudes with change step per shake; each ramp must be a
 * whole, non-zero number of steps, and all ramps together at most GW_MAX_SHAKES shakes.  The
 * first shake of a ramp is one step from its start. */
gw_status gw_schedule_ramps(gw_schedule *s, const double *ends, int nends, double step);

/* Every amplitude of at (nat) lies on the ramps, within half a step of their range (the
 * frames `--at` asks for); GW_ERR_ARG names the first that does not. */
gw_status gw_schedule_check_at(const gw_schedule *s, const double *at, int nat);

/* Amplitude of shake t (1-based; t = 0 gives the start), its ramp index (-1 for constant),
 * branch ("irreversible" on a first ramp going up, else "reversible"; "" constant) and
 * direction ("up", "down"; "" constant). */
double gw_schedule_at(const gw_schedule *s, long long t, int *ramp, const char **branch,
                      const char **dir);

/* A protocol run of one realization: what to write and when. */
typedef struct gw_run {
  gw_schedule sched;           /* amplitudes */
  long long every;             /* a frame every k shakes and at shake 0 (0: none) */
  int nat;                     /* amplitudes at which a frame is also written, once per ramp */
  double at[GW_MAX_AT];        /* nat amplitudes */
  long long realization;       /* recorded in frames and the log */
  unsigned long long seed;     /* this realization's seed, recorded */
  FILE *traj;                  /* frames go here (nullable) */
  FILE *log;                   /* per-shake CSV rows go here (nullable) */
  int log_header;              /* write the CSV header before the first row */
  const char *checkpoint;      /* checkpoint path (NULL: none) */
  long long checkpoint_every;  /* shakes between checkpoints (0: only when stopped) */
  volatile sig_atomic_t *stop; /* set asynchronously (a signal): checkpoint, return GW_END */
  gw_progress *progress;       /* nullable */
} gw_run;

/* The CSV header of the per-shake log (with its newline). */
const char *gw_sim_log_header(void);

/* Run the schedule from shake s->shake to its end, writing frames, log rows and checkpoints.
 * Returns GW_END if stopped through r->stop after writing a checkpoint. */
gw_status gw_sim_run(const gw_sim_params *p, gw_sim_state *s, gw_run *r);

/* Write a frame of the state with the run's metadata for shake t. */
gw_status gw_sim_write_frame(const gw_sim_state *s, const gw_run *r, long long t, FILE *fp);

/* ------------------------------------------------------------ checkpoints */

/* A fingerprint of everything that determines a run's trajectory (parameters, schedule,
 * outputs' timing, seed, sphere count). */
uint64_t gw_sim_fingerprint(const gw_sim_params *p, const gw_run *r, size_t n);

/* Write a checkpoint atomically: exact state, generator state, and the byte lengths of the
 * trajectory and log written so far. */
gw_status gw_sim_checkpoint_save(const char *path, const gw_sim_params *p, const gw_sim_state *s,
                                 const gw_run *r, long traj_bytes, long log_bytes);

/* Restore a checkpoint into s (which must hold the same number of spheres); GW_ERR_ARG if it
 * belongs to a different run, GW_ERR_FORMAT if it is cut short, edited (its checksum line) or
 * not a checkpoint of this format. */
gw_status gw_sim_checkpoint_load(const char *path, const gw_sim_params *p, gw_sim_state *s,
                                 const gw_run *r, long *traj_bytes, long *log_bytes);

/* ------------------------------------------------------ runs of a job (run.c) */

/* What runs the realizations of a deposit, shake or anneal: `granwave sim` and the Python
 * module fill one in and call the functions below, so they write the same bytes. */
typedef struct gw_sim_job {
  gw_sim_params p;             /* parameters; seed (and box, from the bed) set per realization */
  unsigned long long master;   /* realization r runs on gw_rng_derive_seed(master, r) */
  gw_run run;                  /* template: schedule, every, at, checkpoint_every, stop */
  const gw_frame *const *beds; /* shake, anneal: input beds, one or one per realization */
  long nbeds;
} gw_sim_job;

/* The deposit mode's name in a bed's header: "cooperative" or "sequential". */
const char *gw_sim_deposit_mode_name(const gw_sim_params *p);

/* Write a deposited bed as a frame: shake 0, realization r, p->seed, deposit=MODE and
 * phi_central (6 decimals) in its header. */
gw_status gw_sim_write_bed(const gw_sim_state *s, const gw_sim_params *p, long long r, FILE *fp);

/* Deposit realization r of j and write its bed to traj; p gets its parameters, and *out
 * (nullable: freed) the state, for a report. */
gw_status gw_sim_run_deposit(const gw_sim_job *j, long long r, FILE *traj, gw_sim_params *p,
                             gw_sim_state **out);

/* gw_sim_run_deposit as a gw_realization_fn (job: the gw_sim_job; log unused); refused as
 * "interrupted" once j->run.stop is set. */
gw_status gw_sim_run_deposit_task(long long r, FILE *traj, FILE *log, void *job);

/* The state of realization r of j at the start of its run (from its input bed), with its
 * parameters p and run (the template with realization and seed). */
gw_status gw_sim_run_start(const gw_sim_job *j, long long r, gw_sim_params *p, gw_sim_state **s,
                           gw_run *run);

/* A gw_realization_fn (job: the gw_sim_job): realization r from the start, its frames to traj
 * and its log rows (no header) to log; "interrupted" (GW_ERR_IO) if stopped. */
gw_status gw_sim_run_task(long long r, FILE *traj, FILE *log, void *job);

/* One realization running into part files. */
typedef struct gw_sim_parts {
  gw_sim_params p;
  gw_sim_state *s;
  gw_run run;
  gw_afile traj, log; /* the part files (log.fp NULL: none) */
} gw_sim_parts;

/* Set up realization r of j to write into the part files of tpath and lpath (NULL: no log)
 * and to checkpoint to ckpt (NULL: never; else the parts are kept on failure); with resume,
 * from that checkpoint, the parts cut back to the lengths it recorded.  The caller runs
 * pr->run, closes the parts and frees pr->s. */
gw_status gw_sim_parts_open(const gw_sim_job *j, long long r, const char *tpath, const char *lpath,
                            const char *resume, const char *ckpt, gw_sim_parts *pr);

/* Realization r of j into out and log (NULL: none, else with its header) through part files
 * renamed when done, checkpointing to ckpt (NULL: never) and resumed from resume (NULL: from
 * the start); prog (nullable) is updated every shake.  GW_END if stopped through j->run.stop
 * (the checkpoint and parts kept when ckpt is set, else nothing left); *shake gets the shakes
 * done. */
gw_status gw_sim_run_single(const gw_sim_job *j, long long r, const char *out, const char *log,
                            const char *resume, const char *ckpt, gw_progress *prog,
                            long long *shake);

/* -------------------------------------------------------------- ensembles */

/* Run realization r writing its frames to traj and its log rows to log (nullable). */
typedef gw_status (*gw_realization_fn)(long long r, FILE *traj, FILE *log, void *ctx);

/* Realizations r0 .. r0 + count - 1 on nthreads threads, each into its own temporary streams,
 * appended to traj and log (nullable) in realization order: the bytes do not depend on the
 * number of threads.  The first failure is reported with its realization. */
gw_status gw_sim_ensemble(long long r0, long long count, int nthreads, gw_realization_fn fn,
                          void *ctx, FILE *traj, FILE *log);

/* Number of online processors (at least 1). */
int gw_sim_default_threads(void);

#ifdef __cplusplus
}
#endif

#endif /* GW_SIM_H */
