/* tests/test_sim_geometry.c -- exact motion primitives and the stability test of sim/geometry.c
 * against closed forms and against brute-force fine stepping with bisection. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "gw_sim.h"

#define PI 3.14159265358979323846

/* A small deterministic generator so these tests need nothing from core. */
static uint64_t rs = 88172645463325252ULL;
static double urand(void)
{
  rs ^= rs << 13;
  rs ^= rs >> 7;
  rs ^= rs << 17;
  return (double)(rs >> 11) / 9007199254740992.0;
}

static double dist(const double a[3], const double b[3])
{
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

static double mindist(const double p[3], const double *q, int m)
{
  double best = INFINITY;
  for (int k = 0; k < m; k++) {
    double d = dist(p, q + 3 * k);
    best = d < best ? d : best;
  }
  return best;
}

/* Brute force: the first s in [0, smax] where bad(s) holds, by steps h then bisection. */
typedef int (*bad_fn)(double s, void *ctx);
static double brute_first(bad_fn bad, void *ctx, double smax, double h)
{
  double lo = 0;
  for (double s = h;; s += h) {
    if (s > smax) {
      s = smax;
    }
    if (bad(s, ctx)) {
      double hi = s;
      for (int it = 0; it < 200 && hi - lo > 1e-14; it++) {
        double mid = 0.5 * (lo + hi);
        if (bad(mid, ctx)) {
          hi = mid;
        } else {
          lo = mid;
        }
      }
      return hi;
    }
    if (s >= smax) {
      return INFINITY;
    }
    lo = s;
  }
}

/* ------------------------------------------------------------ arc entry */

static void test_arc_entry(void **st)
{
  (void)st;
  /* cos(phi) - 1/2 enters <= 0 at pi/3 */
  assert_true(fabs(gw_geom_arc_entry(-0.5, 1, 0) - PI / 3) < 1e-15);
  /* sin(phi) - 1/2 starts negative and rises: never enters (it leaves) */
  assert_true(isinf(gw_geom_arc_entry(-0.5, 0, 1)) || gw_geom_arc_entry(-0.5, 0, 1) > 2.5);
  /* 1 + cos(phi) + sin(phi) never goes negative on [0, pi/2] but reaches 0 at pi */
  double ph = gw_geom_arc_entry(2, 0.5, 0.5);
  assert_true(isinf(ph));
  /* already inside and decreasing: entry at 0 */
  assert_true(gw_geom_arc_entry(-1, 1, -0.3) == 0);
}

/* ------------------------------------------------------------ free fall */

typedef struct fall_ctx {
  double p[3];
  const double *q;
  int m;
} fall_ctx;

static int fall_bad(double s, void *v)
{
  fall_ctx *c = v;
  double x[3] = {c->p[0], c->p[1], c->p[2] - s};
  return x[2] < 0.5 || mindist(x, c->q, c->m) < 1;
}

/* random neighbours that do not overlap p (and sit anywhere within a column around it) */
static int random_neighbours(const double p[3], double *q, int want, double zlo, double zhi)
{
  int m = 0;
  for (int tries = 0; m < want && tries < 1000; tries++) {
    double x[3] = {p[0] + 3 * (urand() - 0.5), p[1] + 3 * (urand() - 0.5),
                   zlo + (zhi - zlo) * urand()};
    if (dist(x, p) < 1 || mindist(x, q, m) < 1) {
      continue;
    }
    memcpy(q + 3 * m, x, sizeof x);
    m++;
  }
  return m;
}

static void test_fall_brute(void **st)
{
  (void)st;
  for (int trial = 0; trial < 200; trial++) {
    fall_ctx c = {{0, 0, 3 + 2 * urand()}, NULL, 0};
    double q[3 * 12];
    c.m = random_neighbours(c.p, q, 8, 0.5, 4);
    c.q = q;
    gw_path path;
    gw_geom_path_fall(c.p, &path);
    double s = gw_geom_path_base(&path);
    for (int k = 0; k < c.m; k++) {
      double h = gw_geom_path_hit(&path, q + 3 * k);
      s = h < s ? h : s;
    }
    double b = brute_first(fall_bad, &c, 10, 1e-3);
    assert_true(fabs(s - b) < 1e-9);
    double x[3];
    gw_geom_path_at(&path, s, x);
    assert_true(x[2] >= 0.5 - 1e-12 && mindist(x, q, c.m) > 1 - 1e-12);
  }
}

/* ------------------------------------------------------------ rolling on one */

typedef struct roll1_ctx {
  double qj[3], theta0, psi;
  const double *q;
  int m;
} roll1_ctx;

static void roll1_point(const roll1_ctx *c, double s, double x[3])
{
  double th = c->theta0 + s; /* polar angle from the vertical, radius 1 */
  x[0] = c->qj[0] + sin(th) * cos(c->psi);
  x[1] = c->qj[1] + sin(th) * sin(c->psi);
  x[2] = c->qj[2] + cos(th);
}

static int roll1_bad(double s, void *v)
{
  roll1_ctx *c = v;
  double x[3];
  roll1_point(c, s, x);
  return x[2] < 0.5 || mindist(x, c->q, c->m) < 1 || c->theta0 + s > PI / 2;
}

static void test_roll1_brute(void **st)
{
  (void)st;
  int checked = 0;
  for (int trial = 0; trial < 300; trial++) {
    roll1_ctx c = {{0, 0, 0.5 + 2 * urand()}, 0.05 + 1.4 * urand(), 2 * PI * urand(), NULL, 0};
    double p[3], q[3 * 12];
    roll1_point(&c, 0, p);
    int m = random_neighbours(p, q, 6, 0.5, 4);
    /* keep the rolled-on sphere out of the others */
    int mm = 0;
    for (int k = 0; k < m; k++) {
      if (dist(q + 3 * k, c.qj) >= 1) {
        memmove(q + 3 * mm, q + 3 * k, 3 * sizeof(double));
        mm++;
      }
    }
    c.q = q;
    c.m = mm;
    gw_path path;
    assert_int_equal(gw_geom_path_roll1(p, c.qj, 0, &path), 0);
    double s = path.smax, sb = gw_geom_path_base(&path);
    s = sb < s ? sb : s;
    for (int k = 0; k < mm; k++) {
      double h = gw_geom_path_hit(&path, q + 3 * k);
      s = h < s ? h : s;
    }
    double b = brute_first(roll1_bad, &c, PI, 1e-3);
    if (isinf(b)) {
      b = PI / 2 - c.theta0;
    }
    assert_true(fabs(s - b) < 1e-9);
    double x[3], y[3];
    gw_geom_path_at(&path, s, x);
    roll1_point(&c, b, y);
    assert_true(dist(x, y) < 1e-9);
    assert_true(fabs(dist(x, c.qj) - 1) < 1e-12);
    checked++;
  }
  assert_int_equal(checked, 300);
}

/* ------------------------------------------------------------ rolling on two */

typedef struct roll2_ctx {
  double qj[3], qk[3], p0[3], axis[3], c[3];
  double sign;
  const double *q;
  int m;
} roll2_ctx;

/* Rodrigues rotation of p0 about the axis through c by angle sign * s / r. */
static void roll2_point(const roll2_ctx *c, double s, double x[3])
{
  double v[3] = {c->p0[0] - c->c[0], c->p0[1] - c->c[1], c->p0[2] - c->c[2]};
  double r = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  double a = c->sign * s / r, k[3] = {c->axis[0], c->axis[1], c->axis[2]};
  double kv[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]};
  double kd = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
  for (int i = 0; i < 3; i++) {
    x[i] = c->c[i] + v[i] * cos(a) + kv[i] * sin(a) + k[i] * kd * (1 - cos(a));
  }
}

/* Both contact forces of rolling on j and k non-negative at x (least squares of z on the normals). */
static int roll2_forces_ok(const roll2_ctx *c, const double x[3])
{
  double nj[3], nk[3];
  for (int i = 0; i < 3; i++) {
    nj[i] = x[i] - c->qj[i];
    nk[i] = x[i] - c->qk[i];
  }
  double a = nj[0] * nj[0] + nj[1] * nj[1] + nj[2] * nj[2];
  double b = nj[0] * nk[0] + nj[1] * nk[1] + nj[2] * nk[2];
  double d = nk[0] * nk[0] + nk[1] * nk[1] + nk[2] * nk[2];
  double det = a * d - b * b, fj = (d * nj[2] - b * nk[2]) / det,
         fk = (a * nk[2] - b * nj[2]) / det;
  return fj >= 0 && fk >= 0;
}

static int roll2_bad(double s, void *v)
{
  roll2_ctx *c = v;
  double x[3];
  roll2_point(c, s, x);
  return x[2] < 0.5 || mindist(x, c->q, c->m) < 1 || !roll2_forces_ok(c, x);
}

static void test_roll2_brute(void **st)
{
  (void)st;
  int checked = 0;
  for (int trial = 0; trial < 600 && checked < 200; trial++) {
    roll2_ctx c;
    memset(&c, 0, sizeof c);
    c.qj[2] = 0.5 + 2 * urand();
    double sep = 1 + 0.9 * urand(), az = 2 * PI * urand(), el = 0.6 * (urand() - 0.5);
    c.qk[0] = sep * cos(el) * cos(az);
    c.qk[1] = sep * cos(el) * sin(az);
    c.qk[2] = c.qj[2] + sep * sin(el);
    if (c.qk[2] < 0.5) {
      continue;
    }
    /* a point at distance 1 from both, at a random angle round their axis */
    double u[3] = {c.qk[0] - c.qj[0], c.qk[1] - c.qj[1], c.qk[2] - c.qj[2]};
    for (int i = 0; i < 3; i++) {
      u[i] /= sep;
      c.c[i] = 0.5 * (c.qj[i] + c.qk[i]);
      c.axis[i] = u[i];
    }
    double r = sqrt(1 - sep * sep / 4);
    double e1[3] = {-u[1], u[0], 0}, l = hypot(e1[0], e1[1]);
    e1[0] /= l;
    e1[1] /= l;
    double e2[3] = {u[1] * e1[2] - u[2] * e1[1], u[2] * e1[0] - u[0] * e1[2],
                    u[0] * e1[1] - u[1] * e1[0]};
    double ang = PI * urand();
    for (int i = 0; i < 3; i++) {
      c.p0[i] = c.c[i] + r * (cos(ang) * e1[i] + sin(ang) * e2[i]);
    }
    if (c.p0[2] < 0.5 || !roll2_forces_ok(&c, c.p0)) {
      continue;
    }
    double q[3 * 12];
    int m = random_neighbours(c.p0, q, 6, 0.5, 4), mm = 0;
    for (int k = 0; k < m; k++) {
      if (dist(q + 3 * k, c.qj) >= 1 && dist(q + 3 * k, c.qk) >= 1) {
        memmove(q + 3 * mm, q + 3 * k, 3 * sizeof(double));
        mm++;
      }
    }
    c.q = q;
    c.m = mm;
    gw_path path;
    int keep;
    assert_int_equal(gw_geom_path_roll2(c.p0, c.qj, c.qk, 0, &path, &keep), 0);
    /* the brute force turns the same way as the exact path starts */
    double x1[3];
    c.sign = 1;
    roll2_point(&c, 1e-6, x1);
    if (x1[2] > c.p0[2]) {
      c.sign = -1;
    }
    double s = path.smax, sb = gw_geom_path_base(&path);
    s = sb < s ? sb : s;
    for (int k = 0; k < mm; k++) {
      double h = gw_geom_path_hit(&path, q + 3 * k);
      s = h < s ? h : s;
    }
    double b = brute_first(roll2_bad, &c, PI * r, 1e-3 * r);
    assert_false(isinf(b));
    assert_true(fabs(s - b) < 1e-9);
    double x[3], y[3];
    gw_geom_path_at(&path, s, x);
    roll2_point(&c, b, y);
    assert_true(dist(x, y) < 1e-9);
    assert_true(fabs(dist(x, c.qj) - 1) < 1e-12 && fabs(dist(x, c.qk) - 1) < 1e-12);
    checked++;
  }
  assert_int_equal(checked, 200);
}

/* ------------------------------------------------------------ stability */

static void normal_to(const double p[3], const double q[3], double n[3])
{
  double d = dist(p, q);
  for (int i = 0; i < 3; i++) {
    n[i] = (p[i] - q[i]) / d;
  }
}

/* The sphere at p resting on three spheres q (3 x 3) passes the cone test? */
static int stable_on(const double p[3], const double q[9], double f[3])
{
  double n[9];
  for (int k = 0; k < 3; k++) {
    normal_to(p, q + 3 * k, n + 3 * k);
  }
  return gw_geom_cone(n, n + 3, n + 6, 1e-12, f);
}

/* Centre at distance 1 above three base-level centres (z = 0.5) at horizontal xy (3 x 2). */
static int pocket_point(const double xy[6], double px, double py, double p[3], double q[9])
{
  double h2 = INFINITY;
  for (int k = 0; k < 3; k++) {
    q[3 * k] = xy[2 * k];
    q[3 * k + 1] = xy[2 * k + 1];
    q[3 * k + 2] = 0.5;
    double r2 = (px - xy[2 * k]) * (px - xy[2 * k]) + (py - xy[2 * k + 1]) * (py - xy[2 * k + 1]);
    h2 = 1 - r2 < h2 ? 1 - r2 : h2;
  }
  if (h2 < 0) {
    return 0;
  }
  p[0] = px;
  p[1] = py;
  p[2] = 0.5 + sqrt(h2);
  return 1;
}

static void test_cone_classic(void **st)
{
  (void)st;
  /* equilateral triangle of touching spheres: the pocket is stable */
  double xy[6] = {0, 0, 1, 0, 0.5, sqrt(3) / 2}, p[3], q[9], f[3];
  p[0] = 0.5;
  p[1] = sqrt(3) / 6;
  p[2] = 0.5 + sqrt(2.0 / 3.0);
  for (int k = 0; k < 3; k++) {
    q[3 * k] = xy[2 * k];
    q[3 * k + 1] = xy[2 * k + 1];
    q[3 * k + 2] = 0.5;
  }
  assert_true(stable_on(p, q, f));
  assert_true(fabs(f[0] - f[1]) < 1e-12 && f[0] > 0);
  /* the cone test equals "centre projects inside the centre triangle" for supports below */
  int agree = 0;
  for (int trial = 0; trial < 20000; trial++) {
    double t[6];
    for (int i = 0; i < 6; i++) {
      t[i] = 1.6 * (urand() - 0.5);
    }
    double px = 0.6 * (urand() - 0.5), py = 0.6 * (urand() - 0.5);
    if (!pocket_point(t, px, py, p, q)) {
      continue;
    }
    /* put each support on the unit sphere about p, keeping its direction */
    for (int k = 0; k < 3; k++) {
      double n[3];
      normal_to(q + 3 * k, p, n);
      for (int i = 0; i < 3; i++) {
        q[3 * k + i] = p[i] + n[i];
      }
      if (q[3 * k + 2] >= p[2]) {
        goto next;
      }
    }
    /* barycentric inside test in the plane */
    double ax = q[0], ay = q[1], bx = q[3], by = q[4], cx = q[6], cy = q[7];
    double d = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy);
    if (fabs(d) < 1e-6) {
      continue;
    }
    double l1 = ((by - cy) * (px - cx) + (cx - bx) * (py - cy)) / d;
    double l2 = ((cy - ay) * (px - cx) + (ax - cx) * (py - cy)) / d;
    double l3 = 1 - l1 - l2;
    if (fabs(l1) < 1e-9 || fabs(l2) < 1e-9 || fabs(l3) < 1e-9) {
      continue;
    }
    int inside = l1 > 0 && l2 > 0 && l3 > 0;
    assert_int_equal(stable_on(p, q, f), inside);
    agree++;
  next:;
  }
  assert_true(agree > 5000);
}

static void test_cone_degenerate(void **st)
{
  (void)st;
  double f[3];
  /* a support straight below plus two others: f = (1, 0, 0), stable, no NaN */
  double below[3] = {0, 0, 1}, a[3] = {0.6, 0, 0.8}, b[3] = {-0.3, 0.52, 0.8};
  assert_true(gw_geom_cone(below, a, b, 1e-12, f));
  assert_true(fabs(f[0] - 1) < 1e-12 && fabs(f[1]) < 1e-12 && fabs(f[2]) < 1e-12);
  /* three equatorial (horizontal) contacts cannot hold gravity: coplanar, unstable */
  double h1[3] = {1, 0, 0}, h2[3] = {-0.5, sqrt(3) / 2, 0}, h3[3] = {-0.5, -sqrt(3) / 2, 0};
  assert_false(gw_geom_cone(h1, h2, h3, 1e-12, f));
  assert_false(isnan(f[0]) || isnan(f[1]) || isnan(f[2]));
  /* one below and two opposite lateral contacts are coplanar: it can roll sideways */
  double l1[3] = {1, 0, 0}, l2[3] = {-1, 0, 0};
  assert_false(gw_geom_cone(below, l1, l2, 1e-12, f));
  /* identical normals, zero normals: unstable and finite */
  double zero[3] = {0, 0, 0};
  assert_false(gw_geom_cone(a, a, a, 1e-12, f));
  assert_false(gw_geom_cone(zero, zero, zero, 1e-12, f));
  assert_false(isnan(f[0]));
  /* two supports below and one near-horizontal contact (slightly below the equator), which
   * holds the sphere in: the combination reproduces the vertical */
  double s1[3] = {0.5, 0.3, 0.81}, s2[3] = {0.5, -0.3, 0.81}, lat[3] = {-0.995, 0, -0.0999};
  for (int k = 0; k < 3; k++) {
    double l = sqrt(s1[0] * s1[0] + s1[1] * s1[1] + s1[2] * s1[2]);
    (void)k;
    for (int i = 0; i < 3; i++) {
      s1[i] /= l;
    }
  }
  double ls = sqrt(s2[0] * s2[0] + s2[1] * s2[1] + s2[2] * s2[2]);
  double ll = sqrt(lat[0] * lat[0] + lat[1] * lat[1] + lat[2] * lat[2]);
  for (int i = 0; i < 3; i++) {
    s2[i] /= ls;
    lat[i] /= ll;
  }
  assert_true(gw_geom_cone(s1, s2, lat, 1e-12, f));
  for (int i = 0; i < 3; i++) {
    double z = f[0] * s1[i] + f[1] * s2[i] + f[2] * lat[i];
    assert_true(fabs(z - (i == 2)) < 1e-12);
  }
  /* the eps_lat rule admits that lateral normal at 0.1 and refuses it at 0.05 */
  double nrm[9];
  memcpy(nrm, s1, sizeof s1);
  memcpy(nrm + 3, s2, sizeof s2);
  memcpy(nrm + 6, lat, sizeof lat);
  int tri[3];
  assert_true(gw_geom_stable_triple(nrm, 3, NULL, 0.1, 1e-12, tri));
  assert_false(gw_geom_stable_triple(nrm, 3, NULL, 0.05, 1e-12, tri));
  int allowed[3] = {1, 1, 0};
  assert_false(gw_geom_stable_triple(nrm, 3, allowed, 0.1, 1e-12, tri));
}

static void test_cone_near_collinear(void **st)
{
  (void)st;
  /* supports nearly on a line: a skinny triangle of height eps; centre inside or outside */
  double f[3];
  for (int e = 3; e <= 11; e++) {
    double eps = pow(10, -e), p[3], q[9];
    double xy[6] = {-0.8, 0, 0.8, 0, 0, eps};
    /* centre a third of the way up the triangle's height: inside */
    assert_true(pocket_point(xy, 0, eps / 3, p, q));
    for (int k = 0; k < 3; k++) {
      double n[3];
      normal_to(q + 3 * k, p, n);
      for (int i = 0; i < 3; i++) {
        q[3 * k + i] = p[i] + n[i];
      }
    }
    int in = stable_on(p, q, f);
    assert_false(isnan(f[0]) || isnan(f[1]) || isnan(f[2]));
    if (e <= 9) {
      assert_true(in);
    }
    /* centre beyond the long edge: outside, whatever eps */
    assert_true(pocket_point(xy, 0, -eps, p, q));
    assert_false(stable_on(p, q, f));
    assert_false(isnan(f[0]) || isnan(f[1]) || isnan(f[2]));
  }
  /* exactly collinear supports: never stable, finite */
  double p[3] = {0, 0, 0.5 + 0.6}, q[9] = {-0.8, 0, 0.5, 0.8, 0, 0.5, 0.2, 0, 0.5};
  assert_false(stable_on(p, q, f));
  assert_false(isnan(f[0]));
}

/* ------------------------------------------------------------ descent and advance */

static void test_descent_modes(void **st)
{
  (void)st;
  int act[2];
  double res[3];
  /* no contacts: free fall */
  assert_int_equal(gw_geom_descent(NULL, 0, act, res), GW_MODE_FALL);
  /* one contact below: roll on it; one above: still free fall */
  double n1[3] = {0.6, 0, 0.8};
  assert_int_equal(gw_geom_descent(n1, 1, act, res), GW_MODE_ROLL1);
  double up[3] = {0.6, 0, -0.8};
  assert_int_equal(gw_geom_descent(up, 1, act, res), GW_MODE_FALL);
  /* two contacts on either side below: roll on both */
  double n2[6] = {0.6, 0.0, 0.8, -0.6, 0.1, 0.8};
  double l = sqrt(0.36 + 0.01 + 0.64);
  n2[3] /= l;
  n2[4] /= l;
  n2[5] /= l;
  assert_int_equal(gw_geom_descent(n2, 2, act, res), GW_MODE_ROLL2);
  /* the pocket of three: blocked */
  double n3[9] = {0.5774, 0, 0.8165, -0.2887, 0.5, 0.8165, -0.2887, -0.5, 0.8165};
  assert_int_equal(gw_geom_descent(n3, 3, act, res), GW_MODE_BLOCKED);
}

static void test_advance_single_sphere(void **st)
{
  (void)st;
  /* a sphere dropped off-centre onto one base sphere falls, rolls to its equator and falls to
   * the base, ending at horizontal distance exactly 1 in the same azimuth */
  double q[3] = {0, 0, 0.5};
  for (int trial = 0; trial < 50; trial++) {
    double rho = 0.05 + 0.9 * urand(), az = 2 * PI * urand();
    double p[3] = {rho * cos(az), rho * sin(az), 2 + urand()}, out[3];
    gw_advance info;
    gw_geom_advance(p, q, 1, 100, 1e-7, 0, out, &info);
    assert_int_equal(info.mode, GW_MODE_BASE);
    assert_false(info.stuck);
    assert_true(fabs(out[2] - 0.5) < 1e-15);
    assert_true(fabs(hypot(out[0], out[1]) - 1) < 1e-12);
    assert_true(fabs(atan2(out[1], out[0]) - atan2(p[1], p[0])) < 1e-9);
    /* arc length = fall to contact + quarter-circle remainder + fall to the base */
    double z1 = 0.5 + sqrt(1 - rho * rho), th0 = asin(rho);
    double expect = (p[2] - z1) + (PI / 2 - th0) + 0;
    assert_true(fabs(info.moved - expect) < 1e-12);
  }
  /* exactly on top: the tie direction decides, no NaN */
  double p[3] = {0, 0, 3}, out[3];
  gw_advance info;
  gw_geom_advance(p, q, 1, 100, 1e-7, 0.7, out, &info);
  assert_int_equal(info.mode, GW_MODE_BASE);
  assert_true(fabs(out[0] - cos(0.7)) < 1e-12 && fabs(out[1] - sin(0.7)) < 1e-12);
}

static void test_advance_pocket(void **st)
{
  (void)st;
  /* three touching base spheres: a sphere dropped anywhere above their triangle ends in the
   * pocket, at distance 1 from all three, and is blocked there */
  double q[9] = {0, 0, 0.5, 1, 0, 0.5, 0.5, sqrt(3) / 2, 0.5};
  double pocket[3] = {0.5, sqrt(3) / 6, 0.5 + sqrt(2.0 / 3.0)};
  for (int trial = 0; trial < 200; trial++) {
    double a = urand(), b = urand();
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    double p[3] = {a * 1 + b * 0.5, b * sqrt(3) / 2, 3}, out[3];
    gw_advance info;
    gw_geom_advance(p, q, 3, 100, 1e-7, 0, out, &info);
    assert_int_equal(info.mode, GW_MODE_BLOCKED);
    assert_true(dist(out, pocket) < 1e-9);
  }
  /* a level pair: a sphere exactly above the midpoint balances on the circle's top and the
   * tie sends it down one side to the base */
  double q2[6] = {-0.6, 0, 0.5, 0.6, 0, 0.5}, p[3] = {0, 0, 2}, out[3];
  gw_advance info;
  gw_geom_advance(p, q2, 2, 100, 1e-7, 0, out, &info);
  assert_int_equal(info.mode, GW_MODE_BASE);
  assert_true(fabs(out[2] - 0.5) < 1e-15 && mindist(out, q2, 2) > 1 - 1e-12);
}

static void test_advance_random(void **st)
{
  (void)st;
  /* random fixed beds: never overlap, never below the base, never exceed the budget, and
   * two half-advances compose to one advance (the path is exact, not stepped) */
  int composed = 0;
  for (int trial = 0; trial < 3000; trial++) {
    double p[3] = {0, 0, 0.5 + 2.5 * urand()}, q[3 * 20];
    int m = random_neighbours(p, q, 14, 0.5, 3.5);
    double budget = 0.5 * urand(), out[3], mid[3], out2[3];
    gw_advance info, i1, i2;
    gw_geom_advance(p, q, m, budget, 1e-7, 0, out, &info);
    assert_false(isnan(out[0]) || isnan(out[1]) || isnan(out[2]));
    assert_true(out[2] >= 0.5);
    assert_true(mindist(out, q, m) >= 1 - 1e-10);
    assert_true(info.moved <= budget + 1e-15);
    assert_int_equal(info.overlap_rejects, 0);
    gw_geom_advance(p, q, m, 0.5 * budget, 1e-7, 0, mid, &i1);
    if (i1.mode == GW_MODE_FALL || i1.mode == GW_MODE_ROLL1 || i1.mode == GW_MODE_ROLL2) {
      if (i1.moved == 0.5 * budget) {
        gw_geom_advance(mid, q, m, 0.5 * budget, 1e-7, 0, out2, &i2);
        if (i2.nsteps > 0) {
          assert_true(dist(out, out2) < 1e-9);
          composed++;
        }
      }
    }
  }
  assert_true(composed > 1000);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_arc_entry),
      cmocka_unit_test(test_fall_brute),
      cmocka_unit_test(test_roll1_brute),
      cmocka_unit_test(test_roll2_brute),
      cmocka_unit_test(test_cone_classic),
      cmocka_unit_test(test_cone_degenerate),
      cmocka_unit_test(test_cone_near_collinear),
      cmocka_unit_test(test_descent_modes),
      cmocka_unit_test(test_advance_single_sphere),
      cmocka_unit_test(test_advance_pocket),
      cmocka_unit_test(test_advance_random),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
