/* sim/geometry.c -- exact motion primitives of one hard sphere among fixed ones.
 *
 * A moving centre follows one of three paths: a vertical line (free fall), a
 * circle about one touching centre in the vertical plane through both (rolling
 * on one contact), or the circle of points at the current distances from two
 * touching centres (rolling on two).  Every event on a path -- a new contact,
 * the base, the equator of a rolling contact, the release of one of two
 * contacts -- is a zero of F(phi) = K + P cos(phi) + Q sin(phi) on an arc, or
 * of a quadratic on a line, and is solved for in closed form.  Nothing here
 * sub-steps, so the contact distances reached are 1 to rounding.
 *
 * The steepest-descent mode at a point is the non-negative least-squares
 * projection of the vertical onto the cone of contact normals: its active set
 * (0, 1, 2 or 3 normals) is the number of contacts the sphere rolls on, 3 (or
 * a zero residual) meaning it cannot descend.
 */
#include <math.h>
#include <string.h>

#include "gw_sim.h"

#define GW_TAN_TOL 1e-12 /* |approach rate| below this counts as tangential */
#define GW_DET_TOL 1e-13 /* |det| of three unit normals below this is coplanar */

static double dot3(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

/* Normalise v in place; returns its former length. */
static double unit3(double v[3])
{
  double l = sqrt(dot3(v, v));
  if (l > 0) {
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
  }
  return l;
}

/* Smallest phi in [0, pi] at which F = K + P cos + Q sin enters F <= 0.
 * F(0) <= 0 counts as entering at 0 only while F decreases (Q < -tol); roots
 * come from the half-angle substitution t = tan(phi/2), which turns F into the
 * quadratic h(t) = (K - P) t^2 + 2 Q t + (K + P) and keeps small roots exact. */
double gw_geom_arc_entry(double K, double P, double Q)
{
  double f0 = K + P, a = K - P;
  if (f0 <= 0 && Q < -GW_TAN_TOL) {
    return 0;
  }
  double roots[2];
  int nr = 0;
  if (fabs(a) < 1e-300) {
    if (Q != 0) {
      roots[nr++] = -f0 / (2 * Q);
    }
  } else {
    double disc = Q * Q - a * f0;
    if (disc < 0) {
      return INFINITY;
    }
    double sq = sqrt(disc);
    double qq = -(Q + (Q >= 0 ? sq : -sq));
    if (qq != 0) {
      roots[nr++] = qq / a;
      roots[nr++] = f0 / qq;
    } else {
      roots[nr++] = 0;
    }
  }
  double best = INFINITY;
  for (int i = 0; i < nr; i++) {
    double t = roots[i];
    double slope = 2 * a * t + 2 * Q; /* h'(t): entering where it is negative */
    if (t < 0 || !(slope < 0)) {
      continue;
    }
    if (f0 <= 0 && t < 1e-12) {
      continue; /* the exit of a contact being left, seen through rounding */
    }
    double phi = 2 * atan(t);
    if (phi < best) {
      best = phi;
    }
  }
  return best;
}

void gw_geom_path_at(const gw_path *path, double s, double out[3])
{
  if (!path->arc) {
    for (int k = 0; k < 3; k++) {
      out[k] = path->p0[k] + s * path->dir[k];
    }
    return;
  }
  double phi = s / path->r, c = cos(phi), sn = sin(phi);
  for (int k = 0; k < 3; k++) {
    out[k] = path->c[k] + path->r * (c * path->e1[k] + sn * path->e2[k]);
  }
}

double gw_geom_path_hit(const gw_path *path, const double q[3])
{
  if (!path->arc) {
    double e[3] = {path->p0[0] - q[0], path->p0[1] - q[1], path->p0[2] - q[2]};
    double b = dot3(e, path->dir), g0 = dot3(e, e) - 1;
    if (g0 <= 0) {
      return b < -GW_TAN_TOL ? 0 : INFINITY; /* a line never comes back */
    }
    double disc = b * b - g0;
    if (b >= 0 || disc < 0) {
      return INFINITY;
    }
    return g0 / (-b + sqrt(disc));
  }
  double w[3] = {path->c[0] - q[0], path->c[1] - q[1], path->c[2] - q[2]};
  double K = dot3(w, w) + path->r * path->r - 1;
  double phi =
      gw_geom_arc_entry(K, 2 * path->r * dot3(w, path->e1), 2 * path->r * dot3(w, path->e2));
  return phi * path->r;
}

double gw_geom_path_base(const gw_path *path)
{
  if (!path->arc) {
    if (path->dir[2] >= 0) {
      return INFINITY;
    }
    double s = (path->p0[2] - 0.5) / -path->dir[2];
    return s > 0 ? s : 0;
  }
  double phi = gw_geom_arc_entry(path->c[2] - 0.5, path->r * path->e1[2], path->r * path->e2[2]);
  return phi * path->r;
}

void gw_geom_path_fall(const double p[3], gw_path *out)
{
  memset(out, 0, sizeof *out);
  memcpy(out->p0, p, sizeof out->p0);
  out->dir[2] = -1;
  out->smax = INFINITY;
  out->end = GW_END_NONE;
}

/* A unit vector orthogonal to a, in the direction of v if v has a part orthogonal to a,
 * else horizontal at angle tie (used for a sphere balanced exactly on top). */
static void tangent_dir(const double a[3], const double v[3], double tie, double out[3])
{
  double va = dot3(v, a);
  for (int k = 0; k < 3; k++) {
    out[k] = v[k] - va * a[k];
  }
  if (unit3(out) > 1e-12) {
    return;
  }
  double h[3] = {cos(tie), sin(tie), 0};
  double ha = dot3(h, a);
  for (int k = 0; k < 3; k++) {
    out[k] = h[k] - ha * a[k];
  }
  if (unit3(out) < 1e-12) {
    double hz[3] = {0, 0, -1}; /* a is horizontal: slide down */
    memcpy(out, hz, sizeof hz);
  }
}

int gw_geom_path_roll1(const double p[3], const double q[3], double tie, gw_path *out)
{
  memset(out, 0, sizeof *out);
  memcpy(out->p0, p, sizeof out->p0);
  memcpy(out->c, q, sizeof out->c);
  double n[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
  out->r = unit3(n);
  if (out->r <= 0 || n[2] <= 0) {
    return -1; /* at or below the equator there is nothing to roll on */
  }
  memcpy(out->e1, n, sizeof n);
  double down[3] = {0, 0, -1};
  tangent_dir(n, down, tie, out->e2);
  out->arc = 1;
  /* the equator of the contact: the height of the centre above q reaches 0 */
  out->smax = out->r * gw_geom_arc_entry(0, out->r * n[2], out->r * out->e2[2]);
  out->end = GW_END_EQUATOR;
  return 0;
}

int gw_geom_path_roll2(const double p[3], const double qj[3], const double qk[3], double tie,
                       gw_path *out, int *keep)
{
  memset(out, 0, sizeof *out);
  memcpy(out->p0, p, sizeof out->p0);
  double u[3] = {qk[0] - qj[0], qk[1] - qj[1], qk[2] - qj[2]};
  double d = unit3(u);
  if (d <= 1e-9) {
    return -1;
  }
  double pj[3] = {p[0] - qj[0], p[1] - qj[1], p[2] - qj[2]};
  double a = dot3(pj, u); /* distance from qj to the circle's centre along u */
  for (int k = 0; k < 3; k++) {
    out->c[k] = qj[k] + a * u[k];
    out->e1[k] = pj[k] - a * u[k];
  }
  out->r = unit3(out->e1);
  if (out->r < 1e-9 || a <= 0 || a >= d) {
    return -1; /* the contacts are not on both sides of the centre's foot */
  }
  double down[3] = {0, 0, -1}, t0[3];
  cross3(u, out->e1, t0);
  /* the tangent of the circle is +-t0; take the descending one (tie breaks a level top) */
  double sgn = dot3(t0, down);
  if (fabs(sgn) < 1e-14) {
    sgn = cos(tie) >= 0 ? 1 : -1;
  }
  for (int k = 0; k < 3; k++) {
    out->e2[k] = sgn > 0 ? t0[k] : -t0[k];
  }
  out->arc = 1;
  /* contact forces along the circle (w = radial unit): f_j ~ u_z + (d-a) w_z / r and
   * f_k ~ a w_z / r - u_z; the roll ends where the first of them reaches zero */
  double rj = (d - a) / out->r, rk = a / out->r;
  double phj = gw_geom_arc_entry(u[2], rj * out->e1[2], rj * out->e2[2]);
  double phk = gw_geom_arc_entry(-u[2], rk * out->e1[2], rk * out->e2[2]);
  double ph = phj < phk ? phj : phk;
  if (ph > GW_PI) {
    ph = GW_PI;
  }
  out->smax = out->r * ph;
  out->end = GW_END_RELEASE;
  *keep = phj < phk ? 1 : 0; /* index (0 = j, 1 = k) of the contact that stays */
  return 0;
}

int gw_geom_cone(const double n1[3], const double n2[3], const double n3[3], double eps_f,
                 double f[3])
{
  double c23[3], c31[3], c12[3];
  cross3(n2, n3, c23);
  cross3(n3, n1, c31);
  cross3(n1, n2, c12);
  double det = dot3(n1, c23);
  /* Cramer with z = (0,0,1): f_k = D_k / det; test signs, never divide by a tiny det */
  double D[3] = {c23[2], c31[2], c12[2]};
  if (fabs(det) < GW_DET_TOL) {
    if (f) {
      f[0] = f[1] = f[2] = 0;
    }
    return 0;
  }
  int ok = 1;
  for (int k = 0; k < 3; k++) {
    double fk = D[k] / det;
    if (f) {
      f[k] = fk;
    }
    if (!(fk >= -eps_f)) {
      ok = 0;
    }
  }
  return ok;
}

int gw_geom_stable_triple(const double *nrm, int m, const int *allowed, double eps_lat,
                          double eps_f, int tri[3])
{
  int use[GW_MAX_CONTACTS], nu = 0; /* the contacts that may support, in order */
  for (int a = 0; a < m && nu < GW_MAX_CONTACTS; a++) {
    if ((!allowed || allowed[a]) && !(nrm[3 * a + 2] < -eps_lat)) {
      use[nu++] = a;
    }
  }
  for (int a = 0; a < nu; a++) {
    for (int b = a + 1; b < nu; b++) {
      for (int c = b + 1; c < nu; c++) {
        if (gw_geom_cone(nrm + 3 * use[a], nrm + 3 * use[b], nrm + 3 * use[c], eps_f, NULL)) {
          tri[0] = use[a];
          tri[1] = use[b];
          tri[2] = use[c];
          return 1;
        }
      }
    }
  }
  return 0;
}

/* KKT check of a candidate active set: the residual r must not point into any
 * other contact (r . n_l <= tol), i.e. moving along -r separates or slides. */
static int kkt_ok(const double *nrm, int m, const double r[3], int i0, int i1)
{
  for (int l = 0; l < m; l++) {
    if (l != i0 && l != i1 && dot3(r, nrm + 3 * l) > GW_TAN_TOL) {
      return 0;
    }
  }
  return 1;
}

int gw_geom_descent(const double *nrm, int m, int act[2], double res[3])
{
  const double z[3] = {0, 0, 1};
  memcpy(res, z, sizeof z);
  if (kkt_ok(nrm, m, z, -1, -1)) {
    return 0;
  }
  for (int a = 0; a < m; a++) {
    const double *na = nrm + 3 * a;
    if (na[2] <= 0) {
      continue;
    }
    double r[3] = {-na[2] * na[0], -na[2] * na[1], 1 - na[2] * na[2]};
    if (kkt_ok(nrm, m, r, a, -1)) {
      act[0] = a;
      memcpy(res, r, sizeof r);
      return 1;
    }
  }
  for (int a = 0; a < m; a++) {
    for (int b = a + 1; b < m; b++) {
      const double *na = nrm + 3 * a, *nb = nrm + 3 * b;
      double g = dot3(na, nb), det = 1 - g * g; /* Gram matrix of two unit normals */
      if (det < 1e-12) {
        continue;
      }
      double fa = (na[2] - g * nb[2]) / det, fb = (nb[2] - g * na[2]) / det;
      if (fa <= 0 || fb <= 0) {
        continue;
      }
      double r[3];
      for (int k = 0; k < 3; k++) {
        r[k] = z[k] - fa * na[k] - fb * nb[k];
      }
      if (kkt_ok(nrm, m, r, a, b)) {
        act[0] = a;
        act[1] = b;
        memcpy(res, r, sizeof r);
        return 2;
      }
    }
  }
  res[0] = res[1] = res[2] = 0;
  return 3; /* z lies in the cone of the normals (or no set passes: cannot descend) */
}

/* Unit normals (from each contact towards p) of the neighbours within 1 + eps_c of p. */
static int gather_contacts(const double p[3], const double *q, int m, double eps_c, int *idx,
                           double *nrm)
{
  int nc = 0;
  double lim = (1 + eps_c) * (1 + eps_c);
  for (int k = 0; k < m && nc < GW_MAX_CONTACTS; k++) {
    double d[3] = {p[0] - q[3 * k], p[1] - q[3 * k + 1], p[2] - q[3 * k + 2]};
    double r2 = dot3(d, d);
    if (r2 <= lim) {
      double r = sqrt(r2);
      idx[nc] = k;
      for (int c = 0; c < 3; c++) {
        nrm[3 * nc + c] = d[c] / r;
      }
      nc++;
    }
  }
  return nc;
}

/* Build the path of a descent mode; returns 0, or -1 when the geometry is degenerate. */
static int build_path(const double p[3], const double *q, int mode, const int act[2], double tie,
                      gw_path *path, int *keep)
{
  if (mode == 0) {
    gw_geom_path_fall(p, path);
    return 0;
  }
  if (mode == 1) {
    return gw_geom_path_roll1(p, q + 3 * act[0], tie, path);
  }
  return gw_geom_path_roll2(p, q + 3 * act[0], q + 3 * act[1], tie, path, keep);
}

/* True if p keeps every neighbour at distance >= 1 - GW_OVERLAP_TOL. */
static int clear_of(const double p[3], const double *q, int m)
{
  double lim = (1 - GW_OVERLAP_TOL) * (1 - GW_OVERLAP_TOL);
  for (int k = 0; k < m; k++) {
    double d[3] = {p[0] - q[3 * k], p[1] - q[3 * k + 1], p[2] - q[3 * k + 2]};
    if (dot3(d, d) < lim) {
      return 0;
    }
  }
  return 1;
}

/* First event along path within s_end: a new contact with a neighbour not rolled on, or the base. */
static double first_event(const gw_path *path, const double *q, int m, int mode, const int act[2],
                          int ign, double s_end, int *ev, int *who)
{
  for (int k = 0; k < m; k++) {
    if ((mode >= 1 && k == act[0]) || (mode == 2 && k == act[1])) {
      continue;
    }
    double s = gw_geom_path_hit(path, q + 3 * k);
    if (k == ign && s < 1e-9) {
      continue; /* the contact just released is left tangentially, not re-entered */
    }
    if (s < s_end) {
      s_end = s;
      *ev = GW_EV_CONTACT;
      *who = k;
    }
  }
  double sb = gw_geom_path_base(path);
  if (sb < s_end) {
    s_end = sb;
    *ev = GW_EV_BASE;
  }
  return s_end;
}

/* Where an advance stands between segments. */
typedef struct adv_state {
  double p[3];    /* current centre */
  int forced;     /* mode imposed by the last event: -1 none, 0 fall, 1 roll on forced_act */
  int forced_act; /* the contact kept when a roll on two released one */
  int ign;        /* a contact just left tangentially, not to be re-entered at s ~ 0 */
  int zeros;      /* consecutive zero-length segments */
} adv_state;

/* Put a centre within eps_c of the base onto it (if that is clear); returns 1 if on the base. */
static int on_base(adv_state *a, const double *q, int m, double eps_c, gw_advance *info)
{
  if (a->p[2] > 0.5 + eps_c) {
    return 0;
  }
  double np[3] = {a->p[0], a->p[1], 0.5};
  if (a->p[2] != 0.5 && clear_of(np, q, m)) {
    info->moved += a->p[2] - 0.5;
    a->p[2] = 0.5;
  }
  return 1;
}

/* The descent mode at the current point (or the one the last event imposes); act gets the
 * neighbour indices rolled on. */
static int choose_mode(const adv_state *a, const double *q, int m, double eps_c, int act[2])
{
  act[0] = act[1] = -1;
  if (a->forced == 0) {
    return GW_MODE_FALL;
  }
  if (a->forced == 1) {
    act[0] = a->forced_act;
    return a->p[2] - q[3 * a->forced_act + 2] > 0 ? GW_MODE_ROLL1 : GW_MODE_FALL;
  }
  double nrm[3 * GW_MAX_CONTACTS], res[3];
  int idx[GW_MAX_CONTACTS], loc[2] = {-1, -1};
  int nc = gather_contacts(a->p, q, m, eps_c, idx, nrm);
  int mode = gw_geom_descent(nrm, nc, loc, res);
  for (int k = 0; k < 2; k++) {
    act[k] = loc[k] >= 0 ? idx[loc[k]] : -1;
  }
  return mode;
}

/* Follow the path of mode up to its first event or the budget; returns the event, or -1 when
 * the advance must stop where it is (degenerate geometry, overlap, zero-length loop). */
static int take_segment(adv_state *a, const double *q, int m, int mode, const int act[2],
                        double tie, double *left, gw_advance *info)
{
  gw_path path;
  int keep = 0;
  if (build_path(a->p, q, mode, act, tie, &path, &keep) != 0) {
    info->stuck = 1;
    return -1;
  }
  int ev = GW_EV_BUDGET, who = -1;
  double s_end = *left;
  if (path.smax <= s_end) {
    s_end = path.smax;
    ev = path.end == GW_END_EQUATOR ? GW_EV_EQUATOR : GW_EV_RELEASE;
  }
  s_end = first_event(&path, q, m, mode, act, a->ign, s_end, &ev, &who);
  double np[3];
  gw_geom_path_at(&path, s_end, np);
  if (ev == GW_EV_BASE || np[2] < 0.5) {
    np[2] = 0.5; /* the base plane is reached exactly, never passed through rounding */
  }
  if (!clear_of(np, q, m)) {
    info->stuck = 1;
    info->overlap_rejects++;
    return -1;
  }
  memcpy(a->p, np, sizeof np);
  *left -= s_end;
  info->moved += s_end;
  a->zeros = s_end < 1e-13 ? a->zeros + 1 : 0;
  if (a->zeros >= 4) {
    info->stuck = 1;
    return -1;
  }
  /* past an equator the contact no longer carries the sphere; after a release it rolls on
   * the contact that stays */
  a->forced = ev == GW_EV_EQUATOR ? 0 : (ev == GW_EV_RELEASE ? 1 : -1);
  a->forced_act = ev == GW_EV_RELEASE ? act[keep] : -1;
  a->ign = ev == GW_EV_EQUATOR ? act[0] : (ev == GW_EV_RELEASE ? act[1 - keep] : -1);
  return ev;
}

int gw_geom_advance(const double p0[3], const double *q, int m, double budget, double eps_c,
                    double tie, double out[3], gw_advance *info)
{
  adv_state a = {{p0[0], p0[1], p0[2]}, -1, -1, -1, 0};
  memset(info, 0, sizeof *info);
  info->mode = GW_MODE_BLOCKED;
  double left = budget;
  for (int it = 0; it < GW_ADVANCE_MAX_STEPS && left > 0; it++) {
    info->nsteps++;
    if (on_base(&a, q, m, eps_c, info)) {
      info->mode = GW_MODE_BASE;
      break;
    }
    int act[2];
    info->mode = choose_mode(&a, q, m, eps_c, act);
    if (info->mode == GW_MODE_BLOCKED) {
      break;
    }
    int ev = take_segment(&a, q, m, info->mode, act, tie, &left, info);
    if (ev < 0 || ev == GW_EV_BUDGET) {
      break;
    }
    if (ev == GW_EV_BASE) {
      info->mode = GW_MODE_BASE;
      break;
    }
  }
  memcpy(out, a.p, sizeof a.p);
  return info->stuck ? 1 : 0;
}
