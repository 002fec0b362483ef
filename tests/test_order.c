/* tests/test_order.c -- bond-orientational order (order/gw_order.h): the reference table of
 * docs/ORDER.md ('Reference shells'), rotation invariance, the cubic-symmetry magnitudes of
 * w4 and w6, whole lattices through every neighbour mode, the Minkowski q'6 under noise,
 * Lechner-Dellago averages, solid bonds, classes, layers and the crystalline front. */
#include "gw_test.h"

#include <math.h>

#include <gsl/gsl_rng.h>
#include <gsl/gsl_sf_coupling.h>
#include <gsl/gsl_sf_legendre.h>

#include "gw_lattices.h"
#include "gw_order.h"

#define NL 11 /* l = 2..12 */

/* A one-sphere bond set from m directions (not necessarily unit) with weights (nullable). */
static gw_bonds *shell(size_t m, const double (*d)[3], const double *w)
{
  gw_bonds *b = calloc(1, sizeof *b);
  b->n = 1;
  b->start = calloc(2, sizeof *b->start);
  b->start[1] = m;
  b->nb = calloc(m, sizeof *b->nb);
  b->dir = malloc(3 * m * sizeof *b->dir);
  b->w = malloc(m * sizeof *b->w);
  for (size_t k = 0; k < m; k++) {
    double len = sqrt(d[k][0] * d[k][0] + d[k][1] * d[k][1] + d[k][2] * d[k][2]);
    for (int c = 0; c < 3; c++)
      b->dir[3 * k + c] = d[k][c] / len;
    b->w[k] = w ? w[k] : 1.0;
  }
  return b;
}

/* q_l (l = 2..12) and w_l of the single sphere of b into q[l], w[l]. */
static void shell_order(const gw_bonds *b, double q[GW_LMAX + 1], double w[GW_LMAX + 1])
{
  int ls[NL];
  gw_qlm *qlm[NL];
  for (int k = 0; k < NL; k++)
    ls[k] = GW_LMIN + k;
  assert_int_equal(gw_qlm_compute(b, NL, ls, qlm), GW_OK);
  for (int k = 0; k < NL; k++) {
    q[ls[k]] = gw_qlm_ql(qlm[k], 0);
    w[ls[k]] = gw_qlm_wl(qlm[k], 0);
    gw_qlm_free(qlm[k]);
  }
}

/* the ideal shells of docs/ORDER.md, 'Reference shells' */
static size_t fcc_shell(double (*d)[3])
{
  size_t m = 0;
  for (int a = 0; a < 3; a++)
    for (int s = -1; s <= 1; s += 2)
      for (int t = -1; t <= 1; t += 2) {
        d[m][a] = 0.0;
        d[m][(a + 1) % 3] = s;
        d[m][(a + 2) % 3] = t;
        m++;
      }
  return m;
}

static size_t hcp_shell(double (*d)[3])
{
  size_t m = 0;
  const double pi = 3.14159265358979323846, r = 1.0 / sqrt(3.0), h = sqrt(2.0 / 3.0);
  for (int k = 0; k < 6; k++, m++) {
    d[m][0] = cos(k * pi / 3.0);
    d[m][1] = sin(k * pi / 3.0);
    d[m][2] = 0.0;
  }
  // the same three sites above and below: the mirror plane that makes it hcp, not fcc
  for (int s = -1; s <= 1; s += 2)
    for (int k = 0; k < 3; k++, m++) {
      d[m][0] = r * cos(pi / 6.0 + k * 2.0 * pi / 3.0);
      d[m][1] = r * sin(pi / 6.0 + k * 2.0 * pi / 3.0);
      d[m][2] = s * h;
    }
  return m;
}

static size_t bcc8_shell(double (*d)[3])
{
  size_t m = 0;
  for (int a = -1; a <= 1; a += 2)
    for (int b = -1; b <= 1; b += 2)
      for (int c = -1; c <= 1; c += 2, m++) {
        d[m][0] = a;
        d[m][1] = b;
        d[m][2] = c;
      }
  return m;
}

static size_t sc_shell(double (*d)[3])
{
  for (int k = 0; k < 6; k++) {
    d[k][0] = d[k][1] = d[k][2] = 0.0;
    d[k][k / 2] = k % 2 ? -1.0 : 1.0;
  }
  return 6;
}

static size_t ico_shell(double (*d)[3])
{
  const double g = (1.0 + sqrt(5.0)) / 2.0;
  size_t m = 0;
  for (int a = 0; a < 3; a++)
    for (int s = -1; s <= 1; s += 2)
      for (int t = -1; t <= 1; t += 2, m++) {
        d[m][a] = 0.0;
        d[m][(a + 1) % 3] = s;
        d[m][(a + 2) % 3] = t * g;
      }
  return m;
}

/* compare q4..q12, w4, w6 of a shell with a table row (NaN: not compared) */
static void check_row(const char *name, size_t m, const double (*d)[3], const double *wt,
                      const double ref[7])
{
  gw_bonds *b = shell(m, d, wt);
  double q[GW_LMAX + 1], w[GW_LMAX + 1];
  shell_order(b, q, w);
  double got[7] = {q[4], q[6], q[8], q[10], q[12], w[4], w[6]};
  for (int k = 0; k < 7; k++)
    if (!isnan(ref[k]) && !(fabs(got[k] - ref[k]) <= 6e-6))
      fail_msg("%s: column %d is %.7f, table %.5f", name, k, got[k], ref[k]);
  gw_bonds_free(b);
}

/* The reference table (q4, q6, q8, q10, q12, w4, w6), to five digits: docs/ORDER.md,
 * 'Reference shells', recomputed there by two independent methods; q4, q6, w4 and w6 of fcc,
 * hcp and 14-neighbour bcc are also Table I of Steinhardt, Nelson and Ronchetti, Phys. Rev. B
 * 28, 784 (1983). */
static void test_reference_table(void **state)
{
  (void)state;
  double d[14][3], w[14];
  size_t m = fcc_shell(d);
  check_row("fcc", m, (const double(*)[3])d, NULL,
            (double[]){0.19094, 0.57452, 0.40391, 0.01286, 0.60008, -0.15932, -0.01316});
  m = hcp_shell(d);
  check_row("hcp", m, (const double(*)[3])d, NULL,
            (double[]){0.09722, 0.48476, 0.31699, 0.01017, 0.56498, 0.13410, -0.01244});
  m = bcc8_shell(d);
  check_row("bcc8", m, (const double(*)[3])d, NULL,
            (double[]){0.50918, 0.62854, 0.21276, 0.65015, 0.41534, -0.15932, 0.01316});
  m = bcc8_shell(d);
  m += sc_shell(d + m);
  check_row("bcc14", m, (const double(*)[3])d, NULL,
            (double[]){0.03637, 0.51069, 0.42932, 0.19519, 0.40480, 0.15932, 0.01316});
  // truncated octahedron: 8 hexagons of area (3 sqrt3 / 2) e^2 and 6 squares of e^2
  for (size_t k = 0; k < 14; k++)
    w[k] = k < 8 ? 1.5 * sqrt(3.0) : 1.0;
  check_row("bcc-weighted", m, (const double(*)[3])d, w,
            (double[]){0.22403, 0.56694, 0.32596, 0.41235, 0.37605, -0.15932, 0.01316});
  m = sc_shell(d);
  check_row("sc", m, (const double(*)[3])d, NULL,
            (double[]){0.76376, 0.35355, 0.71807, 0.41143, 0.69550, 0.15932, 0.01316});
  m = ico_shell(d);
  check_row("ico", m, (const double(*)[3])d, NULL,
            (double[]){0.0, 0.66332, 0.0, 0.36295, 0.58542, NAN, -0.16975});
}

/* a random rotation matrix from a uniform unit quaternion */
static void random_rotation(gsl_rng *rng, double R[3][3])
{
  const double pi = 3.14159265358979323846;
  double u1 = gsl_rng_uniform(rng), u2 = gsl_rng_uniform(rng), u3 = gsl_rng_uniform(rng);
  double a = sqrt(1 - u1) * sin(2 * pi * u2), b = sqrt(1 - u1) * cos(2 * pi * u2);
  double c = sqrt(u1) * sin(2 * pi * u3), w = sqrt(u1) * cos(2 * pi * u3);
  double q[4] = {w, a, b, c};
  R[0][0] = 1 - 2 * (q[2] * q[2] + q[3] * q[3]);
  R[0][1] = 2 * (q[1] * q[2] - q[0] * q[3]);
  R[0][2] = 2 * (q[1] * q[3] + q[0] * q[2]);
  R[1][0] = 2 * (q[1] * q[2] + q[0] * q[3]);
  R[1][1] = 1 - 2 * (q[1] * q[1] + q[3] * q[3]);
  R[1][2] = 2 * (q[2] * q[3] - q[0] * q[1]);
  R[2][0] = 2 * (q[1] * q[3] - q[0] * q[2]);
  R[2][1] = 2 * (q[2] * q[3] + q[0] * q[1]);
  R[2][2] = 1 - 2 * (q[1] * q[1] + q[2] * q[2]);
}

/* q_l and w_l (every l) of generic weighted shells do not change under rotation; without
 * the Condon-Shortley phase w_l would (freud #369). */
static void test_rotation_invariance(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 1234);
  for (int trial = 0; trial < 20; trial++) {
    double d[13][3], r[13][3], w[13], R[3][3];
    size_t m = 5 + (size_t)trial % 9;
    for (size_t k = 0; k < m; k++) {
      for (int c = 0; c < 3; c++)
        d[k][c] = gsl_rng_uniform(rng) - 0.5;
      w[k] = 0.1 + gsl_rng_uniform(rng);
    }
    if (trial == 0) // a bond exactly along z, where cos theta may round past 1
      d[0][0] = d[0][1] = 0.0;
    random_rotation(rng, R);
    for (size_t k = 0; k < m; k++)
      for (int a = 0; a < 3; a++)
        r[k][a] = R[a][0] * d[k][0] + R[a][1] * d[k][1] + R[a][2] * d[k][2];
    gw_bonds *b0 = shell(m, (const double(*)[3])d, w), *b1 = shell(m, (const double(*)[3])r, w);
    double q0[GW_LMAX + 1], w0[GW_LMAX + 1], q1[GW_LMAX + 1], w1[GW_LMAX + 1];
    shell_order(b0, q0, w0);
    shell_order(b1, q1, w1);
    for (int l = GW_LMIN; l <= GW_LMAX; l++) {
      assert_near(q1[l], q0[l], 1e-12);
      assert_near(w1[l], w0[l], 1e-11);
      assert_true(fabs(w0[l]) > 1e-6 || l % 2); // a generic shell: w_l is not trivially 0
    }
    gw_bonds_free(b0);
    gw_bonds_free(b1);
  }
  gsl_rng_free(rng);
}

/* Any environment with full cubic symmetry has |w4| = 0.159317 and |w6| = 0.013161: the
 * invariant l = 4 and l = 6 subspaces of O_h are one-dimensional. */
static void test_cubic_magnitudes(void **state)
{
  (void)state;
  double d[26][3], w[26];
  const double w4 = (7.0 / 3.0) * sqrt(2.0 / 429.0), w6 = 0.0131606; // 26/(3 sqrt(...)) rounded
  size_t m = 0;
  m += sc_shell(d + m);
  m += bcc8_shell(d + m);
  m += fcc_shell(d + m);
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 99);
  for (int trial = 0; trial < 5; trial++) {
    // random weights per symmetry shell keep the cubic symmetry
    double ws[3] = {gsl_rng_uniform(rng), gsl_rng_uniform(rng), gsl_rng_uniform(rng)};
    for (size_t k = 0; k < m; k++)
      w[k] = ws[k < 6 ? 0 : (k < 14 ? 1 : 2)] + 0.01;
    gw_bonds *b = shell(m, (const double(*)[3])d, w);
    double q[GW_LMAX + 1], wl[GW_LMAX + 1];
    shell_order(b, q, wl);
    assert_near(fabs(wl[4]), w4, 1e-9);
    assert_near(fabs(wl[6]), w6, 1e-6);
    gw_bonds_free(b);
  }
  gsl_rng_free(rng);
}

/* order fields of frame f with bonds of mode text: q4, q6, w4, w6 per sphere */
typedef struct fields {
  size_t n;
  double *q4, *q6, *w4, *w6, *q6bar;
  gw_bonds *b;
  gw_qlm *qlm[2];
  gw_voronoi *v;
} fields;

static void fields_compute_thr(fields *out, const gw_frame *f, const char *mode, double thr)
{
  gw_bond_params bp = gw_bond_params_default();
  assert_int_equal(gw_bond_mode_parse(mode, &bp), GW_OK);
  out->v = NULL;
  if (gw_bond_needs_voronoi(&bp)) {
    gw_voronoi_params vp = gw_voronoi_params_default();
    vp.face_threshold = thr;
    assert_int_equal(gw_voronoi_compute(&vp, f, &out->v), GW_OK);
  }
  assert_int_equal(gw_bonds_build(&bp, f, out->v, &out->b), GW_OK);
  int ls[2] = {4, 6};
  assert_int_equal(gw_qlm_compute(out->b, 2, ls, out->qlm), GW_OK);
  gw_qlm *avg;
  assert_int_equal(gw_qlm_average(out->qlm[1], out->b, &avg), GW_OK);
  out->n = f->n;
  out->q4 = malloc(5 * f->n * sizeof(double));
  out->q6 = out->q4 + f->n;
  out->w4 = out->q6 + f->n;
  out->w6 = out->w4 + f->n;
  out->q6bar = out->w6 + f->n;
  for (size_t i = 0; i < f->n; i++) {
    out->q4[i] = gw_qlm_ql(out->qlm[0], i);
    out->q6[i] = gw_qlm_ql(out->qlm[1], i);
    out->w4[i] = gw_qlm_wl(out->qlm[0], i);
    out->w6[i] = gw_qlm_wl(out->qlm[1], i);
    out->q6bar[i] = gw_qlm_ql(avg, i);
  }
  gw_qlm_free(avg);
}

static void fields_compute(fields *out, const gw_frame *f, const char *mode)
{
  fields_compute_thr(out, f, mode, 1e-8);
}

static void fields_free(fields *x)
{
  free(x->q4);
  gw_qlm_free(x->qlm[0]);
  gw_qlm_free(x->qlm[1]);
  gw_bonds_free(x->b);
  gw_voronoi_free(x->v);
}

/* Whole close-packed stacks: the interior spheres (two layers away from base and top) give
 * the table values with every neighbour mode, and q6bar = q6. */
static void check_lattice(const char *seq, const double ref[4])
{
  const char *modes[] = {"12nn", "cutoff:1.2", "voronoi", "voronoi-weighted"};
  gw_frame *f = gw_lat_stack(seq, 9, 10, 10, 0.13, 0.29);
  for (int k = 0; k < 4; k++) {
    fields x;
    fields_compute(&x, f, modes[k]);
    for (size_t i = 200; i < 600; i++) {
      assert_near(x.q4[i], ref[0], 6e-6);
      assert_near(x.q6[i], ref[1], 6e-6);
      assert_near(x.w4[i], ref[2], 6e-6);
      assert_near(x.w6[i], ref[3], 6e-6);
      assert_near(x.q6bar[i], x.q6[i], 1e-9);
    }
    fields_free(&x);
  }
  gw_frame_free(f);
}

static void test_lattices_all_modes(void **state)
{
  (void)state;
  check_lattice("ABC", (double[]){0.19094, 0.57452, -0.15932, -0.01316});
  check_lattice("AB", (double[]){0.09722, 0.48476, 0.13410, -0.01244});
}

/* bcc through its real Voronoi cells gives the Minkowski row of the table. */
static void test_bcc_minkowski(void **state)
{
  (void)state;
  gw_frame *f = gw_lat_bcc(4, 5, 1.2, 0.7);
  fields x;
  fields_compute(&x, f, "voronoi-weighted");
  size_t checked = 0;
  for (size_t i = 0; i < f->n; i++) {
    double z = f->pos[3 * i + 2];
    if (z < 2.5 || z > 4.0)
      continue;
    assert_near(x.q4[i], 0.22403, 6e-6);
    assert_near(x.q6[i], 0.56694, 6e-6);
    checked++;
  }
  assert_true(checked >= 32);
  fields_free(&x);
  gw_frame_free(f);
}

/* fcc with 1e-6 noise: sliver faces pull the unweighted Voronoi q6 down when no face is
 * dropped (voro++'s behaviour; docs/ORDER.md, 'Voronoi-weighted order'), q'6 stays 0.5745;
 * the default relative threshold (1e-8) removes the slivers from unweighted use too. */
static void test_noisy_fcc(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 5);
  gw_frame *f = gw_lat_stack("ABC", 9, 10, 10, 0.0, 0.0);
  gw_lat_noise(f, rng, 1e-6);
  fields w, u, t;
  fields_compute_thr(&w, f, "voronoi-weighted", 0.0);
  fields_compute_thr(&u, f, "voronoi", 0.0);
  fields_compute(&t, f, "voronoi");
  double sw = 0.0, su = 0.0, st = 0.0, nu = 0.0, nt = 0.0;
  for (size_t i = 200; i < 600; i++) {
    assert_near(w.q6[i], 0.5745, 1e-4);
    sw += w.q6[i];
    su += u.q6[i];
    st += t.q6[i];
    nu += (double)u.v->nface[i];
    nt += (double)t.v->nface[i];
  }
  print_message("noisy fcc: <q'6> = %.5f; unweighted Voronoi <q6> = %.5f with %.2f faces per "
                "cell (no threshold), %.5f with %.2f (threshold 1e-8)\n",
                sw / 400.0, su / 400.0, nu / 400.0, st / 400.0, nt / 400.0);
  assert_near(sw / 400.0, 0.57452, 1e-4);
  assert_true(su / 400.0 < 0.55);
  assert_true(nu / 400.0 > 12.5);
  assert_near(st / 400.0, 0.57452, 1e-4);
  fields_free(&w);
  fields_free(&u);
  fields_free(&t);
  gw_frame_free(f);
  gsl_rng_free(rng);
}

/* Solid bonds and classes: interior fcc and hcp are solid and classified as such; an ideal
 * gas is not solid. */
static void test_solid_and_classes(void **state)
{
  (void)state;
  const char *seq[2] = {"ABC", "AB"};
  gw_class want[2] = {GW_CLASS_FCC, GW_CLASS_HCP};
  gw_solid_params sp = gw_solid_params_default();
  for (int s = 0; s < 2; s++) {
    gw_frame *f = gw_lat_stack(seq[s], 8, 10, 10, 0.0, 0.0);
    fields x;
    fields_compute(&x, f, "12nn");
    int *xi = malloc(f->n * sizeof *xi), *solid = malloc(f->n * sizeof *solid);
    assert_int_equal(gw_solid_bonds(&sp, x.qlm[1], x.b, xi, solid), GW_OK);
    for (size_t i = 200; i < 500; i++) {
      assert_int_equal(xi[i], 12);
      assert_true(solid[i]);
      assert_int_equal(gw_class_nearest(GW_NB_NEAREST, x.q4[i], x.q6[i], x.w4[i], x.w6[i]),
                       want[s]);
    }
    free(xi);
    free(solid);
    fields_free(&x);
    gw_frame_free(f);
  }
  // the ideal references classify as themselves
  for (int c = GW_CLASS_FCC; c < GW_NCLASS; c++) {
    double r[4];
    gw_class_reference((gw_class)c, GW_NB_NEAREST, r);
    assert_int_equal(gw_class_nearest(GW_NB_NEAREST, r[0], r[1], r[2], r[3]), c);
  }
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 11);
  gw_frame *g = gw_frame_alloc();
  g->box.lx = g->box.ly = 8.0;
  gw_lat_rsa(g, rng, 400, 0.5, 16.0);
  fields x;
  fields_compute(&x, g, "12nn");
  int *xi = malloc(g->n * sizeof *xi), *solid = malloc(g->n * sizeof *solid), nsolid = 0;
  assert_int_equal(gw_solid_bonds(&sp, x.qlm[1], x.b, xi, solid), GW_OK);
  for (size_t i = 0; i < g->n; i++)
    nsolid += solid[i];
  assert_true(nsolid < (int)g->n / 50);
  free(xi);
  free(solid);
  fields_free(&x);
  gw_frame_free(g);
  gsl_rng_free(rng);
}

/* fcc below, a random loose packing above: per-layer fractions and a front with an error. */
static void test_crystal_front(void **state)
{
  (void)state;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 3);
  const int ncryst = 12; // layers up to 0.5 + 11 sqrt(2/3) = 9.48
  gw_frame *f = gw_lat_stack("ABC", ncryst, 10, 10, 0.0, 0.0);
  double ztop_cryst = 0.5 + (ncryst - 1) * GW_CP_SPACING;
  gw_lat_rsa(f, rng, 900, ztop_cryst + 1.0, ztop_cryst + 17.0);
  fields x;
  fields_compute(&x, f, "12nn");
  int *xi = malloc(f->n * sizeof *xi), *solid = malloc(f->n * sizeof *solid);
  int *cls = malloc(f->n * sizeof *cls);
  gw_solid_params sp = gw_solid_params_default();
  assert_int_equal(gw_solid_bonds(&sp, x.qlm[1], x.b, xi, solid), GW_OK);
  for (size_t i = 0; i < f->n; i++)
    cls[i] = solid[i] ? (int)gw_class_nearest(GW_NB_NEAREST, x.q4[i], x.q6[i], x.w4[i], x.w6[i])
                      : GW_CLASS_DISORDERED;
  size_t nl;
  long *count;
  double *frac, surface = 0.0;
  assert_int_equal(gw_class_layers(f, cls, NULL, 1.0, &nl, &count, &frac), GW_OK);
  for (size_t i = 0; i < f->n; i++)
    surface = fmax(surface, f->pos[3 * i + 2]);
  // a layer inside the crystal is all fcc
  assert_near(frac[4 * GW_NCLASS + GW_CLASS_FCC], 1.0, 1e-12);
  gw_crystal_front cf;
  assert_int_equal(gw_crystal_front_find(nl, 1.0, count, frac, surface, &cf), GW_OK);
  print_message("crystal front: h = %.3f +- %.3f (w = %.3f), midpoint %.3f, planted %.3f\n", cf.h,
                cf.h_err, cf.w, cf.h_mid, ztop_cryst);
  assert_true(cf.fit_ok);
  assert_true(fabs(cf.h - ztop_cryst) < 1.0);
  assert_true(cf.h_err > 0.0 && cf.h_err < 1.0);
  free(count);
  free(frac);
  free(xi);
  free(solid);
  free(cls);
  fields_free(&x);
  gw_frame_free(f);
  gsl_rng_free(rng);
}

/* The library defaults themselves, not what the CLI parses: 12 nearest neighbours (the
 * literature's q6 of fcc needs exactly the first shell), cutoff 1.4, and on a perfect fcc
 * stack every sphere gets 12 bonds of length 1 and the table's q4, q6. */
static void test_bond_defaults(void **state)
{
  (void)state;
  gw_bond_params bp = gw_bond_params_default();
  char buf[64];
  assert_int_equal(bp.mode, GW_NB_NEAREST);
  assert_int_equal(bp.nnn, 12);
  assert_near(bp.cutoff, 1.4, 0.0);
  assert_string_equal(gw_bond_mode_name(&bp, buf, sizeof buf), "12nn");
  gw_solid_params sp = gw_solid_params_default();
  assert_near(sp.d_c, 0.7, 0.0);
  assert_int_equal(sp.xi_c, 7);
  gw_frame *f = gw_lat_stack("ABC", 6, 10, 10, 0.0, 0.0);
  gw_bonds *b = NULL;
  assert_int_equal(gw_bonds_build(&bp, f, NULL, &b), GW_OK);
  for (size_t i = 200; i < 300; i++) { // layer 2, inside the stack
    assert_int_equal(b->start[i + 1] - b->start[i], 12);
    for (size_t k = b->start[i]; k < b->start[i + 1]; k++) {
      const double *p = f->pos + 3 * i, *r = f->pos + 3 * (size_t)b->nb[k];
      double d[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
      d[0] -= f->box.lx * round(d[0] / f->box.lx);
      d[1] -= f->box.ly * round(d[1] / f->box.ly);
      assert_near(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 1.0, 1e-12);
    }
  }
  gw_qlm *q[2];
  int l[2] = {4, 6};
  assert_int_equal(gw_qlm_compute(b, 2, l, q), GW_OK);
  for (size_t i = 200; i < 300; i++) {
    assert_near(gw_qlm_ql(q[0], i), 0.19094, 6e-6);
    assert_near(gw_qlm_ql(q[1], i), 0.57452, 6e-6);
  }
  gw_qlm_free(q[0]);
  gw_qlm_free(q[1]);
  gw_bonds_free(b);
  gw_frame_free(f);
}

/* Frame-global Q6 of perfect fcc equals the local value; modes parse; bad input fails. */
static void test_global_and_errors(void **state)
{
  (void)state;
  gw_frame *f = gw_lat_stack("ABC", 6, 10, 10, 0.0, 0.0);
  fields x;
  fields_compute(&x, f, "12nn");
  int *mask = calloc(f->n, sizeof *mask);
  for (size_t i = 200; i < 300; i++)
    mask[i] = 1;
  double Q, W;
  gw_qlm_global(x.qlm[1], mask, &Q, &W);
  assert_near(Q, 0.57452, 6e-6);
  assert_near(W, -0.01316, 6e-6);
  free(mask);
  fields_free(&x);

  gw_bond_params bp = gw_bond_params_default();
  char buf[64];
  assert_int_equal(gw_bond_mode_parse("cutoff:1.45", &bp), GW_OK);
  assert_string_equal(gw_bond_mode_name(&bp, buf, sizeof buf), "cutoff:1.45");
  assert_int_equal(gw_bond_mode_parse("14nn", &bp), GW_OK);
  assert_int_equal(bp.nnn, 14);
  assert_int_equal(gw_bond_mode_parse("voronoid", &bp), GW_ERR_ARG);
  assert_int_equal(gw_bond_mode_parse("cutoff:-1", &bp), GW_ERR_ARG);
  assert_int_equal(gw_bond_mode_parse("nn", &bp), GW_ERR_ARG);
  // a cutoff beyond half the box, Voronoi bonds without cells, an l out of range, NaN
  gw_bonds *b = NULL;
  gw_bond_mode_parse("cutoff:6", &bp);
  assert_int_equal(gw_bonds_build(&bp, f, NULL, &b), GW_ERR_ARG);
  gw_bond_mode_parse("voronoi", &bp);
  assert_int_equal(gw_bonds_build(&bp, f, NULL, &b), GW_ERR_ARG);
  bp = gw_bond_params_default();
  assert_int_equal(gw_bonds_build(&bp, f, NULL, &b), GW_OK);
  gw_qlm *q = NULL;
  int l = 13;
  assert_int_equal(gw_qlm_compute(b, 1, &l, &q), GW_ERR_ARG);
  gw_bonds_free(b);
  f->pos[5] = NAN;
  assert_int_equal(gw_bonds_build(&bp, f, NULL, &b), GW_ERR_ARG);
  // two spheres: 12nn takes the one neighbour there is; no neighbours at all gives NaN
  gw_frame_resize(f, 2);
  f->pos[2] = f->pos[5] = 0.5;
  assert_int_equal(gw_bonds_build(&bp, f, NULL, &b), GW_OK);
  assert_int_equal(b->start[1], 1);
  l = 6;
  assert_int_equal(gw_qlm_compute(b, 1, &l, &q), GW_OK);
  assert_near(gw_qlm_ql(q, 0), 1.0, 1e-12); // one bond: q_l = 1 for every l
  gw_qlm_free(q);
  gw_bonds_free(b);
  gw_frame_resize(f, 1);
  assert_int_equal(gw_bonds_build(&bp, f, NULL, &b), GW_OK);
  assert_int_equal(gw_qlm_compute(b, 1, &l, &q), GW_OK);
  assert_true(isnan(gw_qlm_ql(q, 0)));
  gw_qlm_free(q);
  gw_bonds_free(b);
  gw_frame_free(f);
}

/* ---------------------------------------- the fast paths against brute force */

/* One neighbour of the brute-force search. */
typedef struct brute_nb {
  double r2, d[3];
  size_t j;
} brute_nb;

static int brute_cmp(const void *a, const void *b)
{
  const brute_nb *x = a, *y = b;
  if (x->r2 != y->r2)
    return x->r2 < y->r2 ? -1 : 1;
  return (x->j > y->j) - (x->j < y->j);
}

/* Every other sphere within r of sphere i, by minimum image from its wrapped centre,
 * sorted by (distance, index): the neighbour order gw_bonds_build defines. */
static size_t brute_near(const gw_frame *f, size_t i, double r, brute_nb *out)
{
  double q[3] = {f->pos[3 * i], f->pos[3 * i + 1], f->pos[3 * i + 2]};
  gw_box_wrap(&f->box, q);
  size_t m = 0;
  for (size_t j = 0; j < f->n; j++) {
    double *d = out[m].d;
    for (int c = 0; c < 3; c++)
      d[c] = f->pos[3 * j + c] - q[c];
    if (fabs(d[0]) > 0.5 * f->box.lx)
      d[0] -= f->box.lx * nearbyint(d[0] / f->box.lx);
    if (fabs(d[1]) > 0.5 * f->box.ly)
      d[1] -= f->box.ly * nearbyint(d[1] / f->box.ly);
    out[m].r2 = d[2] * d[2] + d[0] * d[0] + d[1] * d[1];
    out[m].j = j;
    m += j != i && out[m].r2 <= r * r;
  }
  qsort(out, m, sizeof *out, brute_cmp);
  return m;
}

/* Bonds of mode text on f equal the O(N^2) search: the same neighbours in the same order
 * (ties in distance to the lower index) and the same directions. */
static void check_near_bonds(const gw_frame *f, const char *text)
{
  gw_bond_params bp = gw_bond_params_default();
  assert_int_equal(gw_bond_mode_parse(text, &bp), GW_OK);
  gw_bonds *b;
  assert_int_equal(gw_bonds_build(&bp, f, NULL, &b), GW_OK);
  brute_nb *nb = malloc(f->n * sizeof *nb);
  double rmax = 0.5 * fmin(f->box.lx, f->box.ly);
  for (size_t i = 0; i < f->n; i++) {
    size_t m = brute_near(f, i, bp.mode == GW_NB_CUTOFF ? bp.cutoff : rmax, nb);
    if (bp.mode == GW_NB_NEAREST && m > (size_t)bp.nnn)
      m = (size_t)bp.nnn;
    assert_int_equal(b->start[i + 1] - b->start[i], m);
    for (size_t a = 0; a < m; a++) {
      size_t k = b->start[i] + a;
      const double *d = nb[a].d;
      double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      assert_int_equal(b->nb[k], nb[a].j);
      for (int c = 0; c < 3; c++)
        assert_near(b->dir[3 * k + c], d[c] / len, 1e-15);
    }
  }
  free(nb);
  gw_bonds_free(b);
}

/* Y_lm(dir) straight from GSL's single-(l, m) function and atan2: no shared code with
 * gw_qlm_compute's array call and phase powers. */
static void brute_ylm(int l, int m, const double dir[3], double *re, double *im)
{
  double x = fmax(-1.0, fmin(1.0, dir[2])), phi = atan2(dir[1], dir[0]);
  double p = gsl_sf_legendre_sphPlm(l, m, x);
  *re = p * cos(m * phi);
  *im = p * sin(m * phi);
}

/* Normalised w_l from full q_lm (m = -l..l) by the definition. */
static double brute_wl(int l, const double *re, const double *im)
{
  double fr[2 * GW_LMAX + 1], fi[2 * GW_LMAX + 1], n2 = 0.0, s = 0.0;
  for (int m = -l; m <= l; m++) {
    double sg = (m < 0 && (-m) % 2) ? -1.0 : 1.0;
    fr[l + m] = m >= 0 ? re[m] : sg * re[-m];
    fi[l + m] = m >= 0 ? im[m] : -sg * im[-m];
    n2 += fr[l + m] * fr[l + m] + fi[l + m] * fi[l + m];
  }
  for (int m1 = -l; m1 <= l; m1++)
    for (int m2 = -l; m2 <= l; m2++) {
      int m3 = -m1 - m2;
      if (m3 < -l || m3 > l)
        continue;
      double c = gsl_sf_coupling_3j(2 * l, 2 * l, 2 * l, 2 * m1, 2 * m2, 2 * m3);
      double ar = fr[l + m1] * fr[l + m2] - fi[l + m1] * fi[l + m2];
      double ai = fr[l + m1] * fi[l + m2] + fi[l + m1] * fr[l + m2];
      s += c * (ar * fr[l + m3] - ai * fi[l + m3]);
    }
  return s / (n2 * sqrt(n2));
}

/* q_lm, q_l and w_l (l = 2..12) of bonds b equal direct per-bond sums; every pairing of
 * opposite bonds is mutual and exactly opposite. */
static void check_qlm_brute(const gw_bonds *b)
{
  for (size_t i = 0; b->rev && i < b->n; i++)
    for (size_t k = b->start[i]; k < b->start[i + 1]; k++) {
      if (b->rev[k] < 0)
        continue;
      size_t j = (size_t)b->nb[k], p = b->start[j] + (size_t)b->rev[k];
      assert_true(p < b->start[j + 1]);
      assert_int_equal(b->nb[p], i);
      assert_int_equal(b->start[i] + (size_t)b->rev[p], k);
      for (int c = 0; c < 3; c++)
        assert_true(b->dir[3 * p + c] == -b->dir[3 * k + c]);
    }
  int ls[NL];
  gw_qlm *q[NL];
  for (int k = 0; k < NL; k++)
    ls[k] = GW_LMIN + k;
  assert_int_equal(gw_qlm_compute(b, NL, ls, q), GW_OK);
  for (int k = 0; k < NL; k++) {
    int l = ls[k];
    for (size_t i = 0; i < b->n; i++) {
      double re[GW_LMAX + 1] = {0}, im[GW_LMAX + 1] = {0}, wsum = 0.0, n2 = 0.0;
      for (size_t a = b->start[i]; a < b->start[i + 1]; a++) {
        wsum += b->w[a];
        for (int m = 0; m <= l; m++) {
          double yr, yi;
          brute_ylm(l, m, b->dir + 3 * a, &yr, &yi);
          re[m] += b->w[a] * yr;
          im[m] += b->w[a] * yi;
        }
      }
      if (!(wsum > 0.0)) {
        assert_true(isnan(gw_qlm_ql(q[k], i)));
        continue;
      }
      for (int m = 0; m <= l; m++) {
        re[m] /= wsum;
        im[m] /= wsum;
        assert_near(q[k]->re[i * (size_t)(l + 1) + (size_t)m], re[m], 1e-13);
        assert_near(q[k]->im[i * (size_t)(l + 1) + (size_t)m], im[m], 1e-13);
        n2 += (m ? 2.0 : 1.0) * (re[m] * re[m] + im[m] * im[m]);
      }
      double ql = sqrt(4.0 * 3.14159265358979323846 / (2 * l + 1) * n2);
      assert_near(gw_qlm_ql(q[k], i), ql, 1e-12);
      if (ql > 1e-3) // w_l is 0/0 where q_l vanishes
        assert_near(gw_qlm_wl(q[k], i), brute_wl(l, re, im), 1e-10);
    }
    gw_qlm_free(q[k]);
  }
}

/* A loose random bed with centres on the periodic edges, at x = 0, just below lx, in a
 * corner, and two outside the box (unwrapped), whose bonds cannot pair exactly. */
static gw_frame *edge_bed(gsl_rng *rng, size_t n)
{
  gw_frame *f = gw_frame_alloc();
  f->box.lx = 8.0;
  f->box.ly = 7.0;
  gw_lat_rsa(f, rng, n, 0.5, 12.0);
  double edge[5][2] = {
      {0.0, 3.3}, {nextafter(8.0, 0.0), 1.1}, {0.0, 0.0}, {-0.25, 5.0}, {8.3, 6.9}};
  for (int k = 0; k < 5; k++) {
    f->pos[3 * (size_t)k] = edge[k][0];
    f->pos[3 * (size_t)k + 1] = edge[k][1];
  }
  return f;
}

/* fcc of cube edge 2 with integer centres: every distance squared is an exact integer, so
 * the 12 nearest tie at 2, the next 6 at 4 (13nn picks among tied spheres by index) and
 * 24 at 6; the sites at x = 0 and y = 0 sit on the periodic edges. */
static gw_frame *integer_fcc(int m, int nz)
{
  static const int basis[4][3] = {{0, 0, 0}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}};
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, 4 * (size_t)m * (size_t)m * (size_t)nz);
  f->box.lx = f->box.ly = 2.0 * m;
  size_t i = 0;
  for (int z = 0; z < nz; z++)
    for (int y = 0; y < m; y++)
      for (int x = 0; x < m; x++)
        for (int s = 0; s < 4; s++, i++) {
          f->pos[3 * i] = 2 * x + basis[s][0];
          f->pos[3 * i + 1] = 2 * y + basis[s][1];
          f->pos[3 * i + 2] = 1 + 2 * z + basis[s][2];
        }
  return f;
}

/* The sorted-grid neighbour search, the selection of the nearest and the pairwise Y_lm
 * against O(N^2) neighbours and direct sums: a random bed with spheres on and beyond the
 * periodic edges, exact ties in a perfect lattice, and fewer spheres than neighbours. */
static void test_fast_paths_brute(void **state)
{
  (void)state;
  const char *modes[] = {"12nn", "13nn", "19nn", "1nn", "cutoff:1.4", "cutoff:2.9"};
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 77);
  gw_frame *fr[3] = {edge_bed(rng, 300), integer_fcc(4, 4), gw_frame_alloc()};
  fr[2]->box.lx = fr[2]->box.ly = 6.0;
  gw_lat_rsa(fr[2], rng, 7, 0.5, 3.0);
  for (int k = 0; k < 3; k++)
    for (size_t a = 0; a < sizeof modes / sizeof *modes; a++) {
      check_near_bonds(fr[k], modes[a]);
      gw_bond_params bp = gw_bond_params_default();
      assert_int_equal(gw_bond_mode_parse(modes[a], &bp), GW_OK);
      gw_bonds *b;
      assert_int_equal(gw_bonds_build(&bp, fr[k], NULL, &b), GW_OK);
      check_qlm_brute(b);
      gw_bonds_free(b);
    }
  // Voronoi faces, weighted and not, through the same sums
  for (int k = 0; k < 2; k++) {
    if (k == 0)
      for (int e = 3; e < 5; e++) // the Voronoi cells want centres in the box
        gw_box_wrap(&fr[0]->box, fr[0]->pos + 3 * e);
    gw_voronoi_params vp = gw_voronoi_params_default();
    gw_voronoi *v;
    assert_int_equal(gw_voronoi_compute(&vp, fr[k], &v), GW_OK);
    for (int w = 0; w < 2; w++) {
      gw_bond_params bp = gw_bond_params_default();
      bp.mode = w ? GW_NB_VORONOI_WEIGHTED : GW_NB_VORONOI;
      gw_bonds *b;
      assert_int_equal(gw_bonds_build(&bp, fr[k], v, &b), GW_OK);
      check_qlm_brute(b);
      gw_bonds_free(b);
    }
    gw_voronoi_free(v);
  }
  for (int k = 0; k < 3; k++)
    gw_frame_free(fr[k]);
  gsl_rng_free(rng);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_reference_table),  cmocka_unit_test(test_rotation_invariance),
      cmocka_unit_test(test_cubic_magnitudes), cmocka_unit_test(test_lattices_all_modes),
      cmocka_unit_test(test_bcc_minkowski),    cmocka_unit_test(test_bond_defaults),
      cmocka_unit_test(test_noisy_fcc),        cmocka_unit_test(test_solid_and_classes),
      cmocka_unit_test(test_crystal_front),    cmocka_unit_test(test_global_and_errors),
      cmocka_unit_test(test_fast_paths_brute),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
