/* bench/bench_render.c -- the renderer's speed and image error.
 *
 * usage: bench_render [--quick] [--no-peers] [--peers-only] [--error-only] [--keep]
 *                     [--granwave PATH]
 * (--quick stops at 10^5 spheres; --keep leaves the scene files and images in /tmp;
 * --peers-only runs section 3 alone, for the warm column of bench/render_cold.sh;
 * --error-only runs section 4 alone)
 *
 * 1. time per 800 x 1600 panel against N, for random spheres at the density of
 *    docs/RENDERING.md, 'Benchmark scenes' (1300 in 13 x 13 x 30) and for packed
 *    beds (jittered fcc with vacancies), at plain settings (aa 1, no AO, no
 *    outlines) and at the default quality (aa 2, AO, outlines), with culling on
 *    and off;
 * 2. time against visible spheres: one bed of 10^5 spheres seen through slabs of
 *    growing depth, so N stays fixed while the visible count changes;
 * 3. Debian's povray and tachyon on the same frames, sizes and view: the bench
 *    writes their scene files from the same positions and colours and runs them;
 * 4. error against run time: the mean absolute difference per channel (0..255)
 *    from a reference at aa 4 with AO, for aa 1..4 with AO on and off;
 * 5. the nine-panel Fig. 5 strip from a synthetic annealing trajectory file,
 *    in-process (context, scene, frame selection, reading, drawing, PNG) and, with
 *    --granwave, as a whole `granwave render strip` process.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gw_core.h"
#include "gw_render.h"
#include "bench_util.h"
#include "scene.h"

static int quick = 0;

typedef struct spheres {
  gw_box box;
  size_t n;
  double *pos; /* n x 3 */
  float *rgb;  /* n x 3, by height */
} spheres;

static unsigned long long lcg = 88172645463325252ULL;

static double uniform(void)
{
  lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(lcg >> 11) * 0x1.0p-53;
}

static void colour_by_height(spheres *s)
{
  double top = 0;
  for (size_t i = 0; i < s->n; i++) {
    top = fmax(top, s->pos[3 * i + 2]);
  }
  double *v = malloc(s->n * sizeof *v);
  for (size_t i = 0; i < s->n; i++) {
    v[i] = s->pos[3 * i + 2];
  }
  s->rgb = malloc(s->n * 3 * sizeof *s->rgb);
  gw_cmap_apply(GW_CMAP_VIRIDIS, NULL, 0.5, top, s->n, v, s->rgb);
  free(v);
}

/* n random (overlapping) spheres at 0.2564 per unit volume in an L x L x 2.31 L box */
static spheres make_random(size_t n)
{
  spheres s;
  double l = cbrt(n / 0.25641 / 2.3077);
  s.box = (gw_box){l, l, 2.3077 * l, {1, 1, 0}};
  s.n = n;
  s.pos = malloc(n * 3 * sizeof *s.pos);
  for (size_t i = 0; i < n; i++) {
    s.pos[3 * i] = l * uniform();
    s.pos[3 * i + 1] = l * uniform();
    s.pos[3 * i + 2] = 0.5 + (2.3077 * l - 1) * uniform();
  }
  colour_by_height(&s);
  return s;
}

/* a packed bed of about n spheres: close-packed layers stacked ABC in a box of aspect
 * 10 : 8.66 : 13 layers (the paper's bed shape), jittered by 0.03, 3% vacancies */
static spheres make_bed(size_t n)
{
  spheres s;
  int nx = (int)fmax(2, round(cbrt(n / 1.3) * 1.0)), ny = nx % 2 ? nx + 1 : nx;
  int nl = (int)ceil((double)n / ((double)nx * ny));
  s.box = (gw_box){nx, ny * 0.8660254037844386, nl + 1.0, {1, 1, 0}};
  s.pos = malloc((size_t)nx * ny * nl * 3 * sizeof *s.pos);
  s.n = 0;
  static const double shift[3][2] = {
      {0, 0}, {0.5, 0.28867513459481287}, {1.0, 0.57735026918962573}};
  for (int l = 0; l < nl; l++) {
    for (int j = 0; j < ny; j++) {
      for (int i = 0; i < nx && s.n < n; i++) {
        if (uniform() < 0.03) {
          continue;
        }
        double *p = s.pos + 3 * s.n++;
        p[0] = fmod(i + 0.5 * (j % 2) + shift[l % 3][0] + 0.03 * (uniform() - 0.5) + nx, nx);
        p[1] = fmod(j * 0.8660254037844386 + shift[l % 3][1] + 0.03 * (uniform() - 0.5) + s.box.ly,
                    s.box.ly);
        p[2] = 0.5 + l * 0.816496580927726 + 0.03 * uniform();
      }
    }
  }
  colour_by_height(&s);
  return s;
}

static void free_spheres(spheres *s)
{
  free(s->pos);
  free(s->rgb);
}

static void plain(gw_render_params *p)
{
  gw_render_params_default(p);
  p->width = 800;
  p->height = 1600;
  p->aa = 1;
  p->ao = 0;
  p->outline = 0;
}

static void quality(gw_render_params *p)
{
  gw_render_params_default(p);
  p->width = 800;
  p->height = 1600;
}

/* median time of reps renders after one warm-up; stats of the last */
static double time_render(gw_renderer *r, const gw_render_params *p, const spheres *s, int reps,
                          gw_render_stats *st, gw_image *keep)
{
  double t[9];
  gw_image img;
  reps = reps > 9 ? 9 : reps;
  for (int k = -1; k < reps; k++) {
    double t0 = gw_clock();
    if (gw_render_spheres(r, p, &s->box, s->n, s->pos, s->rgb, &img) != GW_OK) {
      fprintf(stderr, "bench_render: %s\n", gw_error_message());
      exit(1);
    }
    if (k >= 0) {
      t[k] = gw_clock() - t0;
    }
    if (keep && k == reps - 1) {
      *keep = img;
    } else {
      gw_image_free(&img);
    }
  }
  *st = *gw_renderer_stats(r);
  qsort(t, (size_t)reps, sizeof *t, bench_cmp);
  return t[reps / 2];
}

static void section_n(gw_renderer *r)
{
  printf("\n### time per 800 x 1600 panel against N (side view; median of repeats)\n\n");
  printf("| scene | N | settings | cull | drawn | cull s | AO s | GL s | total s |\n");
  printf("|---|---|---|---|---|---|---|---|---|\n");
  size_t ns[] = {1300, 10000, 100000, 1000000};
  int nn = quick ? 3 : 4;
  for (int kind = 0; kind < 2; kind++) {
    for (int k = 0; k < nn; k++) {
      spheres s = kind ? make_bed(ns[k]) : make_random(ns[k]);
      for (int q = 0; q < 2; q++) {
        for (int cull = 1; cull >= 0; cull--) {
          if (!cull && ns[k] > 100000 && q) {
            continue; /* the slowest cell, and it shows nothing new */
          }
          gw_render_params p;
          q ? quality(&p) : plain(&p);
          p.cull = cull;
          gw_render_stats st;
          double t = time_render(r, &p, &s, ns[k] >= 1000000 ? 3 : 5, &st, NULL);
          printf("| %s | %zu | %s | %s | %zu | %.3f | %.3f | %.3f | %.3f |\n",
                 kind ? "bed" : "random", s.n, q ? "aa 2, AO, outlines" : "plain (aa 1)",
                 cull ? "on" : "off", st.n_drawn, st.t_cull, st.t_ao, st.t_gl, t);
          fflush(stdout);
        }
      }
      free_spheres(&s);
    }
  }
}

static void section_visible(gw_renderer *r)
{
  printf("\n### time against visible spheres: one bed, N fixed, slabs of growing depth\n\n");
  printf("| N | slab depth | kept | drawn | total s (plain) | total s (aa 2, AO) |\n");
  printf("|---|---|---|---|---|---|\n");
  spheres s = make_bed(100000);
  double depths[] = {1, 2, 4, 8, 16, 0};
  for (int k = 0; k < 6; k++) {
    gw_render_params p, q;
    plain(&p);
    quality(&q);
    p.slab = q.slab = depths[k] > 0;
    p.slab_lo = q.slab_lo = 0;
    p.slab_hi = q.slab_hi = depths[k];
    gw_render_stats st, st2;
    double t1 = time_render(r, &p, &s, 5, &st, NULL);
    double t2 = time_render(r, &q, &s, 3, &st2, NULL);
    char depth[32];
    snprintf(depth, sizeof depth, depths[k] > 0 ? "%.0f" : "all (%.1f)",
             depths[k] > 0 ? depths[k] : s.box.ly);
    printf("| %zu | %s | %zu | %zu | %.3f | %.3f |\n", s.n, depth, st.n_kept, st.n_drawn, t1, t2);
    fflush(stdout);
  }
  /* culling off, every sphere sent to GL, for scale */
  gw_render_params p;
  plain(&p);
  p.cull = 0;
  gw_render_stats st;
  double t = time_render(r, &p, &s, 3, &st, NULL);
  printf("| %zu | all, culling off | %zu | %zu | %.3f | |\n", s.n, st.n_kept, st.n_drawn, t);
  free_spheres(&s);
}

/* ----------------------------------------------------------------- peers */

/* the side view's world window, as gw_render frames it (for the peers' cameras) */
static void window_of(gw_renderer *r, const spheres *s, const gw_render_params *p, double w[4])
{
  gw_render_stats st;
  gw_render_params q = *p;
  q.width = 80;
  q.height = 160;
  q.aa = 1;
  gw_image img;
  if (gw_render_spheres(r, &q, &s->box, s->n, s->pos, s->rgb, &img) == GW_OK) {
    gw_image_free(&img);
  }
  st = *gw_renderer_stats(r);
  memcpy(w, st.window, sizeof st.window);
}

/* colour bin (of 64) of sphere i */
static int bin(const spheres *s, size_t i, float bins[64][3])
{
  int best = 0;
  double bd = 1e9;
  for (int k = 0; k < 64; k++) {
    double d = fabs(bins[k][0] - s->rgb[3 * i]) + fabs(bins[k][1] - s->rgb[3 * i + 1]) +
               fabs(bins[k][2] - s->rgb[3 * i + 2]);
    if (d < bd) {
      bd = d;
      best = k;
    }
  }
  return best;
}

static void write_peers(const spheres *s, const double w[4], const char *pov, const char *dat)
{
  float bins[64][3];
  for (int k = 0; k < 64; k++) {
    gw_cmap_eval(GW_CMAP_VIRIDIS, k / 63.0, bins[k]);
  }
  double cx = 0.5 * (w[0] + w[1]), cz = 0.5 * (w[2] + w[3]), ww = w[1] - w[0], wh = w[3] - w[2];
  FILE *a = fopen(pov, "w"), *b = fopen(dat, "w");
  fprintf(a,
          "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\nbackground { color rgb <1,1,1> }\n"
          "camera { orthographic location <%g,-10,%g> sky <0,0,1> up <0,0,%g> right <%g,0,0> "
          "look_at <%g,0,%g> }\n"
          "light_source { <%g,-1000,%g> color rgb 1 parallel point_at <%g,0,%g> }\n",
          cx, cz, wh, ww, cx, cz, cx - 400, cz + 600, cx, cz);
  fprintf(b,
          "BEGIN_SCENE\n  RESOLUTION 800 1600\nCAMERA\n  PROJECTION ORTHOGRAPHIC\n  ZOOM %g\n"
          "  ASPECTRATIO 1.0\n  ANTIALIASING 0\n  RAYDEPTH 4\n  CENTER %g -10 %g\n"
          "  VIEWDIR 0 1 0\n  UPDIR 0 0 1\nEND_CAMERA\nBACKGROUND 1 1 1\n"
          "DIRECTIONAL_LIGHT DIRECTION 0.4 1 -0.6 COLOR 1 1 1\n",
          1 / wh, cx, cz);
  for (int k = 0; k < 64; k++) {
    fprintf(a,
            "#declare T%d = texture { pigment { color rgb <%.4f,%.4f,%.4f> } "
            "finish { ambient 0.25 diffuse 0.7 specular 0.3 } }\n",
            k, bins[k][0], bins[k][1], bins[k][2]);
    fprintf(b,
            "TEXDEF t%d AMBIENT 0.25 DIFFUSE 0.7 SPECULAR 0.0 OPACITY 1.0 PHONG PLASTIC 0.3 "
            "PHONG_SIZE 40 COLOR %.4f %.4f %.4f TEXFUNC 0\n",
            k, bins[k][0], bins[k][1], bins[k][2]);
  }
  for (size_t i = 0; i < s->n; i++) {
    double x = s->pos[3 * i], y = s->pos[3 * i + 1], z = s->pos[3 * i + 2];
    int t = bin(s, i, bins);
    fprintf(a, "sphere { <%.5f,%.5f,%.5f>, 0.5 texture { T%d } }\n", x, y, z, t);
    fprintf(b, "SPHERE CENTER %.5f %.5f %.5f RAD 0.5 t%d\n", x, y, z, t);
  }
  fprintf(b, "END_SCENE\n");
  fclose(a);
  fclose(b);
}

static double run_cmd(const char *cmd)
{
  double t0 = gw_clock();
  int rc = system(cmd);
  double t = gw_clock() - t0;
  return rc == 0 ? t : -1;
}

static void section_peers(gw_renderer *r, const char *tmp)
{
  if (system("command -v povray >/dev/null 2>&1 && command -v tachyon >/dev/null 2>&1") != 0) {
    printf("\n(povray or tachyon not installed: peers skipped)\n");
    return;
  }
  printf("\n### against POV-Ray and Tachyon: same frame, 800 x 1600, orthographic side view\n\n");
  printf("Peers are whole processes (parse + build + trace + PNG); granwave is one panel in a "
         "warm renderer, then render + PNG write.\n\n");
  printf(
      "| scene | N | granwave plain | granwave plain + PNG | granwave aa 2 + AO | Tachyon plain | "
      "Tachyon AO 16 | POV-Ray plain |\n|---|---|---|---|---|---|---|---|\n");
  size_t ns[] = {1300, 1000000};
  int nn = quick ? 1 : 2;
  for (int kind = 0; kind < 2; kind++) {
    for (int k = 0; k < nn; k++) {
      spheres s = kind ? make_bed(ns[k]) : make_random(ns[k]);
      gw_render_params p, q;
      plain(&p);
      quality(&q);
      gw_render_stats st;
      gw_image img;
      double tg = time_render(r, &p, &s, 3, &st, &img);
      char png[4200], pov[4200], dat[4200], cmd[13000];
      snprintf(png, sizeof png, "%s/granwave.png", tmp);
      double t0 = gw_clock();
      gw_png_write(png, &img, NULL, 0);
      double tpng = gw_clock() - t0;
      gw_image_free(&img);
      double tq = time_render(r, &q, &s, 3, &st, NULL);
      double w[4];
      window_of(r, &s, &p, w);
      snprintf(pov, sizeof pov, "%s/scene.pov", tmp);
      snprintf(dat, sizeof dat, "%s/scene.dat", tmp);
      write_peers(&s, w, pov, dat);
      snprintf(cmd, sizeof cmd, "tachyon %s -mediumshade -format PNG -o %s/t.png >/dev/null 2>&1",
               dat, tmp);
      double tt = run_cmd(cmd);
      snprintf(cmd, sizeof cmd,
               "tachyon %s -auto_skylight 0.7 -skylight_samples 16 -format PNG "
               "-o %s/tao.png >/dev/null 2>&1",
               dat, tmp);
      double tao = run_cmd(cmd);
      snprintf(cmd, sizeof cmd, "povray +I%s +O%s/p.png +W800 +H1600 -D +FN -A -GA >/dev/null 2>&1",
               pov, tmp);
      double tp = run_cmd(cmd);
      printf("| %s | %zu | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f |\n", kind ? "bed" : "random",
             s.n, tg, tg + tpng, tq, tt, tao, tp);
      fflush(stdout);
      free_spheres(&s);
    }
  }
}

/* ---------------------------------------------------- error against run time */

static void section_error(gw_renderer *r)
{
  printf("\n### error against run time: 1300-sphere bed, 800 x 1600, against aa 4 + AO\n\n");
  printf("| aa | AO | MAD per channel (0..255) | total s |\n|---|---|---|---|\n");
  spheres s = make_bed(1300);
  gw_render_params p;
  quality(&p);
  p.aa = 4;
  gw_render_stats st;
  gw_image ref;
  time_render(r, &p, &s, 3, &st, &ref);
  for (int ao = 1; ao >= 0; ao--) {
    for (int aa = 1; aa <= 4; aa++) {
      quality(&p);
      p.aa = aa;
      p.ao = ao;
      gw_image img;
      double t = time_render(r, &p, &s, 3, &st, &img);
      printf("| %d | %s | %.3f | %.3f |\n", aa, ao ? "on" : "off", gw_image_mad(&img, &ref), t);
      gw_image_free(&img);
    }
  }
  gw_image_free(&ref);
  free_spheres(&s);
}

/* ------------------------------------------------------------- Fig. 5 strip */

/* an annealing trajectory of 1300-sphere beds, 0.05 -> 1 -> 0.05 -> 1 at dA = 0.002 per
 * shake, one frame every 5 shakes (285 frames, about 27 MB) */
static void write_anneal(const char *path)
{
  spheres s = make_bed(1300);
  gw_frame *f = gw_frame_alloc();
  gw_frame_resize(f, s.n);
  f->box = s.box;
  f->box.lz = 20;
  FILE *fp = fopen(path, "w");
  for (int shake = 0; shake <= 1425; shake += 5) {
    int leg = shake < 475 ? 0 : shake < 950 ? 1 : 2;
    double a = leg == 1 ? 1.0 - 0.002 * (shake - 475) : 0.05 + 0.002 * (shake - (leg ? 950 : 0));
    for (size_t i = 0; i < s.n; i++) {
      for (int c = 0; c < 3; c++) {
        f->pos[3 * i + c] = s.pos[3 * i + c] + (c == 2 ? 0.2 * a * uniform() : 0);
      }
    }
    f->meta.set = GW_META_SHAKE | GW_META_A | GW_META_BRANCH | GW_META_RAMP;
    f->meta.shake = shake;
    f->meta.amplitude = round(a * 1000) / 1000;
    snprintf(f->meta.branch, sizeof f->meta.branch, "%s", leg ? "reversible" : "irreversible");
    snprintf(f->meta.ramp, sizeof f->meta.ramp, "%s", leg == 1 ? "down" : "up");
    gw_xyz_write(fp, f);
  }
  fclose(fp);
  gw_frame_free(f);
  free_spheres(&s);
}

static void section_strip(const char *tmp, const char *granwave)
{
  char traj[4200], scene[4200], png[4200], cmd[13000];
  snprintf(traj, sizeof traj, "%s/anneal.xyz", tmp);
  snprintf(scene, sizeof scene, "%s/fig5.ini", tmp);
  snprintf(png, sizeof png, "%s/fig5.png", tmp);
  write_anneal(traj);
  FILE *fp = fopen(scene, "w");
  fprintf(fp,
          "[scene]\ninput = anneal.xyz\ncolor = z\nwidth = 200\nheight = 400\ncolumns = 9\n"
          "tol = 0.005\ntitle = irreversible (a-c), reversible down (d-f), reversible up (g-i)\n");
  const char *br[9] = {"irreversible", "irreversible", "irreversible", "reversible", "reversible",
                       "reversible",   "reversible",   "reversible",   "reversible"};
  const char *rp[9] = {"up", "up", "up", "down", "down", "down", "up", "up", "up"};
  double a[9] = {0.3, 0.6, 0.9, 0.8, 0.5, 0.2, 0.15, 0.45, 0.75};
  for (int k = 0; k < 9; k++) {
    fprintf(fp, "\n[panel]\nbranch = %s\nramp = %s\namplitude = %g\nlabel = (%c) A = %g\n", br[k],
            rp[k], a[k], 'a' + k, a[k]);
  }
  fclose(fp);
  printf("\n### Fig. 5 strip: nine 200 x 400 panels (aa 2, AO, outlines) from a 285-frame "
         "trajectory of 1300 spheres\n\n");
  double t0 = gw_clock();
  gw_renderer *r;
  gw_scene s;
  gw_image img;
  int ok = gw_renderer_alloc(GW_BACKEND_OSMESA, &r) == GW_OK;
  double t_ctx = gw_clock() - t0;
  ok = ok && gw_scene_load(scene, &s) == GW_OK;
  ok = ok && gw_scene_read(&s) == GW_OK;
  ok = ok && gw_scene_render(r, &s, &img) == GW_OK;
  double t_strip = gw_clock() - t0 - t_ctx;
  ok = ok && gw_png_write(png, &img, NULL, 0) == GW_OK;
  double t_all = gw_clock() - t0;
  if (!ok) {
    printf("failed: %s\n", gw_error_message());
    return;
  }
  printf("| step | s |\n|---|---|\n| context + shaders | %.3f |\n"
         "| scene, selection, reading, 9 panels, layout | %.3f |\n| in-process total with PNG | "
         "%.3f |\n",
         t_ctx, t_strip, t_all);
  gw_image_free(&img);
  gw_scene_free(&s);
  gw_renderer_free(r);
  if (granwave) {
    snprintf(cmd, sizeof cmd, "%s render strip --scene %s -o %s -q", granwave, scene, png);
    double best = 1e9;
    for (int k = 0; k < 3; k++) {
      double t = run_cmd(cmd);
      best = t >= 0 && t < best ? t : best;
    }
    printf("| whole `granwave render strip` process (best of 3) | %.3f |\n", best);
  }
}

int main(int argc, char **argv)
{
  const char *granwave = NULL;
  int peers = 1, keep = 0, only_peers = 0, only_error = 0;
  for (int k = 1; k < argc; k++) {
    if (!strcmp(argv[k], "--quick")) {
      quick = 1;
    } else if (!strcmp(argv[k], "--no-peers")) {
      peers = 0;
    } else if (!strcmp(argv[k], "--peers-only")) {
      only_peers = 1;
    } else if (!strcmp(argv[k], "--error-only")) {
      only_error = 1;
    } else if (!strcmp(argv[k], "--keep")) {
      keep = 1;
    } else if (!strcmp(argv[k], "--granwave") && k + 1 < argc) {
      granwave = argv[++k];
    } else {
      fprintf(stderr, "usage: bench_render [--quick] [--no-peers] [--peers-only] [--error-only] "
                      "[--keep] [--granwave PATH]\n");
      return 2;
    }
  }
  char tmp[512];
  const char *tmpdir = getenv("TMPDIR");
  snprintf(tmp, sizeof tmp, "%s/bench_render.XXXXXX", tmpdir && *tmpdir ? tmpdir : "/tmp");
  if (!mkdtemp(tmp)) {
    perror("mkdtemp");
    return 1;
  }
  gw_renderer *r;
  if (gw_renderer_alloc(GW_BACKEND_OSMESA, &r) != GW_OK) {
    fprintf(stderr, "bench_render: %s\n", gw_error_message());
    return 1;
  }
  printf("renderer: %s\n", gw_renderer_describe(r));
  if (only_error) { /* the image error alone: after a change to antialiasing or shading */
    section_error(r);
    gw_renderer_free(r);
    return rmdir(tmp) == 0 ? 0 : 1;
  }
  if (!only_peers) {
    section_n(r);
    section_visible(r);
    section_error(r);
  }
  if (peers) {
    section_peers(r, tmp);
  }
  gw_renderer_free(r);
  if (!only_peers) {
    section_strip(tmp, granwave);
  }
  if (keep) {
    printf("\nscene files and images kept in %s\n", tmp);
    return 0;
  }
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
  return system(cmd) == 0 ? 0 : 1;
}
