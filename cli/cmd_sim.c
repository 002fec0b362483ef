/* cli/cmd_sim.c -- granwave sim deposit|shake|anneal: initial packings and shaking protocols.
 *
 * The options are parsed here; how shake and anneal run and write their outputs (part
 * files, checkpoints, ensembles) is in sim_run.c.  Deposits write through gw_afile; a
 * realization, deposited or run, is sim/run.c (the Python module calls the same).
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "gw_sim.h"
#include "ranks.h"
#include "sim_run.h"

static void on_signal(int sig)
{
  (void)sig;
  gw_sim_cli_stop = 1;
}

/* The algorithm knobs every subcommand takes (sim/README.md, "Parameters"). */
/* clang-format off */
#define SIM_KNOB_OPTS                                                                          \
  {"delta", 0, "D", "0.02", "recompression: largest move of a sphere per round", NULL},        \
  {"recompression", 0, "MODE", "cooperative", "cooperative or sequential (the control)", NULL}, \
  {"mc-rule", 0, "RULE", "reach", "Monte Carlo: reach (adaptive step, sweeps until the reach) or fixed", NULL}, \
  {"mc-reach", 0, "R", "0.4", "reach rule: free-flight lateral path per shake, in units of A", NULL}, \
  {"mc-accept", 0, "F", "0.2", "reach rule: acceptance the trial step adapts to, in (0, 1)", NULL}, \
  {"mc-max-sweeps", 0, "K", "100", "reach rule: cap on sweeps per shake", NULL},               \
  {"sweeps", 0, "K", "1", "fixed rule: Monte Carlo sweeps per shake (step A/sqrt(K))", NULL},  \
  {"field", 0, "G", "3", "field: upward moves accepted with exp(-G dz/A)", NULL},              \
  {"eps-c", 0, "E", "1e-6", "centres within 1+E touch", NULL},                                 \
  {"eps-lat", 0, "E", "0.1", "contacts with n_z >= -E may support", NULL},                     \
  {"no-wedged", 0, NULL, NULL, "freeze spheres jammed under others instead of resting them", NULL}, \
  {"max-rounds", 0, "R", "10000", "cap on rounds of one recompression", NULL},                 \
  {"rng", 0, "NAME", "mt19937", "GSL generator type", NULL},                                   \
  {"seed", 0, "S", "1", "master seed; realization r uses a seed derived from it", NULL},      \
  {"realizations", 0, "R", "1", "independent realizations (threads share them)", NULL},        \
  {"realization", 0, "R", NULL, "run only realization R (same result as in an ensemble)", NULL}, \
  GW_CLI_THREADS_OPT("an ensemble's realizations"),                                           \
  {"check", 0, NULL, NULL, "verify the invariants after every recompression", NULL},           \
  {"quiet", 'q', NULL, NULL, "no progress line or summary", NULL}
/* clang-format on */

/* Start a subcommand: c gets the default parameters, then the options are parsed. */
static int sim_begin(const gw_cmd_info *cmd, gw_opt *opts, int argc, char **argv, int *npos,
                     char **pos, sim_cli *c)
{
  memset(c, 0, sizeof *c);
  c->cmd = cmd;
  gw_sim_params_default(&c->p);
  return gw_cli_parse(cmd, opts, argc, argv, npos, pos);
}

static int parse_mode(const gw_cmd_info *cmd, const char *v, gw_recomp_mode *m)
{
  if (!strcmp(v, "cooperative")) {
    *m = GW_RECOMP_COOPERATIVE;
  } else if (!strcmp(v, "sequential")) {
    *m = GW_RECOMP_SEQUENTIAL;
  } else {
    return gw_cli_usage_error(cmd, "mode must be cooperative or sequential, not '%s'", v);
  }
  return -1;
}

/* A real knob that must lie in [lo, hi] (open ends where lo_open / hi_open). */
static int knob_in(const gw_cmd_info *cmd, gw_opt *o, const char *name, double lo, int lo_open,
                   double hi, int hi_open, double *out)
{
  double v = *out;
  int rc = gw_cli_double(cmd, o, name, &v);
  if (rc >= 0) {
    return rc;
  }
  if ((lo_open ? !(v > lo) : !(v >= lo)) || (hi_open ? !(v < hi) : !(v <= hi))) {
    return gw_cli_usage_error(cmd, "--%s must be in %c%g, %g%c, got %g", name, lo_open ? '(' : '[',
                              lo, hi, hi_open ? ')' : ']', v);
  }
  *out = v;
  return -1;
}

static int parse_mc_rule(const gw_cmd_info *cmd, const char *v, gw_mc_rule *m)
{
  if (!v) {
    return -1;
  }
  if (!strcmp(v, "reach")) {
    *m = GW_MC_REACH;
  } else if (!strcmp(v, "fixed")) {
    *m = GW_MC_FIXED;
  } else {
    return gw_cli_usage_error(cmd, "--mc-rule must be reach or fixed, not '%s'", v);
  }
  return -1;
}

/* The Monte Carlo knobs of stage (b) into c. */
static int parse_mc(sim_cli *c, gw_opt *o)
{
  const gw_cmd_info *cmd = c->cmd;
  long long sweeps = 1, cap = c->p.mc_max_sweeps;
  int rc;
  if ((rc = parse_mc_rule(cmd, gw_cli_str(o, "mc-rule"), &c->p.mc_rule)) >= 0 ||
      (rc = knob_in(cmd, o, "mc-reach", 0, 1, 100, 0, &c->p.mc_reach)) >= 0 ||
      (rc = knob_in(cmd, o, "mc-accept", 0, 1, 1, 1, &c->p.mc_accept)) >= 0 ||
      (rc = knob_in(cmd, o, "field", 0, 0, 1e6, 0, &c->p.g_mc)) >= 0 ||
      (rc = gw_cli_long(cmd, o, "sweeps", 1, 1000, &sweeps)) >= 0 ||
      (rc = gw_cli_long(cmd, o, "mc-max-sweeps", 1, 100000, &cap)) >= 0) {
    return rc;
  }
  if (gw_cli_flag(o, "sweeps") && c->p.mc_rule != GW_MC_FIXED) {
    return gw_cli_usage_error(cmd,
                              "--sweeps belongs to --mc-rule fixed (the reach rule sets its own)");
  }
  c->p.n_sweeps = (int)sweeps;
  c->p.mc_max_sweeps = (int)cap;
  return -1;
}

/* The knobs and ensemble options into c. */
static int parse_knobs(sim_cli *c, gw_opt *o)
{
  const gw_cmd_info *cmd = c->cmd;
  long long rounds = 0, seed = 1, count = 1, one = -1, threads = 0;
  int rc;
  if ((rc = parse_mc(c, o)) >= 0 || (rc = gw_cli_double(cmd, o, "delta", &c->p.delta)) >= 0 ||
      (rc = gw_cli_double(cmd, o, "eps-c", &c->p.eps_c)) >= 0 ||
      (rc = gw_cli_double(cmd, o, "eps-lat", &c->p.eps_lat)) >= 0 ||
      (rc = gw_cli_long(cmd, o, "max-rounds", 1, 100000000, &rounds)) >= 0 ||
      (rc = gw_cli_long(cmd, o, "seed", 0, 0x7fffffffffffffffLL, &seed)) >= 0 ||
      (rc = gw_cli_long(cmd, o, "realizations", 1, 100000, &count)) >= 0 ||
      (rc = gw_cli_long(cmd, o, "realization", 0, 100000, &one)) >= 0 ||
      (rc = gw_cli_threads(cmd, o, &threads)) >= 0 ||
      (rc = parse_mode(cmd, gw_cli_str(o, "recompression"), &c->p.recomp)) >= 0) {
    return rc;
  }
  c->p.max_rounds = (long)rounds;
  c->p.rng_name = gw_cli_str(o, "rng");
  c->p.wedged = !gw_cli_flag(o, "no-wedged");
  c->p.check = gw_cli_flag(o, "check");
  c->master = (unsigned long long)seed;
  c->r0 = one >= 0 ? one : 0;
  c->count = one >= 0 ? 1 : count;
  if (one >= 0 && gw_cli_opt(o, "realizations")->value && one >= count) {
    return gw_cli_usage_error(cmd, "--realization %lld is not below --realizations %lld", one,
                              count);
  }
  /* the cores of a node are shared by the ranks on it */
  int cores = gw_sim_default_threads() / gw_ranks_local_size();
  c->threads = threads > 0 ? (int)threads : (cores > 1 ? cores : 1);
  c->quiet = gw_cli_flag(o, "quiet");
  gw_status st = gw_sim_params_check(&c->p);
  return st == GW_OK ? -1 : gw_cli_fail(cmd, st);
}

/* "LXxLY" into the box. */
static int parse_box(const gw_cmd_info *cmd, const char *v, gw_box *box)
{
  char buf[128];
  snprintf(buf, sizeof buf, "%s", v);
  char *x = strchr(buf, 'x');
  if (!x) {
    x = strchr(buf, 'X');
  }
  double lx, ly;
  if (!x) {
    return gw_cli_usage_error(cmd, "--box wants LXxLY (e.g. 10x8.660254), not '%s'", v);
  }
  *x = 0;
  if (gw_parse_double(buf, &lx) != GW_OK || gw_parse_double(x + 1, &ly) != GW_OK) {
    return gw_cli_usage_error(cmd, "--box wants LXxLY (e.g. 10x8.660254), not '%s'", v);
  }
  if (!(lx >= 2.5 && ly >= 2.5)) {
    return gw_cli_usage_error(cmd, "box %gx%g is too narrow: each side must be >= 2.5 diameters",
                              lx, ly);
  }
  box->lx = lx;
  box->ly = ly;
  return -1;
}

/* A comma list of at most max doubles into out. */
static int parse_list(const gw_cmd_info *cmd, const char *name, const char *v, double *out, int max,
                      int *n)
{
  double *x = NULL;
  if (gw_parse_doubles(v, &x, n) != GW_OK) {
    return gw_cli_usage_error(cmd, "--%s: %s", name, gw_error_message());
  }
  if (*n > max) {
    free(x);
    return gw_cli_usage_error(cmd, "--%s: more than %d values", name, max);
  }
  memcpy(out, x, (size_t)*n * sizeof *x);
  free(x);
  return -1;
}

/* -------------------------------------------------------------- across ranks */

/* Realizations one process holds at once: its threads, or fewer if its share is smaller. */
static long long held_at_once(const sim_cli *c)
{
  long long share = (c->count + gw_ranks_size() - 1) / gw_ranks_size();
  return share < c->threads ? share : c->threads;
}

/* Collective: the checks before the run (st here) must pass on every rank, and the lowest
 * rank that failed says why, once.  -1 to go on, else the exit code every rank returns. */
static int agree_to_start(const sim_cli *c, gw_status st)
{
  int who, code = st == GW_OK ? 0 : st == GW_ERR_ARG ? GW_EXIT_USAGE : GW_EXIT_RUNTIME;
  code = gw_ranks_agree(code, &who);
  gw_ranks_speak();
  if (!code) {
    return -1;
  }
  if (who == gw_ranks_rank() && who > 0) {
    gw_cli_say(c->cmd->name, "rank %d: %s", who, gw_error_message());
  } else if (who == gw_ranks_rank()) {
    gw_cli_fail(c->cmd, st);
  }
  return code;
}

/* The exit status of a run: a failure on another rank was reported there, and a signal
 * that stopped every rank is reported by rank 0. */
static int run_status(const sim_cli *c, gw_status st)
{
  if (st == GW_OK) {
    return GW_EXIT_OK;
  }
  int quiet = c->others_failed || (gw_sim_cli_stop && gw_ranks_rank() > 0);
  return quiet ? GW_EXIT_RUNTIME : gw_cli_fail(c->cmd, st);
}

/* --------------------------------------------------------------- deposit */

static const gw_cmd_info deposit_cmd = {
    "sim deposit", "--n N [--box LXxLY] [options] -o BED.xyz",
    "Build initial loose packings: random sequential addition into a tall gas, then one\n"
    "cooperative recompression (default), or sequential deposition in which each sphere\n"
    "falls and rolls to rest before the next (the control, phi near 0.58).",
    "The central-zone packing fraction reached (between 0.2Z and 1.8Z) is reported on\n"
    "stderr.  Realizations are frames of one file, in order, each with realization= and\n"
    "seed= in its header.\n\n"
    "Limits: N <= 10^8, box sides >= 2.5 (no upper bound).  Memory is about 1 KB a sphere\n"
    "whatever the box (every grid is bounded by N); a deposit whose estimated memory, times\n"
    "the realizations run at once, exceeds the machine's is refused up front (exit 2)."};

/* Realization r of the deposit (sim/run.c), reported on stderr unless quiet. */
gw_status gw_sim_cli_deposit(long long r, FILE *traj, FILE *log, void *ctx)
{
  (void)log;
  const sim_cli *c = ctx;
  gw_sim_job job = gw_sim_cli_job(c);
  gw_sim_params p;
  gw_sim_state *s = NULL;
  double t0 = gw_clock();
  gw_status st = gw_sim_run_deposit(&job, r, traj, &p, c->quiet ? NULL : &s);
  if (st == GW_OK && !c->quiet) {
    double Z, phi = gw_sim_central_phi(s, &Z);
    gw_cli_say(c->cmd->name,
               "realization %lld (%s, seed %llu): N = %zu, central phi = %.4f, Z = %.3f, arches "
               "%ld, rounds %ld, frozen %ld, %.2f s",
               r, gw_sim_deposit_mode_name(&p), p.seed, s->n, phi, Z, gw_sim_count_arches(s),
               s->last.rounds, s->last.frozen, gw_clock() - t0);
  }
  gw_sim_state_free(s);
  return st;
}

static int cmd_deposit(int argc, char **argv)
{
  gw_opt opts[] = {
      {"n", 0, "N", NULL, "number of spheres", NULL},
      {"box", 0, "LXxLY", "10x10", "lateral box, periodic", NULL},
      {"out", 'o', "FILE", NULL, "output bed, extended XYZ ('-' for stdout)", NULL},
      {"mode", 0, "MODE", "cooperative", "cooperative or sequential deposition", NULL},
      {"gas-phi", 0, "PHI", "0.2", "packing fraction of the random-addition gas", NULL},
      SIM_KNOB_OPTS,
      {0}};
  char *pos[argc > 0 ? argc : 1];
  sim_cli c;
  int npos, rc = sim_begin(&deposit_cmd, opts, argc, argv, &npos, pos, &c);
  if (rc >= 0) {
    return rc;
  }
  long long n = 0;
  if (npos > 0) {
    return gw_cli_usage_error(c.cmd, "unexpected argument '%s'", pos[0]);
  }
  if (!gw_cli_opt(opts, "n")->value) {
    return gw_cli_usage_error(c.cmd, "missing --n N");
  }
  if ((rc = gw_cli_long(c.cmd, opts, "n", 1, 100000000, &n)) >= 0 ||
      (rc = parse_box(c.cmd, gw_cli_str(opts, "box"), &c.p.box)) >= 0 ||
      (rc = gw_cli_double(c.cmd, opts, "gas-phi", &c.p.gas_phi)) >= 0 ||
      (rc = parse_mode(c.cmd, gw_cli_str(opts, "mode"), &c.p.deposit)) >= 0 ||
      (rc = parse_knobs(&c, opts)) >= 0) {
    return rc;
  }
  c.p.n = (size_t)n;
  if (gw_sim_memory_check(c.p.n, held_at_once(&c)) != GW_OK) {
    return gw_cli_fail(c.cmd, GW_ERR_ARG); /* one line with the estimate, exit 2 */
  }
  c.out = gw_cli_str(opts, "out");
  if (!c.out) {
    return gw_cli_usage_error(c.cmd, "missing -o OUT");
  }
  gw_ranks_speak();
  double t0 = gw_clock();
  rc = run_status(&c, gw_sim_cli_ensemble(&c, gw_sim_cli_deposit));
  if (rc == GW_EXIT_OK && gw_ranks_rank() == 0) {
    gw_cli_wrote(c.cmd, c.quiet, t0, "%s (%lld realization%s, N = %zu)", gw_cli_shown(c.out),
                 c.count, c.count == 1 ? "" : "s", c.p.n);
  }
  return rc;
}

/* ------------------------------------------------------------ shake, anneal */

/* Read every frame of the input bed file. */
static gw_status read_beds(sim_cli *c)
{
  gw_reader *r = NULL;
  gw_read_opts ro = gw_read_opts_default();
  gw_status st = gw_reader_open(c->in, &ro, &r);
  while (st == GW_OK) {
    gw_frame *f = gw_frame_alloc();
    gw_frame **grown = f ? realloc(c->beds, (size_t)(c->nbeds + 1) * sizeof *grown) : NULL;
    if (!grown) {
      gw_frame_free(f);
      st = gw_error(GW_ERR_NOMEM, "out of memory reading %s", c->in);
      break;
    }
    c->beds = grown;
    st = gw_reader_next(r, f);
    if (st != GW_OK) {
      gw_frame_free(f);
      break;
    }
    c->beds[c->nbeds++] = f;
  }
  gw_reader_close(r);
  if (st == GW_END) {
    st = c->nbeds > 0 ? GW_OK : gw_error_at(GW_ERR_ARG, c->in, 0, "no frames in the input bed");
  }
  return st;
}

static void free_beds(sim_cli *c)
{
  for (long k = 0; k < c->nbeds; k++) {
    gw_frame_free(c->beds[k]);
  }
  free(c->beds);
}

/* Every input bed must load (no overlaps, none below the base), before any run starts:
 * a bad bed is bad data, named by its file and frame. */
static gw_status check_beds(const sim_cli *c)
{
  for (long k = 0; k < c->nbeds; k++) {
    gw_sim_params p = c->p;
    gw_sim_state *s = NULL;
    gw_status st = gw_sim_from_frame(&p, c->beds[k], &s);
    gw_sim_state_free(s);
    if (st != GW_OK) {
      char why[768];
      snprintf(why, sizeof why, "%s", gw_error_message());
      return gw_error(st == GW_ERR_NOMEM ? st : GW_ERR_FORMAT, "%s: frame %ld: %s",
                      !strcmp(c->in, "-") ? "<stdin>" : c->in, k, why);
    }
  }
  return GW_OK;
}

/* Default log path: OUT with .xyz replaced by .csv (none for standard output or a device). */
static char *default_log(const char *out)
{
  if (!strcmp(out, "-") || gw_path_is_special(out)) {
    return NULL;
  }
  size_t n = strlen(out);
  char *l = malloc(n + 8);
  if (l) {
    strcpy(l, out);
    if (n > 4 && !strcmp(l + n - 4, ".xyz")) {
      l[n - 4] = 0;
    }
    strcat(l, ".csv");
  }
  return l;
}

/* A sweep's --in LIST: one bed file per item (its N and box), named for the points by the
 * file's name without folder and .xyz, which must differ; -1 to go on. */
static int parse_bed_list(sim_cli *c, sim_sweep *sw)
{
  for (const char *p = c->in;; p++) {
    const char *end = strchr(p, ',');
    size_t len = end ? (size_t)(end - p) : strlen(p);
    sim_bedset *grown = realloc(sw->sets, (size_t)(sw->nsets + 1) * sizeof *grown);
    if (!grown) {
      return gw_cli_fail(c->cmd, gw_error(GW_ERR_NOMEM, "out of memory"));
    }
    sw->sets = grown;
    sim_bedset *b = memset(&sw->sets[sw->nsets++], 0, sizeof *b);
    if (len == 0 || !(b->path = strndup(p, len))) {
      return gw_cli_usage_error(c->cmd, "--in: empty item %d in \"%s\"", sw->nsets, c->in);
    }
    const char *slash = strrchr(b->path, '/'), *base = slash ? slash + 1 : b->path;
    size_t n = strlen(base);
    n = n > 4 && !strcmp(base + n - 4, ".xyz") ? n - 4 : n;
    snprintf(b->name, sizeof b->name, "%.*s", (int)n, base);
    for (int k = 0; k + 1 < sw->nsets; k++) {
      if (!strcmp(sw->sets[k].name, b->name)) {
        return gw_cli_usage_error(c->cmd,
                                  "--in: two beds named %s (the points are named after "
                                  "their beds)",
                                  b->name);
      }
    }
    if (!end) {
      return -1;
    }
    p = end;
  }
}

/* A sweep's --box LIST into boxes (at most max, distinct), each def with its sides; -1 to go
 * on. */
static int parse_boxes(const gw_cmd_info *cmd, const char *list, const gw_box *def, gw_box *boxes,
                       int max, int *n)
{
  *n = 0;
  for (const char *p = list;; p++) {
    const char *end = strchr(p, ',');
    char item[128];
    snprintf(item, sizeof item, "%.*s", (int)(end ? (size_t)(end - p) : strlen(p)), p);
    if (*n == max) {
      return gw_cli_usage_error(cmd, "--box: more than %d boxes", max);
    }
    gw_box *b = &boxes[*n];
    *b = *def; /* the height and periodicity of `sim deposit`'s box */
    int rc = parse_box(cmd, item, b);
    if (rc >= 0) {
      return rc;
    }
    for (int k = 0; k < *n; k++) {
      if (boxes[k].lx == b->lx && boxes[k].ly == b->ly) {
        return gw_cli_usage_error(cmd, "--box lists %gx%g twice", b->lx, b->ly);
      }
    }
    ++*n;
    if (!end) {
      return -1;
    }
    p = end;
  }
}

enum { SWEEP_MAX_BEDS = 256 };

/* A sweep's --n LIST times --box LIST: one bed set per (N, box), deposited by the sweep with
 * the deposit options and --deposit-seed, named for the points after the lists that have
 * more than one value ("n1300_box10x10"); -1 to go on. */
static int parse_deposit_lists(sim_cli *c, gw_opt *o, sim_sweep *sw)
{
  double *ns = NULL;
  int nn = 0, nb = 0, rc = -1;
  long long dseed = (long long)(c->master + 1);
  gw_box boxes[SWEEP_MAX_BEDS];
  if (gw_parse_doubles(gw_cli_str(o, "n"), &ns, &nn) != GW_OK) {
    return gw_cli_usage_error(c->cmd, "--n: %s", gw_error_message());
  }
  for (int a = 0; rc < 0 && a < nn; a++) {
    if (!(ns[a] >= 1 && ns[a] <= 1e8 && ns[a] == floor(ns[a]))) {
      rc = gw_cli_usage_error(c->cmd, "--n: %g is not a number of spheres in 1 .. 10^8", ns[a]);
    }
    for (int b = 0; rc < 0 && b < a; b++) {
      rc = ns[a] == ns[b] ? gw_cli_usage_error(c->cmd, "--n lists %g twice", ns[a]) : -1;
    }
  }
  if (rc < 0 &&
      ((rc = parse_boxes(c->cmd, gw_cli_str(o, "box"), &c->p.box, boxes, SWEEP_MAX_BEDS, &nb)) >=
           0 ||
       (rc = gw_cli_double(c->cmd, o, "gas-phi", &c->p.gas_phi)) >= 0 ||
       (rc = parse_mode(c->cmd, gw_cli_str(o, "mode"), &c->p.deposit)) >= 0 ||
       (rc = gw_cli_long(c->cmd, o, "deposit-seed", 0, 0x7fffffffffffffffLL, &dseed)) >= 0)) {
    free(ns);
    return rc;
  }
  if (rc < 0 && nn * nb > SWEEP_MAX_BEDS) {
    rc = gw_cli_usage_error(c->cmd, "--n times --box: more than %d beds", SWEEP_MAX_BEDS);
  }
  sw->sets = rc < 0 ? calloc((size_t)(nn * nb), sizeof *sw->sets) : NULL;
  if (rc < 0 && !sw->sets) {
    rc = gw_cli_fail(c->cmd, gw_error(GW_ERR_NOMEM, "out of memory"));
  }
  for (int k = 0; rc < 0 && k < nn * nb; k++) {
    sim_bedset *b = &sw->sets[sw->nsets++];
    gw_sim_params p = c->p;
    b->n = (size_t)ns[k / nb];
    b->box = boxes[k % nb];
    p.n = b->n;
    p.box = b->box;
    char nname[16] = "", bname[44] = ""; /* both fit b->name */
    if (nn > 1) {
      snprintf(nname, sizeof nname, "n%zu", b->n);
    }
    if (nb > 1) {
      snprintf(bname, sizeof bname, "box%.10gx%.10g", b->box.lx, b->box.ly);
    }
    snprintf(b->name, sizeof b->name, "%s%s%s", nname, *nname && *bname ? "_" : "", bname);
    gw_status st = gw_sim_params_check(&p);
    st = st == GW_OK ? gw_sim_memory_check(b->n, held_at_once(c)) : st;
    rc = st == GW_OK ? -1 : gw_cli_fail(c->cmd, st);
  }
  sw->deposit_seed = (unsigned long long)dseed;
  free(ns);
  return rc;
}

/* The options that belong to a sweep's --n: refused without it; -1 to go on. */
static int deposit_opts_need_n(const gw_cmd_info *cmd, gw_opt *o)
{
  static const char *const names[] = {"box", "mode", "gas-phi", "deposit-seed"};
  for (size_t k = 0; k < sizeof names / sizeof *names; k++) {
    if (gw_cli_opt(o, names[k])->value) {
      return gw_cli_usage_error(cmd, "--%s belongs to --n (the beds the sweep deposits)", names[k]);
    }
  }
  return -1;
}

/* Options shared by shake and anneal after their schedules are set. */
static int finish_run_opts(sim_cli *c, gw_opt *o, int npos, char **pos)
{
  int rc;
  long long every = 0, ck = 0;
  int deposit = c->sweep && gw_cli_opt(o, "n")->value;
  if (deposit && (gw_cli_str(o, "in") || npos > 0)) {
    return gw_cli_usage_error(c->cmd, "give --in BEDS or --n LIST (the sweep deposits), not both");
  }
  if (!deposit && (rc = gw_cli_input(c->cmd, o, npos, pos, &c->in)) >= 0) {
    return rc;
  }
  if (c->in && !strcmp(c->in, "-") && gw_ranks_size() > 1) {
    return gw_cli_usage_error(c->cmd, "under MPI standard input reaches rank 0 only: give the "
                                      "bed as a file");
  }
  if ((rc = gw_cli_long(c->cmd, o, "every", 0, 1LL << 40, &every)) >= 0 ||
      (rc = gw_cli_long(c->cmd, o, "checkpoint-every", 0, 1LL << 40, &ck)) >= 0 ||
      (rc = parse_knobs(c, o)) >= 0) {
    return rc;
  }
  c->run.every = every;
  c->ckpt_every = ck;
  c->out = gw_cli_str(o, "out");
  c->ckpt = gw_cli_str(o, "checkpoint");
  c->resume = gw_cli_str(o, "resume");
  if (c->resume && !c->ckpt) {
    c->ckpt = c->resume; /* a resumed run keeps checkpointing where it came from */
  }
  if (!c->out) {
    return gw_cli_usage_error(c->cmd, c->sweep ? "missing -o PREFIX" : "missing -o OUT");
  }
  if (c->sweep && (!strcmp(c->out, "-") || gw_path_is_special(c->out))) {
    return gw_cli_usage_error(c->cmd, "a sweep writes files named after -o PREFIX, not to '%s'",
                              c->out);
  }
  if (c->sweep && !deposit && (rc = deposit_opts_need_n(c->cmd, o)) >= 0) {
    return rc;
  }
  if (c->sweep && (rc = deposit ? parse_deposit_lists(c, o, (sim_sweep *)c->sweep)
                                : parse_bed_list(c, (sim_sweep *)c->sweep)) >= 0) {
    return rc;
  }
  if (deposit && gw_sim_cli_sweep_beds(c) != GW_OK) {
    return gw_cli_fail(c->cmd, GW_ERR_NOMEM);
  }
  if ((c->ckpt || c->resume) && !strcmp(c->out, "-")) {
    return gw_cli_usage_error(c->cmd, "checkpoints need a file output, not standard output");
  }
  if ((c->ckpt || c->resume) && c->count > 1 &&
      (gw_path_is_special(c->out) || (c->log && gw_path_is_special(c->log)))) {
    return gw_cli_usage_error(c->cmd, "a checkpointed ensemble needs regular output files "
                                      "(it writes OUT.rR.part beside them)");
  }
  return -1;
}

/* A sweep writes PREFIX_<point>.csv logs unless told not to. */
static void sweep_logs(sim_cli *c, int on)
{
  ((sim_sweep *)c->sweep)->logs = on;
  c->log = NULL;
}

/* sim sweep: the comma list of the swept option into sw (distinct values, each with a
 * schedule the caller makes); -1 to go on, else the exit code. */
static int parse_points(sim_cli *c, const char *name, const char *list, const char *axis,
                        sim_sweep *sw)
{
  if (!list) {
    return gw_cli_usage_error(c->cmd, "a sweep needs --%s LIST", name);
  }
  if (gw_parse_doubles(list, &sw->vals, &sw->nvals) != GW_OK) {
    return gw_cli_usage_error(c->cmd, "--%s: %s", name, gw_error_message());
  }
  for (int a = 0; a < sw->nvals; a++) {
    for (int b = 0; b < a; b++) {
      if (sw->vals[a] == sw->vals[b]) {
        return gw_cli_usage_error(c->cmd, "--%s lists %g twice", name, sw->vals[a]);
      }
    }
  }
  sw->axis = axis;
  sw->scheds = calloc((size_t)sw->nvals, sizeof *sw->scheds);
  c->sweep = sw;
  return sw->scheds ? -1 : gw_cli_fail(c->cmd, gw_error(GW_ERR_NOMEM, "out of memory"));
}

static void free_sweep(sim_sweep *sw)
{
  for (int k = 0; k < sw->nsets; k++) {
    sim_cli c = {.beds = sw->sets[k].beds, .nbeds = sw->sets[k].nbeds};
    free_beds(&c);
    free(sw->sets[k].path);
  }
  free(sw->sets);
  free(sw->vals);
  free(sw->scheds);
}

/* Read and check the input beds of c->in, before any run starts. */
gw_status gw_sim_cli_load_beds(sim_cli *c)
{
  gw_status st = read_beds(c);
  if (st == GW_OK && c->nbeds > 1 && c->r0 + c->count > c->nbeds) {
    st = gw_error(GW_ERR_ARG, "%s has %ld beds but realization %lld needs one of its own", c->in,
                  c->nbeds, c->r0 + c->count - 1);
  }
  if (st == GW_OK) {
    st = check_beds(c);
  }
  for (long k = 0; st == GW_OK && k < c->nbeds; k++) { /* the realizations held at once */
    st = gw_sim_memory_check(c->beds[k]->n, held_at_once(c));
  }
  return st;
}

/* A sweep's bed files, each loaded and checked (the beds it deposits only when resuming:
 * they are the run's); c->beds are the first one's. */
static gw_status load_sweep_beds(sim_cli *c)
{
  sim_sweep *sw = (sim_sweep *)c->sweep;
  gw_status st = GW_OK;
  for (int k = 0; st == GW_OK && k < sw->nsets; k++) {
    if (sw->sets[k].n > 0 && !c->resume) {
      continue; /* deposited when the sweep starts (sim_sweep.c) */
    }
    sim_cli one = *c;
    one.in = sw->sets[k].path;
    one.beds = NULL;
    one.nbeds = 0;
    st = gw_sim_cli_load_beds(&one);
    sw->sets[k].beds = one.beds;
    sw->sets[k].nbeds = one.nbeds;
  }
  c->beds = sw->sets[0].beds;
  c->nbeds = sw->sets[0].nbeds;
  return st;
}

/* The summary line of a finished shake, anneal or sweep, once (rank 0). */
static void run_summary(const sim_cli *c, double t0)
{
  const sim_sweep *sw = c->sweep;
  char what[128];
  snprintf(what, sizeof what, "%lld realization%s%s, %lld shakes", c->count,
           c->count == 1 ? "" : "s", sw ? " each" : "", (long long)c->run.sched.total);
  if (gw_ranks_rank() > 0) {
    return;
  }
  if (sw) {
    size_t n = strlen(c->out);
    n = n > 4 && !strcmp(c->out + n - 4, ".xyz") ? n - 4 : n;
    gw_cli_wrote(c->cmd, c->quiet, t0, "%d points (%.*s_*.xyz, .csv and %.*s.csv; %s)",
                 sw->nvals * sw->nsets, (int)n, c->out, (int)n, c->out, what);
  } else {
    gw_cli_wrote(c->cmd, c->quiet, t0, "%s (%s, %zu spheres)%s%s", gw_cli_shown(c->out), what,
                 c->beds[0]->n, c->log ? " and " : "", c->log ? gw_cli_shown(c->log) : "");
  }
}

/* Read the bed, then run; returns the exit status. */
static int run_protocol(sim_cli *c, gw_opt *o)
{
  const char *log = gw_cli_str(o, "log");
  char *dlog = NULL;
  if (c->sweep && log && strcmp(log, "none")) {
    return gw_cli_usage_error(c->cmd, "a sweep's logs are PREFIX_<point>.csv ('--log none': none)");
  }
  if (c->sweep) {
    sweep_logs(c, !log);
  } else if (log && !strcmp(log, "none")) {
    c->log = NULL;
  } else {
    c->log = log ? log : (dlog = default_log(c->out));
  }
  if (dlog &&
      (gw_cli_check_output(c->cmd, "the default log", dlog, "input --in", c->in) >= 0 ||
       gw_cli_check_output(c->cmd, "the default log", dlog, "output -o", c->out) >= 0 ||
       gw_cli_check_output(c->cmd, "the default log", dlog, "--checkpoint", c->ckpt) >= 0)) {
    free(dlog);
    return GW_EXIT_USAGE;
  }
  gw_status st = c->sweep ? load_sweep_beds(c) : gw_sim_cli_load_beds(c);
  if (st == GW_OK) {
    st = gw_sim_cli_check(c);
  }
  int rc = agree_to_start(c, st);
  if (rc < 0) {
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    double t0 = gw_clock();
    rc = run_status(c, gw_sim_cli_run(c));
    if (rc == GW_EXIT_OK) {
      run_summary(c, t0);
    }
  }
  if (!c->sweep) {
    free_beds(c);
  }
  free(dlog);
  return rc;
}

/* clang-format off */
#define RUN_OPTS                                                                               \
  {"in", 'i', "FILE", NULL, "input bed, one frame or one per realization (or as an argument)", NULL}, \
  {"out", 'o', "FILE", NULL, "output trajectory, extended XYZ", NULL},                         \
  {"every", 0, "K", "1", "write a frame every K shakes and at shake 0 (0: none)", NULL},       \
  {"log", 0, "FILE", NULL, "per-shake CSV log [default: OUT with .csv; 'none']", NULL},        \
  {"checkpoint", 0, "FILE", NULL, "checkpoint here, atomically, and on SIGINT/SIGTERM (ensembles: FILE.rR each)", NULL}, \
  {"checkpoint-every", 0, "K", "0", "shakes between checkpoints (0: only on a signal)", NULL}, \
  {"resume", 0, "FILE", NULL, "continue the run saved in this checkpoint", NULL}
/* The beds a sweep deposits itself (instead of --in): N and the box as lists. */
#define SWEEP_BED_OPTS                                                                         \
  {"n", 0, "LIST", NULL, "deposit the beds: numbers of spheres (comma list; instead of --in)", NULL}, \
  {"box", 0, "LIST", "10x10", "with --n: lateral boxes LXxLY (comma list)", NULL},             \
  {"mode", 0, "MODE", "cooperative", "with --n: cooperative or sequential deposition", NULL},   \
  {"gas-phi", 0, "PHI", "0.2", "with --n: packing fraction of the random-addition gas", NULL}, \
  {"deposit-seed", 0, "S", NULL, "with --n: the deposits' master seed [default: --seed + 1]", NULL}
/* clang-format on */

static const gw_cmd_info shake_cmd = {
    "sim shake", "--in BED.xyz --amplitude A --shakes T [options] -o RUN.xyz",
    "Shake a bed T times at constant amplitude A: each shake is a dilation, Monte Carlo\n"
    "moves in a field, and a cooperative recompression (sim/README.md).",
    "The CSV log has one row per shake: realization, shake, A, branch, ramp, central phi,\n"
    "Z, accepted-move fraction, recompression rounds, spheres in arches, frozen spheres\n"
    "(expected 0), refused overlapping moves (expected 0), seconds."};

static const gw_cmd_info sweep_shake_cmd = {
    "sim sweep shake",
    "--in BED.xyz[,BED2.xyz...] | --n N1,N2,... [--box B1,B2,...] --amplitudes A1,A2,...\n"
    "       --shakes T [options] -o PREFIX",
    "A grid of constant-amplitude runs: every bed (its N and box) and amplitude times the\n"
    "realizations, each one task over the threads (and, under mpirun or srun, the ranks),\n"
    "largest first.",
    "Point A writes PREFIX_AA.xyz and PREFIX_AA.csv (PREFIX: -o without .xyz; with several\n"
    "beds PREFIX_BED_AA.*, BED the bed's file name without .xyz), the bytes `granwave sim\n"
    "shake --amplitude A` writes with the same --seed; PREFIX.csv lists every point, its\n"
    "bed, seed and files.  With --n (instead of --in) the sweep deposits the beds first,\n"
    "one per realization for every N and box: PREFIX_nN_boxLXxLY_bed.xyz (the parts of a\n"
    "list of one value left out of the names), the bytes of `granwave sim deposit --n N\n"
    "--box LXxLY --seed S --realizations R` with S the --deposit-seed.  Under MPI the ranks\n"
    "must share the output folder."};

/* sim shake, or with sweep (sim sweep shake) a list of amplitudes. */
static int shake_main(const gw_cmd_info *cmd, int argc, char **argv)
{
  int sweep = cmd == &sweep_shake_cmd;
  gw_opt opts[] = {
      RUN_OPTS,
      {"amplitude", 'A', "A", NULL, "shaking amplitude, diameters", NULL},
      {"shakes", 'T', "T", NULL, "number of shakes (at most 10^8)", NULL},
      SIM_KNOB_OPTS,
      {"amplitudes", 0, "LIST", NULL, "the sweep's points: amplitudes (comma list)", NULL},
      SWEEP_BED_OPTS,
      {0}};
  if (!sweep) { /* the sweep's options end the table of plain shake */
    *gw_cli_opt(opts, "amplitudes") = (gw_opt){0};
  }
  char *pos[argc > 0 ? argc : 1];
  sim_cli c;
  sim_sweep sw = {0};
  int npos, rc = sim_begin(cmd, opts, argc, argv, &npos, pos, &c);
  if (rc >= 0) {
    return rc;
  }
  double A = NAN;
  long long T = -1;
  if (sweep && gw_cli_opt(opts, "amplitude")->value) {
    return gw_cli_usage_error(c.cmd, "a sweep takes --amplitudes LIST, not --amplitude");
  }
  if (sweep &&
      (rc = parse_points(&c, "amplitudes", gw_cli_str(opts, "amplitudes"), "A", &sw)) >= 0) {
    free_sweep(&sw);
    return rc;
  }
  if ((!sweep && !gw_cli_opt(opts, "amplitude")->value) || !gw_cli_opt(opts, "shakes")->value) {
    free_sweep(&sw);
    return gw_cli_usage_error(c.cmd,
                              sweep ? "need --shakes T" : "need --amplitude A and --shakes T");
  }
  if ((!sweep && (rc = gw_cli_double(c.cmd, opts, "amplitude", &A)) >= 0) ||
      (rc = gw_cli_long(c.cmd, opts, "shakes", 0, GW_MAX_SHAKES, &T)) >= 0) {
    free_sweep(&sw);
    return rc;
  }
  for (int k = 0; k < (sweep ? sw.nvals : 1); k++) {
    A = sweep ? sw.vals[k] : A;
    if (!(A >= 0)) {
      free_sweep(&sw);
      return gw_cli_usage_error(c.cmd, "--amplitude %g must be >= 0", A);
    }
    gw_schedule_constant(sweep ? &sw.scheds[k] : &c.run.sched, A, T);
  }
  if (sweep) {
    c.run.sched = sw.scheds[0];
  }
  if ((rc = finish_run_opts(&c, opts, npos, pos)) < 0) {
    rc = run_protocol(&c, opts);
  }
  free_sweep(&sw);
  return rc;
}

static int cmd_shake(int argc, char **argv)
{
  return shake_main(&shake_cmd, argc, argv);
}

static const gw_cmd_info anneal_cmd = {
    "sim anneal", "--in BED.xyz --ramp A0,A1,... --step DA [options] -o RUN.xyz",
    "Annealed shaking: the amplitude moves linearly between the ramp end points by DA per\n"
    "shake (the seed's run: --ramp 0.05,1.0,0.05,1.0 --step 0.002, 1425 shakes).",
    "Frames carry shake, A, branch (the first ramp up is irreversible, later ramps\n"
    "reversible), ramp (up or down), realization and seed.  --at writes a frame at the\n"
    "shake of each ramp nearest each listed amplitude."};

static const gw_cmd_info sweep_anneal_cmd = {
    "sim sweep anneal",
    "--in BED.xyz[,BED2.xyz...] | --n N1,N2,... [--box B1,B2,...] --ramp A0,A1,...\n"
    "       --steps DA1,DA2,... [options] -o PREFIX",
    "A grid of annealed runs: every bed (its N and box) and ramp step times the realizations,\n"
    "each one task over the threads (and, under mpirun or srun, the ranks), largest first.",
    "Point DA writes PREFIX_stepDA.xyz and PREFIX_stepDA.csv (PREFIX: -o without .xyz; with\n"
    "several beds PREFIX_BED_stepDA.*), the bytes `granwave sim anneal --step DA` writes with\n"
    "the same --seed; PREFIX.csv lists every point, its bed, seed and files.  With --n\n"
    "(instead of --in) the sweep deposits the beds first, as `sim sweep shake` does.  Under\n"
    "MPI the ranks must share the output folder."};

/* The ramps with step into sched, and every --at on them; -1 to go on. */
static int anneal_schedule(const sim_cli *c, const double *ends, int nends, double step,
                           gw_schedule *sched)
{
  gw_status st = gw_schedule_ramps(sched, ends, nends, step);
  if (st != GW_OK) {
    return gw_cli_fail(c->cmd, st);
  }
  if (gw_schedule_check_at(sched, c->run.at, c->run.nat) != GW_OK) {
    return gw_cli_usage_error(c->cmd, "%s", gw_error_message());
  }
  return -1;
}

static int anneal_points(sim_cli *c, gw_opt *opts, sim_sweep *sw);

/* sim anneal, or with sweep (sim sweep anneal) a list of ramp steps. */
static int anneal_main(const gw_cmd_info *cmd, int argc, char **argv)
{
  int sweep = cmd == &sweep_anneal_cmd;
  gw_opt opts[] = {RUN_OPTS,
                   {"ramp", 0, "LIST", "0.05,1.0,0.05,1.0", "ramp end points (comma list)", NULL},
                   {"step", 0, "DA", "0.002",
                    "amplitude change per shake (the ramps may imply at most 10^8 shakes)", NULL},
                   {"at", 0, "LIST", NULL, "also write frames nearest these amplitudes", NULL},
                   SIM_KNOB_OPTS,
                   {"steps", 0, "LIST", NULL, "the sweep's points: ramp steps (comma list)", NULL},
                   SWEEP_BED_OPTS,
                   {0}};
  if (!sweep) {
    *gw_cli_opt(opts, "steps") = (gw_opt){0};
  }
  char *pos[argc > 0 ? argc : 1];
  sim_cli c;
  sim_sweep sw = {0};
  int npos, rc = sim_begin(cmd, opts, argc, argv, &npos, pos, &c);
  if (rc >= 0) {
    return rc;
  }
  if (sweep && gw_cli_opt(opts, "step")->value) {
    return gw_cli_usage_error(c.cmd, "a sweep takes --steps LIST, not --step");
  }
  if (sweep && (rc = parse_points(&c, "steps", gw_cli_str(opts, "steps"), "step", &sw)) >= 0) {
    free_sweep(&sw);
    return rc;
  }
  rc = anneal_points(&c, opts, sweep ? &sw : NULL);
  if (rc < 0 && (rc = finish_run_opts(&c, opts, npos, pos)) < 0) {
    rc = run_protocol(&c, opts);
  }
  free_sweep(&sw);
  return rc;
}

/* The ramps and --at of anneal, with one step (sw NULL) or each of a sweep's; -1 to go on. */
static int anneal_points(sim_cli *c, gw_opt *opts, sim_sweep *sw)
{
  int rc;
  double ends[GW_MAX_RAMP_ENDS], step = 0;
  int nends = 0;
  if ((rc = parse_list(c->cmd, "ramp", gw_cli_str(opts, "ramp"), ends, GW_MAX_RAMP_ENDS, &nends)) >=
          0 ||
      (!sw && (rc = gw_cli_double(c->cmd, opts, "step", &step)) >= 0)) {
    return rc;
  }
  if (gw_cli_str(opts, "at") && (rc = parse_list(c->cmd, "at", gw_cli_str(opts, "at"), c->run.at,
                                                 GW_MAX_AT, &c->run.nat)) >= 0) {
    return rc;
  }
  for (int k = 0; sw && k < sw->nvals; k++) {
    if ((rc = anneal_schedule(c, ends, nends, sw->vals[k], &sw->scheds[k])) >= 0) {
      return rc;
    }
  }
  return anneal_schedule(c, ends, nends, sw ? sw->vals[0] : step, &c->run.sched);
}

static int cmd_anneal(int argc, char **argv)
{
  return anneal_main(&anneal_cmd, argc, argv);
}

/* sim sweep shake|anneal */
static int cmd_sweep(int argc, char **argv)
{
  if (argc >= 2 && !strcmp(argv[1], "shake")) {
    return shake_main(&sweep_shake_cmd, argc - 1, argv + 1);
  }
  if (argc >= 2 && !strcmp(argv[1], "anneal")) {
    return anneal_main(&sweep_anneal_cmd, argc - 1, argv + 1);
  }
  int help = argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"));
  if (!help) {
    gw_cli_say("sim sweep", "%s%s%s (valid: shake anneal); see 'granwave sim sweep --help'",
               argc < 2 ? "missing subcommand" : "unknown subcommand '", argc < 2 ? "" : argv[1],
               argc < 2 ? "" : "'");
    return GW_EXIT_USAGE;
  }
  fputs("usage: granwave sim sweep shake|anneal [options]\n\n"
        "  shake    a list of amplitudes (--amplitudes) times the realizations\n"
        "  anneal   a list of ramp steps (--steps) times the realizations\n",
        stdout);
  return GW_EXIT_OK;
}

/* ------------------------------------------------------------------ dispatch */

int gw_cmd_sim_main(int argc, char **argv)
{
  static const char *usage =
      "usage: granwave sim deposit|shake|anneal [options]\n\n"
      "  deposit   build initial loose packings (cooperative or sequential)\n"
      "  shake     shake a bed at constant amplitude\n"
      "  anneal    shake along amplitude ramps (irreversible and reversible branches)\n"
      "  sweep     a grid of shake or anneal runs (amplitudes, ramp steps) x realizations\n\n"
      "Each subcommand takes --help.  The algorithm is a reconstruction of Barker & Mehta's\n"
      "(see sim/README.md); every choice the seed leaves open is an option.\n";
  if (argc < 2) {
    gw_cli_say("sim", "missing subcommand (valid: deposit shake anneal sweep); see 'granwave sim "
                      "--help'");
    return GW_EXIT_USAGE;
  }
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
    fputs(usage, stdout);
    return GW_EXIT_OK;
  }
  static const struct {
    const char *name;
    int (*fn)(int, char **);
  } subs[] = {
      {"deposit", cmd_deposit}, {"shake", cmd_shake}, {"anneal", cmd_anneal}, {"sweep", cmd_sweep}};
  for (size_t k = 0; k < sizeof subs / sizeof *subs; k++) {
    if (!strcmp(argv[1], subs[k].name)) {
      gw_ranks_init(NULL, NULL); /* under mpirun or srun: this process is one rank */
      int rc = subs[k].fn(argc - 1, argv + 1);
      gw_ranks_end();
      return rc;
    }
  }
  gw_cli_say("sim",
             "unknown subcommand '%s' (valid: deposit shake anneal sweep); see 'granwave "
             "sim --help'",
             argv[1]);
  return GW_EXIT_USAGE;
}
