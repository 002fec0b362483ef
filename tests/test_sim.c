/* tests/test_sim.c -- the simulator: invariants after deposits and shakes, packing fractions
 * of the two deposition modes, A = 0 leaves a bed unchanged, determinism, checkpoint
 * identity, ensembles, extremes and bad input. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "gw_sim.h"

#define PI 3.14159265358979323846

static gw_sim_params small_params(size_t n, double lx, double ly, unsigned long long seed)
{
  gw_sim_params p;
  gw_sim_params_default(&p);
  p.n = n;
  p.box.lx = lx;
  p.box.ly = ly;
  p.seed = seed;
  p.check = 1; /* every recompression below is followed by the invariant check */
  return p;
}

static gw_sim_state *deposit_ok(const gw_sim_params *p)
{
  gw_sim_state *s = NULL;
  gw_status st = gw_sim_deposit(p, &s);
  if (st != GW_OK) {
    fprintf(stderr, "deposit: %s\n", gw_error_message());
  }
  assert_int_equal(st, GW_OK);
  return s;
}

static void shake_ok(const gw_sim_params *p, gw_sim_state *s, double A, int times)
{
  for (int k = 0; k < times; k++) {
    gw_status st = gw_sim_shake(p, s, A);
    if (st != GW_OK) {
      fprintf(stderr, "shake at A = %g: %s\n", A, gw_error_message());
    }
    assert_int_equal(st, GW_OK);
    assert_int_equal(s->last.frozen, 0);
    assert_int_equal(s->last.overlap_rejects, 0);
  }
}

/* ------------------------------------------------------------ invariants */

static void test_invariants_deposit_and_shakes(void **st)
{
  (void)st;
  gw_sim_params p = small_params(300, 6, 6, 11);
  gw_sim_state *s = deposit_ok(&p);
  assert_int_equal(s->last.frozen, 0);
  assert_int_equal(gw_sim_check(&p, s, 300, 1e-9), GW_OK);
  shake_ok(&p, s, 0.05, 5);
  shake_ok(&p, s, 0.5, 3);
  assert_int_equal(gw_sim_check(&p, s, 300, 1e-9), GW_OK);
  assert_int_equal(s->shake, 8);
  /* the sequential control holds them too */
  p.recomp = GW_RECOMP_SEQUENTIAL;
  shake_ok(&p, s, 0.3, 3);
  assert_int_equal(gw_sim_check(&p, s, 300, 1e-9), GW_OK);
  assert_int_equal(gw_sim_count_arches(s), 0); /* nothing lands on a moving sphere */
  gw_sim_state_free(s);
}

static void test_zero_amplitude_is_identity(void **st)
{
  (void)st;
  gw_sim_params p = small_params(300, 6, 6, 5);
  gw_sim_state *s = deposit_ok(&p);
  double *before = malloc(3 * s->n * sizeof *before);
  memcpy(before, s->pos, 3 * s->n * sizeof *before);
  shake_ok(&p, s, 0.0, 3);
  double worst = 0;
  for (size_t i = 0; i < 3 * s->n; i++) {
    worst = fmax(worst, fabs(s->pos[i] - before[i]));
  }
  assert_true(worst <= 1e-12);
  free(before);
  gw_sim_state_free(s);
}

/* Shake a copy of bed f twice at A = 0.3 with parameters q. */
static gw_sim_state *shaken_copy(const gw_sim_params *q, const gw_frame *f)
{
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_from_frame(q, f, &s), GW_OK); /* same bed, same generator state */
  shake_ok(q, s, 0.3, 2);
  return s;
}

/* The neighbour lists, their skin, how they are built and the lockstep shortcuts (with the
 * spheres that sleep through their lockstep) are speed devices only: neighbours are always
 * visited in index order, so every setting gives the same bed bit for bit.  The skins move
 * the list rebuilds to other rounds, where other builders run (the cell sweep while many
 * spheres move, per-sphere queries after); lockstep off visits every sphere every round. */
static void verlet_lists_change_nothing(size_t n, double l, unsigned long long seed)
{
  gw_sim_params p = small_params(n, l, l, seed);
  gw_sim_state *bed = deposit_ok(&p);
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_sim_to_frame(bed, f), GW_OK);
  gw_sim_state_free(bed);
  gw_sim_state *a = shaken_copy(&p, f);
  assert_true(a->last.slept_moves > 0); /* the comparison below covers sleeping spheres */
  assert_true(a->last.slept_moves < a->last.lockstep_moves);
  double skins[] = {0, 0.1, 0.3, 0.9};
  for (int k = 0; k < 5; k++) {
    gw_sim_params q = p;
    if (k < 4) {
      q.skin = skins[k];
    } else {
      q.lockstep = 0;
    }
    gw_sim_state *b = shaken_copy(&q, f);
    assert_memory_equal(a->pos, b->pos, 3 * a->n * sizeof(double));
    assert_memory_equal(a->sup, b->sup, 3 * a->n * sizeof(int));
    gw_sim_state_free(b);
  }
  gw_frame_free(f);
  gw_sim_state_free(a);
}

static void test_verlet_lists_change_nothing(void **st)
{
  (void)st;
  verlet_lists_change_nothing(300, 6, 13);            /* the sweep runs up to skin 0.45 */
  verlet_lists_change_nothing(120, 4, 17);            /* too narrow for the sweep: queries only */
  verlet_lists_change_nothing(140, 3 * 1.470002, 23); /* three times the default list radius */
  verlet_lists_change_nothing(900, 9, 19);
}

/* ------------------------------------------------------------ packing fractions */

static void test_sequential_deposit(void **st)
{
  (void)st;
  /* the control: no sphere rests on a moving one, so no mutual supports; phi near 0.58 */
  gw_sim_params p = small_params(1000, 10, 10, 3);
  p.deposit = GW_RECOMP_SEQUENTIAL;
  gw_sim_state *s = deposit_ok(&p);
  double Z, phi = gw_sim_central_phi(s, &Z);
  assert_int_equal(gw_sim_count_arches(s), 0);
  assert_int_equal(s->last.frozen, 0);
  assert_true(fabs(phi - 0.58) <= 0.02);
  gw_sim_state_free(s);
}

static void test_cooperative_deposit(void **st)
{
  (void)st;
  /* the default deposit is looser than the control, through arches */
  for (unsigned long long seed = 1; seed <= 2; seed++) {
    gw_sim_params p = small_params(1300, 10, 10, seed);
    gw_sim_state *s = deposit_ok(&p);
    double Z, phi = gw_sim_central_phi(s, &Z);
    assert_true(phi >= 0.53 && phi <= 0.56);
    assert_true(gw_sim_count_arches(s) > 300);
    gw_sim_state_free(s);
  }
}

/* ------------------------------------------------------------ determinism, checkpoints */

/* The bytes of a stream. */
static char *slurp(FILE *fp, long *len)
{
  fflush(fp);
  *len = ftell(fp);
  char *b = malloc((size_t)*len + 1);
  rewind(fp);
  assert_int_equal(fread(b, 1, (size_t)*len, fp), (size_t)*len);
  return b;
}

/* Frames of a short constant-A run from a fresh deposit with this seed. */
static char *run_bytes(unsigned long long seed, long *len)
{
  gw_sim_params p = small_params(200, 5, 5, seed);
  gw_sim_state *s = deposit_ok(&p);
  gw_run r;
  memset(&r, 0, sizeof r);
  gw_schedule_constant(&r.sched, 0.2, 6);
  r.every = 2;
  r.seed = seed;
  r.traj = tmpfile();
  assert_int_equal(gw_sim_run(&p, s, &r), GW_OK);
  char *b = slurp(r.traj, len);
  fclose(r.traj);
  gw_sim_state_free(s);
  return b;
}

static void test_determinism(void **st)
{
  (void)st;
  long la, lb, lc;
  char *a = run_bytes(21, &la), *b = run_bytes(21, &lb), *c = run_bytes(22, &lc);
  assert_true(la > 1000);
  assert_true(la == lb && memcmp(a, b, (size_t)la) == 0);
  assert_false(la == lc && memcmp(a, c, (size_t)la) == 0);
  free(a);
  free(b);
  free(c);
}

static void test_checkpoint_identity(void **st)
{
  (void)st;
  char ck[512];
  const char *tmpdir = getenv("TMPDIR");
  snprintf(ck, sizeof ck, "%s/gw_test_ckpt_XXXXXX", tmpdir && *tmpdir ? tmpdir : "/tmp");
  int fd = mkstemp(ck);
  assert_true(fd >= 0);
  close(fd);
  gw_sim_params p = small_params(200, 5, 5, 9);
  gw_sim_state *base = deposit_ok(&p);
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_sim_to_frame(base, f), GW_OK);
  gw_schedule sched;
  double ends[3] = {0.1, 0.3, 0.2};
  assert_int_equal(gw_schedule_ramps(&sched, ends, 3, 0.05), GW_OK);
  /* uninterrupted */
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_OK);
  gw_run r;
  memset(&r, 0, sizeof r);
  r.sched = sched;
  r.every = 1;
  r.traj = tmpfile();
  r.log = NULL;
  assert_int_equal(gw_sim_run(&p, s, &r), GW_OK);
  long la;
  char *a = slurp(r.traj, &la);
  fclose(r.traj);
  gw_sim_state_free(s);
  /* stopped after the first shake (as by a signal), then resumed in a fresh state */
  volatile sig_atomic_t stop = 1;
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_OK);
  r.traj = tmpfile();
  r.checkpoint = ck;
  r.stop = &stop;
  assert_int_equal(gw_sim_run(&p, s, &r), GW_END);
  assert_int_equal(s->shake, 1);
  gw_sim_state_free(s);
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_OK);
  long tb, lb;
  assert_int_equal(gw_sim_checkpoint_load(ck, &p, s, &r, &tb, &lb), GW_OK);
  assert_int_equal(s->shake, 1);
  stop = 0;
  assert_int_equal(fseek(r.traj, tb, SEEK_SET), 0);
  assert_int_equal(gw_sim_run(&p, s, &r), GW_OK);
  long lr;
  char *b = slurp(r.traj, &lr);
  assert_true(la == lr && memcmp(a, b, (size_t)la) == 0);
  fclose(r.traj);
  /* a checkpoint of another run is refused */
  gw_run other = r;
  other.every = 3;
  assert_int_equal(gw_sim_checkpoint_load(ck, &p, s, &other, &tb, &lb), GW_ERR_ARG);
  gw_sim_params q = p;
  q.delta = 0.03;
  assert_int_equal(gw_sim_checkpoint_load(ck, &q, s, &r, &tb, &lb), GW_ERR_ARG);
  free(a);
  free(b);
  gw_sim_state_free(s);
  gw_sim_state_free(base);
  gw_frame_free(f);
  remove(ck);
}

/* realization r of an ensemble, written through gw_sim_ensemble */
typedef struct ens_ctx {
  gw_frame *bed;
} ens_ctx;

static gw_status ens_one(long long r, FILE *traj, FILE *log, void *ctx)
{
  (void)log;
  ens_ctx *c = ctx;
  gw_sim_params p = small_params(0, 5, 5, gw_rng_derive_seed(77, (unsigned long long)r));
  gw_sim_state *s = NULL;
  gw_status st = gw_sim_from_frame(&p, c->bed, &s);
  gw_run run;
  memset(&run, 0, sizeof run);
  gw_schedule_constant(&run.sched, 0.3, 3);
  run.every = 1;
  run.realization = r;
  run.seed = p.seed;
  run.traj = traj;
  if (st == GW_OK) {
    st = gw_sim_run(&p, s, &run);
  }
  gw_sim_state_free(s);
  return st;
}

static void test_ensemble_matches_single(void **st)
{
  (void)st;
  gw_sim_params p = small_params(150, 5, 5, 4);
  gw_sim_state *bed = deposit_ok(&p);
  ens_ctx c = {gw_frame_alloc()};
  assert_int_equal(gw_sim_to_frame(bed, c.bed), GW_OK);
  FILE *all = tmpfile(), *one = tmpfile();
  assert_int_equal(gw_sim_ensemble(0, 3, 2, ens_one, &c, all, NULL), GW_OK);
  assert_int_equal(gw_sim_ensemble(2, 1, 1, ens_one, &c, one, NULL), GW_OK);
  long la, lo;
  char *a = slurp(all, &la), *o = slurp(one, &lo);
  /* realization 2 alone is the last third of the ensemble file, byte for byte */
  assert_true(lo > 0 && la > lo);
  assert_memory_equal(a + la - lo, o, (size_t)lo);
  /* and the ensemble's bytes do not depend on the thread count */
  FILE *serial = tmpfile();
  assert_int_equal(gw_sim_ensemble(0, 3, 1, ens_one, &c, serial, NULL), GW_OK);
  long ls;
  char *b = slurp(serial, &ls);
  assert_true(ls == la && memcmp(a, b, (size_t)la) == 0);
  free(a);
  free(o);
  free(b);
  fclose(all);
  fclose(one);
  fclose(serial);
  gw_frame_free(c.bed);
  gw_sim_state_free(bed);
}

/* ------------------------------------------------------------ extremes */

static void test_one_and_two_spheres(void **st)
{
  (void)st;
  gw_sim_params p = small_params(1, 4, 4, 1);
  gw_sim_state *s = deposit_ok(&p);
  assert_true(s->pos[2] == 0.5);
  shake_ok(&p, s, 2.0, 3);
  assert_true(s->pos[2] == 0.5);
  gw_sim_state_free(s);
  p = small_params(2, 4, 4, 2);
  s = deposit_ok(&p);
  shake_ok(&p, s, 0.5, 5);
  shake_ok(&p, s, 1e-4, 5);
  assert_true(s->pos[2] == 0.5 && s->pos[5] == 0.5); /* two spheres in a 4x4 box both lie flat */
  gw_sim_state_free(s);
}

static void test_extreme_amplitudes(void **st)
{
  (void)st;
  gw_sim_params p = small_params(200, 5, 5, 8);
  gw_sim_state *s = deposit_ok(&p);
  shake_ok(&p, s, 1e-4, 3);
  shake_ok(&p, s, 2.0, 2);
  assert_int_equal(gw_sim_check(&p, s, 200, 1e-9), GW_OK);
  gw_sim_state_free(s);
}

/* A perfect fcc stack of close-packed layers (ABC) in the 10 x 5 sqrt(3) box. */
static gw_frame *fcc_stack(int layers)
{
  gw_frame *f = gw_frame_alloc();
  double h = sqrt(2.0 / 3.0), ly = 5 * sqrt(3.0);
  assert_int_equal(gw_frame_resize(f, (size_t)(100 * layers)), GW_OK);
  f->box.lx = 10;
  f->box.ly = ly;
  f->box.lz = 20;
  size_t k = 0;
  for (int l = 0; l < layers; l++) {
    double ox = 0.5 * (l % 3), oy = (sqrt(3.0) / 6) * (l % 3);
    for (int row = 0; row < 10; row++) {
      for (int c = 0; c < 10; c++) {
        f->pos[3 * k] = fmod(c + 0.5 * (row % 2) + ox, 10.0);
        f->pos[3 * k + 1] = fmod(row * sqrt(3.0) / 2 + oy, ly);
        f->pos[3 * k + 2] = 0.5 + l * h;
        f->id[k] = (long long)k;
        k++;
      }
    }
  }
  return f;
}

static void test_fcc_stack_small_amplitude(void **st)
{
  (void)st;
  gw_sim_params p = small_params(0, 10, 5 * sqrt(3.0), 6);
  gw_frame *f = fcc_stack(4);
  gw_sim_state *s = NULL;
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_OK);
  /* A = 0 first: the crystal is a rest state, and stays exactly where it is */
  shake_ok(&p, s, 0, 1);
  for (size_t i = 0; i < 3 * s->n; i++) {
    assert_true(fabs(s->pos[i] - f->pos[i]) <= 1e-12);
  }
  shake_ok(&p, s, 0.01, 5);
  /* at A = 0.01 the spheres rattle in their cages and settle back: still a crystal */
  double worst = 0;
  for (size_t i = 0; i < s->n; i++) {
    double d[3];
    worst = fmax(worst, sqrt(gw_box_delta(&s->box, f->pos + 3 * i, s->pos + 3 * i, d)));
  }
  assert_true(worst < 0.2);
  assert_true(gw_sim_slab_phi(s, 0.5, 0.5 + 2 * sqrt(2.0 / 3.0)) > 0.7);
  gw_sim_state_free(s);
  gw_frame_free(f);
}

/* ------------------------------------------------------------ bad input */

static void test_bad_input(void **st)
{
  (void)st;
  gw_sim_params p = small_params(0, 5, 5, 1);
  gw_sim_state *s = NULL;
  gw_frame *f = gw_frame_alloc();
  assert_int_equal(gw_frame_resize(f, 3), GW_OK);
  f->box.lx = f->box.ly = 5;
  double pos[9] = {1, 1, 0.5, 2, 1, 0.5, 2.6, 1.2, 0.7};
  memcpy(f->pos, pos, sizeof pos);
  /* spheres 1 and 2 overlap: named with their distance; a bad bed is bad data, not usage */
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_ERR_FORMAT);
  assert_non_null(strstr(gw_error_message(), "spheres 1 and 2 overlap"));
  assert_null(s);
  f->pos[6] = 3.2;
  f->pos[8] = 0.3; /* below the base */
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_ERR_FORMAT);
  assert_non_null(strstr(gw_error_message(), "below the base"));
  f->pos[8] = 0.5;
  f->box.lx = 0.8; /* narrower than one diameter */
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_ERR_ARG);
  gw_frame_resize(f, 0);
  f->box.lx = 5;
  assert_int_equal(gw_sim_from_frame(&p, f, &s), GW_ERR_FORMAT);
  /* N = 0 and a nonsensical step for a deposit */
  p.n = 0;
  assert_int_equal(gw_sim_deposit(&p, &s), GW_ERR_ARG);
  p.n = 10;
  p.delta = -1;
  assert_int_equal(gw_sim_deposit(&p, &s), GW_ERR_ARG);
  /* schedules that do not make sense */
  gw_schedule sc;
  double bad1[2] = {0.05, 1.0}, bad2[2] = {0.3, 0.3}, bad3[2] = {-0.1, 0.5};
  assert_int_equal(gw_schedule_ramps(&sc, bad1, 2, 0.3), GW_ERR_ARG);
  assert_int_equal(gw_schedule_ramps(&sc, bad2, 2, 0.1), GW_ERR_ARG);
  assert_int_equal(gw_schedule_ramps(&sc, bad3, 2, 0.1), GW_ERR_ARG);
  assert_int_equal(gw_schedule_ramps(&sc, bad1, 1, 0.1), GW_ERR_ARG);
  assert_int_equal(gw_schedule_constant(&sc, -0.1, 5), GW_ERR_ARG);
  assert_int_equal(gw_schedule_constant(&sc, NAN, 5), GW_ERR_ARG);
  gw_frame_free(f);
}

static void test_schedule(void **st)
{
  (void)st;
  /* the seed's annealed run: 0.05 -> 1 -> 0.05 -> 1 by 0.002 is 1425 shakes */
  gw_schedule sc;
  double ends[4] = {0.05, 1.0, 0.05, 1.0};
  assert_int_equal(gw_schedule_ramps(&sc, ends, 4, 0.002), GW_OK);
  assert_int_equal(sc.total, 1425);
  int ramp;
  const char *branch, *dir;
  assert_true(gw_schedule_at(&sc, 1, &ramp, &branch, &dir) == 0.052);
  assert_string_equal(branch, "irreversible");
  assert_true(gw_schedule_at(&sc, 475, &ramp, &branch, &dir) == 1.0);
  assert_string_equal(dir, "up");
  assert_true(gw_schedule_at(&sc, 476, &ramp, &branch, &dir) == 0.998);
  assert_string_equal(branch, "reversible");
  assert_string_equal(dir, "down");
  assert_true(gw_schedule_at(&sc, 950, &ramp, &branch, &dir) == 0.05);
  assert_true(gw_schedule_at(&sc, 951, &ramp, &branch, &dir) == 0.052);
  assert_string_equal(dir, "up");
  assert_string_equal(branch, "reversible");
  assert_true(gw_schedule_at(&sc, 1425, &ramp, &branch, &dir) == 1.0);
}

/* ------------------------------------------------------------ physics */

static void test_compaction_at_low_amplitude(void **st)
{
  (void)st;
  /* at A = 0.05 the central phi rises over the first shakes, beyond its standard error over
   * realizations */
  const int R = 4, T = 60;
  double rise[4], mean = 0, var = 0;
  for (int r = 0; r < R; r++) {
    gw_sim_params p = small_params(400, 6, 6, gw_rng_derive_seed(123, (unsigned long long)r));
    p.check = 0;
    gw_sim_state *s = deposit_ok(&p);
    double Z, phi0 = gw_sim_central_phi(s, &Z);
    shake_ok(&p, s, 0.05, T);
    rise[r] = gw_sim_central_phi(s, &Z) - phi0;
    mean += rise[r] / R;
    gw_sim_state_free(s);
  }
  for (int r = 0; r < R; r++) {
    var += (rise[r] - mean) * (rise[r] - mean) / (R - 1);
  }
  double se = sqrt(var / R);
  fprintf(stderr, "phi rise after %d shakes at A = 0.05: %.4f +- %.4f\n", T, mean, se);
  assert_true(mean > 0.005);
  assert_true(mean > 3 * se);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_invariants_deposit_and_shakes),
      cmocka_unit_test(test_zero_amplitude_is_identity),
      cmocka_unit_test(test_verlet_lists_change_nothing),
      cmocka_unit_test(test_sequential_deposit),
      cmocka_unit_test(test_cooperative_deposit),
      cmocka_unit_test(test_determinism),
      cmocka_unit_test(test_checkpoint_identity),
      cmocka_unit_test(test_ensemble_matches_single),
      cmocka_unit_test(test_one_and_two_spheres),
      cmocka_unit_test(test_extreme_amplitudes),
      cmocka_unit_test(test_fcc_stack_small_amplitude),
      cmocka_unit_test(test_bad_input),
      cmocka_unit_test(test_schedule),
      cmocka_unit_test(test_compaction_at_low_amplitude),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
