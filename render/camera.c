/* render/camera.c -- view and projection matrices of the three views.
 *
 * Eye space is GL's: x right, y up, the camera looking down -z.  The side view
 * maps world (x, z) to eye (x, y) and looks along +y, so nearer means smaller
 * y; the top view looks down -z.  Orthographic windows are fitted to the box
 * (not to the spheres) so every panel of a strip has the same scale.
 */
#include <math.h>
#include <string.h>

#include "internal.h"

static const double deg = GW_PI / 180.0;

gw_status gw_view_parse(const char *name, gw_view_kind *out)
{
  if (!strcmp(name, "side")) {
    *out = GW_VIEW_SIDE;
  } else if (!strcmp(name, "top")) {
    *out = GW_VIEW_TOP;
  } else if (!strcmp(name, "perspective")) {
    *out = GW_VIEW_PERSPECTIVE;
  } else {
    return gw_error(GW_ERR_ARG, "unknown view \"%s\" (valid: side, top, perspective)", name);
  }
  return GW_OK;
}

const char *gw_view_name(gw_view_kind v)
{
  return v == GW_VIEW_TOP ? "top" : v == GW_VIEW_PERSPECTIVE ? "perspective" : "side";
}

/* m = rows (r0, r1, r2) of a rotation followed by translation t, column-major */
static void set_view(double *m, const double r0[3], const double r1[3], const double r2[3],
                     const double t[3])
{
  memset(m, 0, 16 * sizeof *m);
  for (int j = 0; j < 3; j++) {
    m[4 * j + 0] = r0[j];
    m[4 * j + 1] = r1[j];
    m[4 * j + 2] = r2[j];
  }
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  m[15] = 1;
}

static void set_ortho(double *m, double l, double r, double b, double t, double n, double f)
{
  memset(m, 0, 16 * sizeof *m);
  m[0] = 2 / (r - l);
  m[5] = 2 / (t - b);
  m[10] = -2 / (f - n);
  m[12] = -(r + l) / (r - l);
  m[13] = -(t + b) / (t - b);
  m[14] = -(f + n) / (f - n);
  m[15] = 1;
}

static void set_perspective(double *m, double fovy, double aspect, double n, double f)
{
  double c = 1 / tan(fovy / 2);
  memset(m, 0, 16 * sizeof *m);
  m[0] = c / aspect;
  m[5] = c;
  m[10] = (f + n) / (n - f);
  m[11] = -1;
  m[14] = 2 * f * n / (n - f);
}

void gw_camera_eye(const gw_camera *cam, const double w[3], double e[3])
{
  const double *m = cam->view;
  for (int i = 0; i < 3; i++) {
    e[i] = m[i] * w[0] + m[4 + i] * w[1] + m[8 + i] * w[2] + m[12 + i];
  }
}

/* grow the window [x0,x1] x [y0,y1] to the image's aspect ratio: about its centre across,
 * and upwards only when the base is to stay on the bottom edge (side view) */
static void fit_aspect(gw_camera *cam, int w, int h, int keep_base)
{
  double ww = cam->x1 - cam->x0, wh = cam->y1 - cam->y0;
  double s = fmin(w / ww, h / wh);
  double cx = 0.5 * (cam->x0 + cam->x1), cy = 0.5 * (cam->y0 + cam->y1);
  cam->x0 = cx - 0.5 * w / s;
  cam->x1 = cx + 0.5 * w / s;
  cam->y0 = keep_base ? cam->y0 : cy - 0.5 * h / s;
  cam->y1 = cam->y0 + h / s;
  cam->px_per_unit = s;
}

static void setup_ortho(gw_camera *cam, const gw_render_params *p, const double lo[3],
                        const double hi[3])
{
  static const double zero[3] = {0, 0, 0};
  double r0[3] = {1, 0, 0}, r1[3], r2[3];
  int side = p->view == GW_VIEW_SIDE;
  double margin = 0.02 * fmax(hi[0] - lo[0], hi[side ? 2 : 1] - lo[side ? 2 : 1]);
  if (side) {
    memcpy(r1, (double[3]){0, 0, 1}, sizeof r1);
    memcpy(r2, (double[3]){0, -1, 0}, sizeof r2);
  } else {
    memcpy(r1, (double[3]){0, 1, 0}, sizeof r1);
    memcpy(r2, (double[3]){0, 0, 1}, sizeof r2);
  }
  set_view(cam->view, r0, r1, r2, zero);
  cam->ortho = 1;
  cam->x0 = lo[0] - margin;
  cam->x1 = hi[0] + margin;
  cam->y0 = (side ? lo[2] : lo[1]) - margin;
  cam->y1 = (side ? hi[2] : hi[1]) + margin;
  fit_aspect(cam, p->width, p->height, side);
  /* depth range: the eye z of every corner of the extent, with a little room */
  double zmin = side ? -hi[1] : lo[2], zmax = side ? -lo[1] : hi[2];
  cam->znear = -(zmax + 1);
  cam->zfar = -(zmin - 1);
  set_ortho(cam->proj, cam->x0, cam->x1, cam->y0, cam->y1, cam->znear, cam->zfar);
}

static void cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(double v[3])
{
  double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int i = 0; i < 3; i++) {
    v[i] /= l;
  }
}

static void setup_perspective(gw_camera *cam, const gw_render_params *p, const double lo[3],
                              const double hi[3])
{
  double target[3], half = 0;
  for (int i = 0; i < 3; i++) {
    target[i] = 0.5 * (lo[i] + hi[i]);
    half += 0.25 * (hi[i] - lo[i]) * (hi[i] - lo[i]);
  }
  half = sqrt(half);
  double fov = (p->fov > 1 && p->fov < 170 ? p->fov : 30) * deg;
  double aspect = (double)p->width / p->height;
  double fit = half / sin(0.5 * (aspect < 1 ? 2 * atan(aspect * tan(fov / 2)) : fov));
  double dist = p->distance > 0 ? p->distance : 1.02 * fit;
  double az = p->azimuth * deg, el = p->elevation * deg;
  double dir[3] = {sin(az) * cos(el), -cos(az) * cos(el), sin(el)};
  double f[3], s[3], u[3], up[3] = {0, 0, 1}, t[3];
  for (int i = 0; i < 3; i++) {
    cam->eye[i] = target[i] + dist * dir[i];
    f[i] = -dir[i];
  }
  cross(f, up, s);
  if (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] < 1e-12) { /* looking straight down */
    s[0] = 1;
    s[1] = s[2] = 0;
  }
  normalize(s);
  cross(s, f, u);
  double mf[3] = {-f[0], -f[1], -f[2]};
  for (int i = 0; i < 3; i++) {
    t[i] = 0;
  }
  set_view(cam->view, s, u, mf, t);
  double e[3];
  gw_camera_eye(cam, cam->eye, e);
  for (int i = 0; i < 3; i++) {
    cam->view[12 + i] = -e[i];
  }
  cam->ortho = 0;
  cam->znear = fmax(0.01 * dist, dist - half - 1);
  cam->zfar = dist + half + 1;
  set_perspective(cam->proj, fov, aspect, cam->znear, cam->zfar);
}

void gw_camera_setup(gw_camera *cam, const gw_render_params *p, const double lo[3],
                     const double hi[3])
{
  memset(cam, 0, sizeof *cam);
  if (p->view == GW_VIEW_PERSPECTIVE) {
    setup_perspective(cam, p, lo, hi);
  } else {
    setup_ortho(cam, p, lo, hi);
  }
}
