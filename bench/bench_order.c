/* bench/bench_order.c -- Voronoi cells with faces, then the Minkowski q'6 (and the 12-nearest
 * q6 for comparison), on random packings of N spheres, one core; and the voro++ command
 * line on the same packing when it is installed.
 *
 * usage: bench_order [N ...]   (default 10000 100000)
 * Times are the best of 3 runs up to N = 2 x 10^5, one run beyond.
 * Each N runs in a child process so its peak memory is its own.  The packing is random
 * sequential addition of hard unit spheres (phi about 0.30) in a bed half as high as wide,
 * written to a temporary extended XYZ file; our timings include reading it back, as the
 * voro++ run includes reading its own copy and writing faces (normals, areas, neighbours).
 * voro++ prints 6 significant digits, which bounds the agreement it can show here (the
 * 1e-8 volume check against its library is in tests/test_voronoi.c).  For the smallest N
 * two more tables give the error against run time for the starting halo and for the
 * relative face threshold.
 * Peak memory is given over the whole pipeline and, in the last column, after the cells
 * alone (before the bonds and q_lm).
 * Environment: GW_BENCH_SLAB=S sets the Voronoi slab_spheres (default the library's),
 * GW_BENCH_THREADS=T its threads (default 1: one core, as the targets are set),
 * GW_BENCH_NO_VORO=1 skips voro++ (for quick slab-size scans).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "gw_core.h"
#include "gw_order.h"

/* random sequential addition of n spheres at packing fraction about phi */
static gw_frame *make_packing(size_t n, double phi)
{
  double v = (double)n * GW_PI / 6.0 / phi, l = cbrt(2.0 * v), h = l / 2.0;
  gw_frame *f = gw_frame_alloc();
  gw_frame_reserve(f, n);
  f->box = (gw_box){l, l, h + 1.0, {1, 1, 0}};
  gw_cells *c = gw_cells_alloc(&f->box, 1.0);
  gw_cells_build(c, 0, f->pos);
  gw_nblist nl = {0};
  gw_rng *rng;
  gw_rng_alloc(NULL, 2024, &rng);
  size_t placed = 0;
  for (long trial = 0; placed < n && trial < 100L * (long)n; trial++) {
    double p[3] = {l * gw_rng_uniform(rng), l * gw_rng_uniform(rng),
                   0.5 + (h - 0.5) * gw_rng_uniform(rng)};
    gw_cells_query(c, p, 1.0, (size_t)-1, &nl);
    if (nl.n)
      continue;
    memcpy(f->pos + 3 * placed, p, sizeof p);
    f->id[placed] = (long long)placed;
    placed++;
    f->n = placed;
    gw_cells_append(c, placed, f->pos);
  }
  gw_nblist_free(&nl);
  gw_cells_free(c);
  gw_rng_free(rng);
  return f;
}

/* voro++'s cells, read back from its command-line output */
typedef struct voro_out {
  double *vol;  /* n volumes */
  gw_bonds *bw; /* area-weighted face bonds (walls left out) */
  gw_bonds *bu; /* unweighted face bonds (every face, voro++ has no threshold) */
} voro_out;

/* one line "%i %v %s %l %f %n": its faces appended as bonds of sphere id */
static int parse_voro_line(char *line, size_t n, voro_out *o, size_t *k, size_t *cap)
{
  char *tok = strtok(line, " \n");
  size_t id = tok ? strtoull(tok, NULL, 10) : n;
  double v = (tok = strtok(NULL, " \n")) ? strtod(tok, NULL) : NAN;
  int nf = (tok = strtok(NULL, " \n")) ? atoi(tok) : -1;
  if (id >= n || nf < 0 || nf > 200)
    return 0;
  double nrm[200][3], area[200], sum = 0.0;
  long nb[200];
  for (int a = 0; a < nf && (tok = strtok(NULL, " \n")); a++)
    sscanf(tok, "(%lf,%lf,%lf)", &nrm[a][0], &nrm[a][1], &nrm[a][2]);
  for (int a = 0; a < nf && (tok = strtok(NULL, " \n")); a++)
    area[a] = strtod(tok, NULL);
  for (int a = 0; a < nf && (tok = strtok(NULL, " \n")); a++)
    nb[a] = strtol(tok, NULL, 10);
  o->vol[id] = v;
  if (*k + (size_t)nf > *cap) {
    *cap = 2 * (*k + (size_t)nf);
    o->bw->dir = realloc(o->bw->dir, 3 * *cap * sizeof(double));
    o->bw->w = realloc(o->bw->w, *cap * sizeof(double));
    o->bu->dir = realloc(o->bu->dir, 3 * *cap * sizeof(double));
    o->bu->w = realloc(o->bu->w, *cap * sizeof(double));
  }
  // bonds of sphere id go in its own slot range, filled in id order below
  size_t k0 = *k;
  for (int a = 0; a < nf; a++) {
    if (nb[a] < 0)
      continue;
    memcpy(o->bw->dir + 3 * *k, nrm[a], sizeof nrm[a]);
    memcpy(o->bu->dir + 3 * *k, nrm[a], sizeof nrm[a]);
    o->bw->w[*k] = area[a];
    o->bu->w[*k] = 1.0;
    sum += area[a];
    (*k)++;
  }
  for (size_t a = k0; a < *k; a++)
    o->bw->w[a] /= sum;
  o->bw->start[id + 1] = o->bu->start[id + 1] = *k - k0;
  return 1;
}

/* bonds in voro++'s output order regrouped by sphere id (start holds counts on entry) */
static void regroup(gw_bonds *b, size_t n, const size_t *line_id, size_t nlines)
{
  size_t total = 0, *off = malloc((n + 1) * sizeof *off);
  for (size_t i = 0; i < n; i++)
    total += b->start[i + 1];
  double *dir = malloc(3 * (total + 1) * sizeof *dir);
  double *w = malloc((total + 1) * sizeof *w);
  off[0] = 0;
  for (size_t i = 0; i < n; i++)
    off[i + 1] = off[i] + b->start[i + 1];
  size_t src = 0;
  for (size_t L = 0; L < nlines; L++) {
    size_t id = line_id[L], m = b->start[id + 1];
    memcpy(dir + 3 * off[id], b->dir + 3 * src, 3 * m * sizeof *dir);
    memcpy(w + off[id], b->w + src, m * sizeof *w);
    src += m;
  }
  memcpy(b->start, off, (n + 1) * sizeof *off);
  free(b->dir);
  free(b->w);
  b->dir = dir;
  b->w = w;
  b->nb = calloc(total + 1, sizeof *b->nb);
  free(off);
}

/* run the voro++ command line on the packing and read its cells back; its time returned
 * (NaN when voro++ is not installed) */
static double run_voro(const char *dir, const gw_frame *f, double ztop, voro_out *o, int repeats)
{
  char in[512], cmd[1400], out[600];
  snprintf(in, sizeof in, "%s/pack.txt", dir);
  FILE *fp = fopen(in, "w");
  for (size_t i = 0; i < f->n; i++)
    fprintf(fp, "%zu %.17g %.17g %.17g\n", i, f->pos[3 * i], f->pos[3 * i + 1], f->pos[3 * i + 2]);
  fclose(fp);
  const char *skip = getenv("GW_BENCH_NO_VORO");
  if ((skip && *skip && *skip != '0') || system("command -v voro++ >/dev/null 2>&1") != 0) {
    remove(in);
    return NAN;
  }
  // the same cells as ours, with faces: normals, areas and neighbour ids
  snprintf(cmd, sizeof cmd,
           "voro++ -px -py -c '%%i %%v %%s %%l %%f %%n' 0 %.17g 0 %.17g 0 %.17g %s", f->box.lx,
           f->box.ly, ztop, in);
  double t = INFINITY;
  for (int rep = 0; rep < repeats; rep++) {
    double t0 = gw_clock();
    if (system(cmd) != 0)
      return NAN;
    t = fmin(t, gw_clock() - t0);
  }
  snprintf(out, sizeof out, "%s.vol", in);
  fp = fopen(out, "r");
  size_t n = f->n, k = 0, cap = 0, nlines = 0, *line_id = malloc(n * sizeof *line_id);
  o->bw = calloc(1, sizeof *o->bw);
  o->bu = calloc(1, sizeof *o->bu);
  o->bw->n = o->bu->n = n;
  o->bw->start = calloc(n + 1, sizeof(size_t));
  o->bu->start = calloc(n + 1, sizeof(size_t));
  char *line = NULL;
  size_t len = 0;
  while (fp && getline(&line, &len, fp) > 0) {
    size_t id = strtoull(line, NULL, 10);
    if (nlines < n && parse_voro_line(line, n, o, &k, &cap))
      line_id[nlines++] = id;
  }
  free(line);
  if (fp)
    fclose(fp);
  regroup(o->bw, n, line_id, nlines);
  regroup(o->bu, n, line_id, nlines);
  free(line_id);
  remove(out);
  remove(in);
  return t;
}

/* q6 of every sphere from bonds b into q (n) */
static void q6_of(const gw_bonds *b, double *q)
{
  int l6 = 6;
  gw_qlm *qlm;
  gw_qlm_compute(b, 1, &l6, &qlm);
  for (size_t i = 0; i < b->n; i++)
    q[i] = gw_qlm_ql(qlm, i);
  gw_qlm_free(qlm);
}

/* largest |a - b| over n values */
static double max_diff(size_t n, const double *a, const double *b)
{
  double m = 0.0;
  for (size_t i = 0; i < n; i++)
    m = fmax(m, fabs(a[i] - b[i]));
  return m;
}

/* q6 with bonds of mode from cells v into q */
static void q6_mode(const gw_frame *g, const gw_voronoi *v, gw_nbmode mode, double *q)
{
  gw_bond_params bp = gw_bond_params_default();
  bp.mode = mode;
  gw_bonds *b;
  gw_bonds_build(&bp, g, v, &b);
  q6_of(b, q);
  gw_bonds_free(b);
}

/* error against run time: the starting halo and the face threshold */
static void settings_tables(const gw_frame *g, const double *vref, const double *qw_ref,
                            const double *qu_ref)
{
  size_t n = g->n;
  double *q = malloc(n * sizeof *q), *vol = malloc(n * sizeof *vol);
  printf("\nN = %zu: starting halo (the halo is widened until every cell is exact)\n\n"
         "| halo | cells s | widenings | final halo side/base/top | volume-sum rel err "
         "| max rel dV vs voro++ | max dq'6 vs voro++ |\n|---|---|---|---|---|---|---|\n",
         n);
  const double halos[] = {0.5, 1.0, 2.0, 4.0};
  for (int k = 0; k < 4; k++) {
    gw_voronoi_params vp = gw_voronoi_params_default();
    vp.halo = halos[k];
    gw_voronoi *v;
    double t0 = gw_clock();
    gw_voronoi_compute(&vp, g, &v);
    double t = gw_clock() - t0, sum = 0.0, dv = 0.0;
    for (size_t i = 0; i < n; i++) {
      sum += v->volume[i];
      dv = fmax(dv, fabs(v->volume[i] - vref[i]) / v->volume[i]);
    }
    q6_mode(g, v, GW_NB_VORONOI_WEIGHTED, q);
    double box = v->lx * v->ly * v->ztop;
    printf("| %g | %.3f | %d | %.2f/%.2f/%.2f | %.1e | %.1e | %.1e |\n", halos[k], t, v->widenings,
           v->halo[0], v->halo[1], v->halo[2], fabs(sum - box) / box, dv, max_diff(n, q, qw_ref));
    gw_voronoi_free(v);
  }
  printf("\nN = %zu: relative face threshold (unweighted Voronoi neighbours; voro++ keeps "
         "every face)\n\n| threshold | faces/cell | <q6> unweighted | max dq6 vs voro++ "
         "| <q'6> | max dq'6 vs voro++ |\n|---|---|---|---|---|---|\n",
         n);
  const double thr[] = {0.0, 1e-8, 1e-6, 1e-4, 1e-2};
  double *qw = malloc(n * sizeof *qw);
  for (int k = 0; k < 5; k++) {
    gw_voronoi_params vp = gw_voronoi_params_default();
    vp.face_threshold = thr[k];
    gw_voronoi *v;
    gw_voronoi_compute(&vp, g, &v);
    q6_mode(g, v, GW_NB_VORONOI, q);
    q6_mode(g, v, GW_NB_VORONOI_WEIGHTED, qw);
    double faces = 0.0, mq = 0.0, mw = 0.0;
    for (size_t i = 0; i < n; i++) {
      faces += v->nface[i];
      mq += q[i];
      mw += qw[i];
    }
    printf("| %g | %.2f | %.5f | %.1e | %.5f | %.1e |\n", thr[k], faces / (double)n, mq / (double)n,
           max_diff(n, q, qu_ref), mw / (double)n, max_diff(n, qw, qw_ref));
    gw_voronoi_free(v);
  }
  free(q);
  free(qw);
  free(vol);
}

/* peak resident memory of this process in bytes */
static double peak_rss(void)
{
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return (double)ru.ru_maxrss * 1024.0;
}

/* read the file, compute the cells, then the Minkowski q'6: times of the three into t,
 * the peak resident memory after the cells into *rss_cells */
static void pipeline(const char *path, gw_frame **g, gw_voronoi **v, double t[3], double *rss_cells)
{
  double t0 = gw_clock();
  gw_reader *r;
  *g = gw_frame_alloc();
  gw_reader_open(path, NULL, &r);
  gw_reader_next(r, *g);
  gw_reader_close(r);
  double t1 = gw_clock();
  gw_voronoi_params vp = gw_voronoi_params_default();
  const char *slab = getenv("GW_BENCH_SLAB");
  if (slab && *slab)
    vp.slab_spheres = strtol(slab, NULL, 10);
  const char *threads = getenv("GW_BENCH_THREADS");
  if (threads && *threads)
    vp.threads = (int)strtol(threads, NULL, 10);
  if (gw_voronoi_compute(&vp, *g, v) != GW_OK) {
    fprintf(stderr, "voronoi failed: %s\n", gw_error_message());
    exit(1);
  }
  double t2 = gw_clock();
  *rss_cells = peak_rss();
  gw_bond_params bp = gw_bond_params_default();
  bp.mode = GW_NB_VORONOI_WEIGHTED;
  gw_bonds *b;
  gw_qlm *q;
  int l6 = 6;
  gw_bonds_build(&bp, *g, *v, &b);
  gw_qlm_compute(b, 1, &l6, &q);
  double t3 = gw_clock();
  gw_qlm_free(q);
  gw_bonds_free(b);
  t[0] = t1 - t0;
  t[1] = t2 - t1;
  t[2] = t3 - t2;
}

static void bench_one(size_t n)
{
  int repeats = n <= 200000 ? 3 : 1;
  char dir[400], path[600];
  const char *tmpdir = getenv("TMPDIR");
  snprintf(dir, sizeof dir, "%s/gw_bench_order.XXXXXX", tmpdir && *tmpdir ? tmpdir : "/tmp");
  if (!mkdtemp(dir))
    return;
  snprintf(path, sizeof path, "%s/pack.xyz", dir);
  gw_frame *f = make_packing(n, 0.30);
  FILE *fp = fopen(path, "w");
  gw_xyz_write(fp, f);
  fclose(fp);
  double rss0 = peak_rss(), rss1 = 0.0, rssc = 0.0, best[3] = {INFINITY, INFINITY, INFINITY};
  gw_frame *g = NULL;
  gw_voronoi *v = NULL;
  // the best of a few runs: the machine is shared, and the least disturbed run is the
  // best estimate of the cost
  for (int rep = 0; rep < repeats; rep++) {
    gw_frame_free(g);
    gw_voronoi_free(v);
    double t[3], rc;
    pipeline(path, &g, &v, t, &rc);
    if (rep == 0) {
      rss1 = peak_rss();
      rssc = rc;
    }
    for (int k = 0; k < 3; k++)
      best[k] = fmin(best[k], t[k]);
  }
  double t0 = 0.0, t1 = best[0], t2 = t1 + best[1], t3 = t2 + best[2];

  double vsum = 0.0, faces = 0.0;
  for (size_t i = 0; i < g->n; i++) {
    vsum += v->volume[i];
    faces += v->face_start[i + 1] - v->face_start[i];
  }
  double box = v->lx * v->ly * v->ztop;
  // the 12 nearest need no cells: the default mode's cost, for comparison
  double t4 = gw_clock();
  gw_bond_params bp = gw_bond_params_default();
  gw_bonds *b;
  gw_qlm *q;
  int l6 = 6;
  gw_bonds_build(&bp, g, NULL, &b);
  gw_qlm_compute(b, 1, &l6, &q);
  double t5 = gw_clock();
  gw_qlm_free(q);
  gw_bonds_free(b);

  double *vol = malloc(n * sizeof *vol), worst = 0.0, dq = NAN;
  for (size_t i = 0; i < n; i++)
    vol[i] = NAN;
  voro_out vo = {vol, NULL, NULL};
  double tv = run_voro(dir, f, v->ztop, &vo, repeats);
  double *qw = malloc(n * sizeof *qw), *qref = malloc(n * sizeof *qref);
  double *quref = malloc(n * sizeof *quref);
  for (size_t i = 0; isfinite(tv) && i < n; i++)
    worst = fmax(worst, fabs(vol[i] - v->volume[i]) / v->volume[i]);
  if (isfinite(tv)) {
    q6_mode(g, v, GW_NB_VORONOI_WEIGHTED, qw);
    q6_of(vo.bw, qref);
    q6_of(vo.bu, quref);
    dq = max_diff(n, qw, qref);
  }
  printf("| %zu | %.3f | %.3f | %.3f | %.3f | %.3f | %.1e | %.1f | %.0f | %.3f | %.2f | %.1e "
         "| %.1e | %.0f |\n",
         n, t1 - t0, t2 - t1, t3 - t2, t3 - t0, t5 - t4, fabs(vsum - box) / box, faces / (double)n,
         (rss1 - rss0) / (double)n, tv, tv / (t3 - t0), worst, dq, (rssc - rss0) / (double)n);
  fflush(stdout);
  if (isfinite(tv) && n <= 20000)
    settings_tables(g, vol, qref, quref);
  gw_bonds_free(vo.bw);
  gw_bonds_free(vo.bu);
  free(qw);
  free(qref);
  free(quref);
  free(vol);
  gw_voronoi_free(v);
  gw_frame_free(g);
  gw_frame_free(f);
  remove(path);
  rmdir(dir);
}

int main(int argc, char **argv)
{
  size_t def[2] = {10000, 100000};
  int nn = argc > 1 ? argc - 1 : 2;
  printf("| N | read s | cells s | q'6 s | read+cells+q'6 s | 12nn q6 s | volume-sum rel err "
         "| faces/cell | peak B/sphere | voro++ CLI s | speed-up | max rel dV vs voro++ "
         "| max dq'6 vs voro++ | peak after cells B/sphere |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  fflush(stdout);
  for (int k = 0; k < nn; k++) {
    size_t n = argc > 1 ? (size_t)strtoull(argv[k + 1], NULL, 10) : def[k];
    pid_t pid = fork();
    if (pid == 0) {
      bench_one(n);
      fflush(stdout);
      _exit(0);
    }
    int status;
    waitpid(pid, &status, 0);
  }
  return 0;
}
