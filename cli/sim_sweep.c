/* cli/sim_sweep.c -- granwave sim sweep shake|anneal: a grid of runs in one command.
 *
 * A sweep is a grid of points -- beds (each its N and box) times the values of one
 * parameter (an amplitude of constant shaking, or a ramp step of annealing) -- times R
 * realizations.  The beds are input files (--in LIST), or deposited by the sweep first
 * (--n LIST times --box LIST): every (bed, realization) a deposit task dealt over the ranks
 * and threads as below, joined into PREFIX_<name>_bed.xyz -- the bytes of `sim deposit` --
 * and read back by every rank, as `sim shake --in` reads its bed.  Each (point, realization)
 * is one task.  The tasks are ordered largest first (spheres times shakes) and dealt to
 * the ranks by the longest-processing-time rule, every rank computing the same deal, so no
 * rank waits on another to learn its work; a rank runs its tasks on its threads in that
 * order.
 * Every task writes its own part files (OUT.rR.part, as a checkpointed ensemble does; the
 * ranks must see one file system, as on a cluster), and when all are done rank 0 joins each
 * point's parts into PREFIX_<point>.xyz and .csv -- the bytes `granwave sim shake|anneal`
 * writes for that point with the same seed -- and lists the points in PREFIX.csv.  With
 * --checkpoint CK each task checkpoints to CK_<point>.rR, and --resume CK reruns only the
 * tasks that did not finish.
 */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ranks.h"
#include "sim_run.h"

typedef struct point {
  sim_cli c; /* the run of this point: its beds, schedule, outputs and log */
  const sim_bedset *set;
  char label[160];                 /* "A0.2", "step0.002"; with several beds "bed1300_A0.2" */
  char *out, *log, *ckpt, *resume; /* owned */
} point;

typedef struct task {
  int point;
  long long r;
  double cost; /* spheres times shakes: what a task takes, up to a constant */
} task;

typedef struct sweep_job {
  point *pts;
  task *mine; /* this rank's tasks, largest first */
  long long nmine;
} sweep_job;

static gw_status sweep_task(long long k, FILE *traj, FILE *log, void *ctx)
{
  sweep_job *j = ctx;
  const task *t = &j->mine[k];
  return gw_sim_cli_run_part(t->r, traj, log, &j->pts[t->point].c);
}

static void sweep_name(void *ctx, long long k, char *buf, size_t size)
{
  const sweep_job *j = ctx;
  const task *t = &j->mine[k];
  snprintf(buf, size, "point %s, realization %lld", j->pts[t->point].label, t->r);
}

/* Largest first; ties in point, then realization order, so every rank sorts alike. */
static int by_cost(const void *a, const void *b)
{
  const task *x = a, *y = b;
  if (x->cost != y->cost) {
    return x->cost > y->cost ? -1 : 1;
  }
  if (x->point != y->point) {
    return x->point < y->point ? -1 : 1;
  }
  return x->r < y->r ? -1 : x->r > y->r;
}

/* path with ext appended: NULL (out of memory) is caught by the caller */
static char *with_ext(const char *prefix, const char *label, const char *ext)
{
  size_t n = strlen(prefix) + strlen(label) + strlen(ext) + 2;
  char *p = malloc(n);
  if (p) {
    snprintf(p, n, "%s%s%s%s", prefix, *label ? "_" : "", label, ext);
  }
  return p;
}

/* PREFIX: the output name without a trailing .xyz */
static char *prefix_of(const char *out)
{
  char *p = strdup(out);
  size_t n = p ? strlen(p) : 0;
  if (n > 4 && !strcmp(p + n - 4, ".xyz")) {
    p[n - 4] = 0;
  }
  return p;
}

static int npoints(const sim_sweep *sw)
{
  return sw->nsets * sw->nvals;
}

/* The points of the sweep, bed by bed, each a copy of c with its beds, schedule and files. */
static gw_status make_points(const sim_cli *c, const char *prefix, point *pts)
{
  const sim_sweep *sw = c->sweep;
  for (int k = 0; k < npoints(sw); k++) {
    point *pt = &pts[k];
    int v = k % sw->nvals;
    pt->set = &sw->sets[k / sw->nvals];
    pt->c = *c;
    pt->c.sweep = NULL;
    pt->c.in = pt->set->path;
    pt->c.beds = pt->set->beds;
    pt->c.nbeds = pt->set->nbeds;
    pt->c.run.sched = sw->scheds[v];
    snprintf(pt->label, sizeof pt->label, "%s%s%s%.10g", sw->nsets > 1 ? pt->set->name : "",
             sw->nsets > 1 ? "_" : "", sw->axis, sw->vals[v]);
    pt->out = with_ext(prefix, pt->label, ".xyz");
    pt->log = sw->logs ? with_ext(prefix, pt->label, ".csv") : NULL;
    pt->ckpt = c->ckpt ? with_ext(c->ckpt, pt->label, "") : NULL;
    pt->resume = c->resume ? with_ext(c->resume, pt->label, "") : NULL;
    if (!pt->out || (sw->logs && !pt->log) || (c->ckpt && !pt->ckpt) ||
        (c->resume && !pt->resume)) {
      return gw_error(GW_ERR_NOMEM, "out of memory");
    }
    pt->c.out = pt->out;
    pt->c.log = pt->log;
    pt->c.ckpt = pt->ckpt;
    pt->c.resume = pt->resume;
  }
  return GW_OK;
}

/* The nt tasks of all (freed here), largest first, and this rank's share of them by the
 * longest-processing-time rule (each to the rank with the least work so far). */
static gw_status deal(task *all, long long nt, task **mine, long long *nmine)
{
  int P = gw_ranks_size();
  double *load = calloc((size_t)P, sizeof *load);
  *mine = calloc((size_t)(nt > 0 ? nt : 1), sizeof **mine);
  *nmine = 0;
  if (!all || !load || !*mine) {
    free(all);
    free(load);
    return gw_error(GW_ERR_NOMEM, "out of memory for %lld tasks", nt);
  }
  qsort(all, (size_t)nt, sizeof *all, by_cost);
  for (long long k = 0; k < nt; k++) {
    int best = 0;
    for (int q = 1; q < P; q++) {
      best = load[q] < load[best] ? q : best;
    }
    load[best] += all[k].cost;
    if (best == gw_ranks_rank()) {
      (*mine)[(*nmine)++] = all[k];
    }
  }
  free(all);
  free(load);
  return GW_OK;
}

/* Every (point, realization) with its cost, dealt. */
static gw_status deal_tasks(const sim_cli *c, const point *pts, sweep_job *j)
{
  long long nt = (long long)npoints(c->sweep) * c->count;
  task *all = calloc((size_t)nt, sizeof *all);
  for (long long k = 0; all && k < nt; k++) {
    task *t = &all[k];
    t->point = (int)(k / c->count);
    t->r = c->r0 + k % c->count;
    const sim_cli *pc = &pts[t->point].c;
    const gw_frame *bed = pc->nbeds > 1 ? pc->beds[t->r] : pc->beds[0];
    t->cost = (double)bed->n * (double)(pc->run.sched.total + 1);
  }
  return deal(all, nt, &j->mine, &j->nmine);
}

/* ------------------------------------------------------- the beds a sweep deposits */

/* The deposits of a sweep: the `sim deposit` run of each bed set (runs[k].out NULL where set
 * k is an input file, or a deposit already made and loaded for a resume). */
typedef struct deposit_job {
  const sim_sweep *sw;
  sim_cli *runs; /* nsets */
  task *mine;    /* this rank's (set, realization) tasks, largest first */
  long long nmine;
} deposit_job;

/* Deposit task k: realization r of its bed into BED.rR.part (kept for the join). */
static gw_status deposit_task(long long k, FILE *traj, FILE *log, void *ctx)
{
  (void)traj;
  (void)log;
  deposit_job *j = ctx;
  const task *t = &j->mine[k];
  const sim_cli *dc = &j->runs[t->point];
  if (gw_sim_cli_stop) {
    return GW_END;
  }
  char path[4096];
  snprintf(path, sizeof path, "%s.r%lld", dc->out, t->r);
  gw_afile af;
  gw_status st = gw_afile_open_part(path, -1, 0, &af);
  if (st == GW_OK) {
    st = gw_sim_cli_deposit(t->r, af.fp, NULL, (void *)dc);
    gw_status sk = st == GW_OK ? gw_afile_keep(&af) : gw_afile_finish(&af, 0);
    st = st != GW_OK ? st : sk;
  }
  return st;
}

static void deposit_name(void *ctx, long long k, char *buf, size_t size)
{
  const deposit_job *j = ctx;
  const task *t = &j->mine[k];
  const sim_bedset *b = &j->sw->sets[t->point];
  snprintf(buf, size, "deposit N = %zu, box %gx%g, realization %lld", b->n, b->box.lx, b->box.ly,
           t->r);
}

/* The deposits' tasks: one per (set to deposit, realization), costing its spheres. */
static gw_status deposit_tasks(const sim_cli *c, deposit_job *j)
{
  const sim_sweep *sw = j->sw;
  task *all = calloc((size_t)(sw->nsets * c->count), sizeof *all);
  long long nt = 0;
  for (int k = 0; all && k < sw->nsets; k++) {
    const sim_bedset *b = &sw->sets[k];
    if (b->n == 0 || b->beds) {
      continue;
    }
    sim_cli *dc = &j->runs[k];
    *dc = *c;
    dc->sweep = NULL;
    dc->p.n = b->n;
    dc->p.box = b->box;
    dc->master = sw->deposit_seed;
    dc->in = NULL;
    dc->out = b->path;
    dc->log = dc->ckpt = dc->resume = NULL;
    for (long long r = c->r0; r < c->r0 + c->count; r++) {
      all[nt++] = (task){.point = k, .r = r, .cost = (double)b->n};
    }
  }
  return deal(all, nt, &j->mine, &j->nmine);
}

/* Deposit the beds not yet loaded (all of them unless resuming) over the ranks and threads;
 * rank 0 joins each bed's realizations into PREFIX_<name>_bed.xyz -- the bytes of `sim
 * deposit --n N --box B --seed S --realizations R` -- and every rank reads them back, as
 * `sim shake --in` would.  Collective. */
static gw_status deposit_beds(sim_cli *c)
{
  sim_sweep *sw = (sim_sweep *)c->sweep;
  deposit_job j = {.sw = sw, .runs = calloc((size_t)sw->nsets, sizeof *j.runs)};
  gw_status st = j.runs ? deposit_tasks(c, &j) : gw_error(GW_ERR_NOMEM, "out of memory");
  st = gw_sim_cli_all_ok(c, st);
  if (st == GW_OK) {
    st = gw_sim_cli_tasks(c, deposit_task, &j, deposit_name, 0, j.nmine, NULL, NULL);
    if (st != GW_OK && gw_sim_cli_stop) {
      st = gw_error(GW_ERR_IO, "interrupted while depositing the beds (rerun the sweep)");
    }
    st = gw_sim_cli_all_ok(c, st);
  }
  for (int k = 0; st == GW_OK && gw_ranks_rank() == 0 && k < sw->nsets; k++) {
    st = j.runs[k].out ? gw_sim_cli_join(&j.runs[k]) : GW_OK;
  }
  st = gw_sim_cli_all_ok(c, st); /* rank 0 has joined them before any rank reads them */
  for (int k = 0; k < sw->nsets; k++) {
    sim_bedset *b = &sw->sets[k];
    if (st != GW_OK && j.runs && j.runs[k].out) {
      gw_sim_cli_remove_parts(&j.runs[k]);
    } else if (st == GW_OK && j.runs[k].out) {
      sim_cli one = *c;
      one.in = b->path;
      one.beds = NULL;
      one.nbeds = 0;
      st = gw_sim_cli_load_beds(&one);
      b->beds = one.beds;
      b->nbeds = one.nbeds;
    }
  }
  free(j.mine);
  free(j.runs);
  return gw_sim_cli_all_ok(c, st);
}

gw_status gw_sim_cli_sweep_beds(sim_cli *c)
{
  sim_sweep *sw = (sim_sweep *)c->sweep;
  char *prefix = prefix_of(c->out);
  gw_status st = prefix ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory");
  for (int k = 0; st == GW_OK && k < sw->nsets; k++) {
    sim_bedset *b = &sw->sets[k];
    char label[80];
    snprintf(label, sizeof label, "%s%sbed", b->name, *b->name ? "_" : "");
    b->path = b->n > 0 ? with_ext(prefix, label, ".xyz") : b->path;
    st = b->path ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory");
  }
  free(prefix);
  return st;
}

/* The table names files beside it: their names without the folder. */
static const char *base_name(const char *path)
{
  const char *slash = strrchr(path, '/');
  return slash ? slash + 1 : path;
}

/* PREFIX.csv: every point with its parameters, seed and files (beside it). */
static gw_status write_table(const sim_cli *c, const char *path, const point *pts)
{
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st != GW_OK) {
    return st;
  }
  fputs("point,protocol,bed,amplitude,step,shakes,n,lx,ly,realization0,realizations,seed,"
        "trajectory,log\n",
        af.fp);
  for (int k = 0; k < npoints(c->sweep); k++) {
    const gw_schedule *s = &pts[k].c.run.sched;
    const gw_frame *bed = pts[k].c.beds[0];
    int constant = s->nends == 1;
    const char *bedpath = pts[k].set->n > 0 ? base_name(pts[k].set->path) : pts[k].set->path;
    fprintf(af.fp, "%s,%s,%s,", pts[k].label, constant ? "shake" : "anneal", bedpath);
    fprintf(af.fp, constant ? "%.10g,," : ",%.10g,", constant ? s->ends[0] : s->step);
    fprintf(af.fp, "%lld,%zu,%.10g,%.10g,%lld,%lld,%llu,%s,%s\n", s->total, bed->n, bed->box.lx,
            bed->box.ly, c->r0, c->count, c->master, base_name(pts[k].out),
            pts[k].log ? base_name(pts[k].log) : "");
  }
  return gw_afile_finish(&af, 1);
}

static void free_points(point *pts, int n)
{
  for (int k = 0; pts && k < n; k++) {
    free(pts[k].out);
    free(pts[k].log);
    free(pts[k].ckpt);
    free(pts[k].resume);
  }
  free(pts);
}

/* An output of the sweep must not be one of its input beds (by device and inode). */
static gw_status check_output(const sim_sweep *sw, const char *out)
{
  for (int k = 0; out && k < sw->nsets; k++) {
    if (sw->sets[k].n == 0 && gw_path_same(out, sw->sets[k].path)) {
      return gw_error(GW_ERR_ARG, "the sweep's output %s is its input bed %s", out,
                      sw->sets[k].path);
    }
  }
  return GW_OK;
}

gw_status gw_sim_cli_sweep_check(const sim_cli *c)
{
  int np = npoints(c->sweep), found = 0;
  char *prefix = prefix_of(c->out), *table = prefix ? with_ext(prefix, "", ".csv") : NULL;
  point *pts = calloc((size_t)np, sizeof *pts);
  gw_status st = prefix && table && pts ? make_points(c, prefix, pts)
                                        : gw_error(GW_ERR_NOMEM, "out of memory");
  st = st == GW_OK ? check_output(c->sweep, table) : st;
  for (int k = 0; st == GW_OK && k < np; k++) {
    st = check_output(c->sweep, pts[k].out);
    st = st == GW_OK ? check_output(c->sweep, pts[k].log) : st;
  }
  for (int k = 0; st == GW_OK && c->resume && k < np; k++) {
    st = gw_sim_cli_check_resume(&pts[k].c, &found);
  }
  if (st == GW_OK && c->resume && !found) {
    st = gw_error_at(GW_ERR_ARG, c->resume, 0,
                     "no checkpoint of any point (%s_<point>.rR) to resume", c->resume);
  }
  free_points(pts, np);
  free(prefix);
  free(table);
  return st;
}

gw_status gw_sim_cli_sweep(sim_cli *c)
{
  int np = npoints(c->sweep);
  char *prefix = prefix_of(c->out), *table = prefix ? with_ext(prefix, "", ".csv") : NULL;
  point *pts = calloc((size_t)np, sizeof *pts);
  sweep_job j = {.pts = pts};
  gw_status st = prefix && table && pts ? make_points(c, prefix, pts)
                                        : gw_error(GW_ERR_NOMEM, "out of memory");
  gw_status sd = deposit_beds(c); /* collective: every rank takes part */
  st = st != GW_OK ? st : sd;
  for (int k = 0; st == GW_OK && k < np; k++) { /* the beds now loaded */
    pts[k].c.beds = pts[k].set->beds;
    pts[k].c.nbeds = pts[k].set->nbeds;
  }
  st = st == GW_OK ? deal_tasks(c, pts, &j) : st;
  st = gw_sim_cli_all_ok(c, st);
  if (st == GW_OK) {
    st = gw_sim_cli_tasks(c, sweep_task, &j, sweep_name, 0, j.nmine, NULL, NULL);
    if (st != GW_OK && gw_sim_cli_stop) {
      st = c->ckpt ? gw_error(GW_ERR_IO,
                              "interrupted; checkpoints written to %s_<point>.rR "
                              "(resume with --resume %s)",
                              c->ckpt, c->ckpt)
                   : gw_error(GW_ERR_IO, "interrupted (without --checkpoint: rerun the sweep)");
    }
    st = gw_sim_cli_all_ok(c, st); /* every part is written before rank 0 joins them */
  }
  for (int k = 0; st == GW_OK && gw_ranks_rank() == 0 && k < np; k++) {
    st = gw_sim_cli_join(&pts[k].c);
  }
  for (int k = 0; st != GW_OK && !c->ckpt && pts && k < np; k++) { /* parts of no use */
    if (pts[k].out) {
      gw_sim_cli_remove_parts(&pts[k].c);
    }
  }
  for (int k = 0; st != GW_OK && !c->ckpt && gw_ranks_rank() == 0 && k < c->sweep->nsets; k++) {
    if (c->sweep->sets[k].n > 0 && c->sweep->sets[k].beds) { /* deposited by this run */
      unlink(c->sweep->sets[k].path);
    }
  }
  if (st == GW_OK && gw_ranks_rank() == 0) {
    st = write_table(c, table, pts);
  }
  free(j.mine);
  free_points(pts, np);
  free(prefix);
  free(table);
  return st;
}
