/* cli/cmd_figure.c -- granwave figure NAME: run a sample of samples/ end to end.
 *
 * A figure is the data in samples/NAME/stages.ini: one [section] per stage, a granwave
 * command (sim, analyze, plot, render, ...) called in process, with ${param} substitutions
 * from params.ini, the files it reads and the files it writes (the format is in
 * samples/README.md).  This file turns those templates into stages in two passes:
 * (1) make every stage of every sample, which checks every file:line at once and marks
 * the parameters used (a key of params.ini that no stage uses is an error, not a silent
 * typo); (2) pick the stages of figure NAME -- its own (or those naming it in figures =)
 * and, before each one, the stages that write its inputs -- and make them again, now
 * writing the scene copies they need.  Samples share stages through OUT/ (front reads
 * the fig1-3 ensembles and the fig4 anneal); the runner in figure_run.c skips every stage
 * whose stamp shows the same command and unchanged inputs.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "figure.h"

int gw_cmd_sim_main(int argc, char **argv);
int gw_cmd_analyze_main(int argc, char **argv);
int gw_cmd_plot_main(int argc, char **argv);
int gw_cmd_render_main(int argc, char **argv);

static const gw_cmd_info cmd = {
    "figure", "NAME [-o DIR] [--small] [--quiet]",
    "Reproduce a figure of the paper end to end: simulate, analyse, plot (and render).",
    "NAME is one of\n"
    "  fig1-3  constant shaking at A = 0.05 and 0.5, an ensemble: <phi>(t), Z(t) and the\n"
    "          normalised product (fig1.png, fig2.png, fig3.png), compaction-law fits\n"
    "  fig4    the annealed run 0.05 -> 1 -> 0.05 -> 1: phi against A (fig4.png from the\n"
    "          ensemble, fig4-single.png from the one realization Fig. 5 shows)\n"
    "  fig5    the Fig. 5 strips (render strip --scene samples/fig5/*.ini: height.png,\n"
    "          class.png, psi6.png), with the fig4 realization, its structure classes and\n"
    "          its in-layer order psi6; and its Fig. 4 curve\n"
    "  front   the consolidation front and the crystalline front against shake, the\n"
    "          layer-resolved order of the anneal (front/order-layers.csv, the ordered\n"
    "          front per frame in order-summary.csv and order.json, ordered-front.png),\n"
    "          and the consolidation-wave model against the simulation\n"
    "  all     every one of the above\n"
    "or another folder of SAMPLES with a stages.ini.  Each figure's stages are\n"
    "SAMPLES/NAME/stages.ini (built into granwave when that file is absent; the format\n"
    "is in samples/README.md); a figure also runs the stages that write its inputs.\n"
    "Outputs go to DIR/NAME/ (fig5 also uses DIR/fig4/ and DIR/front/).  A stage whose\n"
    "command and inputs (size and mtime) match its stamp in DIR/NAME/.stamps/ and whose\n"
    "outputs exist is reused.  Parameters: SAMPLES/NAME/params.ini, section [full] or\n"
    "[small], over built-in defaults of the same values.  Progress goes to stderr.  A\n"
    "compaction fit that does not converge is recorded (fit-A*.json with converged=false\n"
    "and why, one warning line), not a failed stage; so is an amplitude whose beds show\n"
    "no resolvable consolidation front (front/model-front-A*.json with \"front\": null\n"
    "and why, the model columns empty, its curve \"(no data)\" in the model plots).\n"
    "Exit status: 0 success, 1 runtime error (a stage failed, a bad stages.ini),\n"
    "2 usage error (also a bad params.ini)."};

/* the commands a stage may call */
static const struct {
  const char *name;
  int (*run)(int, char **);
} commands[] = {{"sim", gw_cmd_sim_main},   {"analyze", gw_cmd_analyze_main},
                {"plot", gw_cmd_plot_main}, {"render", gw_cmd_render_main},
                {"info", gw_cmd_info_main}, {"convert", gw_cmd_convert_main}};

enum { MAX_VARS = 16, MAX_WORDS = 32, WORD = 768 };

/* where the templates are made into stages */
typedef struct fig_ctx {
  fig_sample *all;
  int nall;
  const char *out, *samples;
  int quiet;
  int effects;   /* pass 2: write the scene copies */
  fig_sample *s; /* the sample and line being made, for messages */
  const fig_tmpl *t;
  const fig_line *line;
  int nvar; /* the variables: out, samples, quiet, i, foreach's and for's, scene */
  char var[MAX_VARS][32], val[MAX_VARS][800];
} fig_ctx;

/* set the error "FILE:LINE: message" for the current line (or stage header); -1 */
static int bad(const fig_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int bad(const fig_ctx *c, const char *fmt, ...)
{
  char msg[600];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  gw_error_at(GW_ERR_FORMAT, c->s->file, c->line ? c->line->line : c->t->line, "%s", msg);
  return -1;
}

static fig_sample *sample_named(const fig_ctx *c, const char *name, size_t len)
{
  for (int k = 0; k < c->nall; k++) {
    if (strlen(c->all[k].name) == len && !strncmp(c->all[k].name, name, len)) {
      return &c->all[k];
    }
  }
  return NULL;
}

/* set variable var (the latest one of a name wins); -1 when there are too many */
static int set_var(fig_ctx *c, const char *var, const char *val)
{
  if (c->nvar == MAX_VARS || strlen(val) >= sizeof c->val[0]) {
    return bad(c, "more than %d variables, or too long a value for ${%s}", MAX_VARS, var);
  }
  snprintf(c->var[c->nvar], sizeof c->var[0], "%s", var);
  snprintf(c->val[c->nvar++], sizeof c->val[0], "%s", val);
  return 0;
}

/* bind var to item k of list */
static int bind(fig_ctx *c, const char *var, const char *list, int k)
{
  char item[256];
  return set_var(c, var, fig_list_item(list, k, item, sizeof item));
}

/* the value of a name: a variable, a parameter of this sample or (SAMPLE.KEY) of
 * another; NULL with the error set */
static const char *lookup(fig_ctx *c, const char *name)
{
  for (int k = c->nvar - 1; k >= 0; k--) {
    if (!strcmp(c->var[k], name)) {
      return c->val[k];
    }
  }
  const char *dot = strchr(name, '.'), *key = dot ? dot + 1 : name;
  fig_sample *s = dot ? sample_named(c, name, (size_t)(dot - name)) : c->s;
  if (!s) {
    return bad(c, "unknown sample \"%.*s\" in ${%s}", (int)(dot - name), name, name), NULL;
  }
  const char *v = fig_param(s, key);
  return v ? v
           : (bad(c, "unknown parameter ${%s} (not in %s/%s/params.ini)", name, c->samples,
                  s->name),
              NULL);
}

/* append n bytes of src to dst (size, m used); -1 when it does not fit */
static int put(char *dst, size_t size, size_t *m, const char *src, size_t n)
{
  if (*m + n >= size) {
    return -1;
  }
  memcpy(dst + *m, src, n);
  *m += n;
  dst[*m] = '\0';
  return 0;
}

/* ${LIST:TEXT}: TEXT for each item of LIST, '*' standing for the item, joined by commas */
static int expand_map(fig_ctx *c, const char *expr, const char *colon, char *out, size_t size)
{
  char name[64], item[256];
  snprintf(name, sizeof name, "%.*s", (int)(colon - expr), expr);
  const char *list = lookup(c, name), *text = colon + 1;
  size_t m = 0;
  out[0] = '\0';
  for (int k = 0; list && k < fig_list_count(list); k++) {
    fig_list_item(list, k, item, sizeof item);
    if ((k && put(out, size, &m, ",", 1)) != 0) {
      return bad(c, "${%s} is too long", expr);
    }
    for (const char *p = text; *p; p++) {
      if (*p == '*' ? put(out, size, &m, item, strlen(item)) : put(out, size, &m, p, 1)) {
        return bad(c, "${%s} is too long", expr);
      }
    }
  }
  return list ? 0 : -1;
}

/* ${A+B+...}: the sum of integers and names of integers */
static int expand_sum(fig_ctx *c, const char *expr, char *out, size_t size)
{
  long long sum = 0;
  for (const char *p = expr; *p;) {
    char term[64];
    size_t n = strcspn(p, "+");
    snprintf(term, sizeof term, "%.*s", (int)n, p);
    long long v;
    const char *text = gw_parse_ll(term, &v) == GW_OK ? term : lookup(c, term);
    if (!text) {
      return -1;
    }
    if (gw_parse_ll(text, &v) != GW_OK) {
      return bad(c, "${%s}: %s = \"%s\" is not an integer", expr, term, text);
    }
    sum += v;
    p += n + (p[n] == '+');
  }
  snprintf(out, size, "%lld", sum);
  return 0;
}

/* the text of in with every ${...} replaced, into out */
static int subst(fig_ctx *c, const char *in, char *out, size_t size)
{
  size_t m = 0;
  out[0] = '\0';
  for (const char *p = in; *p;) {
    const char *start = strstr(p, "${"), *end = start ? strchr(start, '}') : NULL;
    size_t lit = start ? (size_t)(start - p) : strlen(p);
    if (put(out, size, &m, p, lit) != 0) {
      return bad(c, "\"%s\" is too long", in);
    }
    if (!start) {
      break;
    }
    if (!end) {
      return bad(c, "\"${\" without \"}\" in \"%s\"", in);
    }
    char expr[256], val[2048];
    snprintf(expr, sizeof expr, "%.*s", (int)(end - start - 2), start + 2);
    const char *colon = strchr(expr, ':'), *v = val;
    int rc = colon               ? expand_map(c, expr, colon, val, sizeof val)
             : strchr(expr, '+') ? expand_sum(c, expr, val, sizeof val)
                                 : ((v = lookup(c, expr)) ? 0 : -1);
    if (rc != 0) {
      return -1;
    }
    if (put(out, size, &m, v, strlen(v)) != 0) {
      return bad(c, "\"%s\" is too long", in);
    }
    p = end + 1;
  }
  return 0;
}

/* split text into words at blanks outside ${...} and "..." (the quotes are dropped) */
static int split(const fig_ctx *c, const char *text, char (*w)[WORD])
{
  int n = 0;
  for (const char *p = text;;) {
    p += strspn(p, " \t");
    if (!*p) {
      return n;
    }
    if (n == MAX_WORDS) {
      return bad(c, "more than %d words on a line", MAX_WORDS);
    }
    size_t m = 0;
    for (int quote = 0, brace = 0; *p && (quote || brace || !strchr(" \t", *p)); p++) {
      quote ^= *p == '"' && !brace;
      brace = (brace || (p[0] == '$' && p[1] == '{')) && *p != '}';
      if ((*p != '"' || brace) && m + 1 == WORD) {
        return bad(c, "a word longer than %d characters", WORD - 1);
      }
      if (*p != '"' || brace) {
        w[n][m++] = *p;
      }
    }
    w[n++][m] = '\0';
  }
}

/* the line of key in template t, or NULL */
static const fig_line *find_line(const fig_sample *s, const fig_tmpl *t, const char *key)
{
  for (int k = t->first; k < t->first + t->n; k++) {
    if (!strcmp(s->line[k].key, key)) {
      return &s->line[k];
    }
  }
  return NULL;
}

/* foreach = X in LIST, Y in LIST2, ...: bind item k of each; returns the count of the
 * first list (the stage's number of instances), -1 on error */
static int bind_foreach(fig_ctx *c, const fig_line *l, int k)
{
  char w[MAX_WORDS][WORD];
  int n = split(c, l->value, w), count = -1;
  if (n > 0 && n % 3 != 0) {
    return bad(c, "foreach: expected NAME in LIST, NAME in LIST ...");
  }
  for (int j = 0; j + 2 < n; j += 3) {
    size_t len = strlen(w[j + 2]);
    w[j + 2][len - (w[j + 2][len - 1] == ',')] = '\0';
    if (strcmp(w[j + 1], "in")) {
      return bad(c, "foreach: expected NAME in LIST, NAME in LIST ...");
    }
    const char *list = lookup(c, w[j + 2]);
    if (!list || bind(c, w[j], list, k) != 0) {
      return -1;
    }
    count = count < 0 ? fig_list_count(list) : count;
  }
  return n < 0 ? -1 : count < 0 ? bad(c, "foreach: expected NAME in LIST") : count;
}

/* when = X OP Y: 1 true, 0 false, -1 on error */
static int when(fig_ctx *c, const fig_line *l)
{
  char text[512], op[3] = "";
  double a, b;
  int used = 0;
  if (subst(c, l->value, text, sizeof text) != 0) {
    return -1;
  }
  if (sscanf(text, "%lf %2[<>=!] %lf %n", &a, op, &b, &used) != 3 || text[used]) {
    return bad(c, "when: expected NUMBER OP NUMBER (OP one of < <= > >= == !=), not \"%s\"", text);
  }
  static const char *const ops[] = {"<", "<=", ">", ">=", "==", "!="};
  int truth[] = {a<b, a <= b, a> b, a >= b, a == b, a != b};
  for (int k = 0; k < 6; k++) {
    if (!strcmp(op, ops[k])) {
      return truth[k];
    }
  }
  return bad(c, "when: unknown comparison \"%s\"", op);
}

/* scene = SCENE TRAJECTORY: ${scene} is the scene file to render it (figure_scene.c); a
 * stage whose scene file is not here is skipped */
static int scene(fig_ctx *c, fig_stage *st, char (*w)[WORD], int n)
{
  if (n != 2) {
    return bad(c, "scene: expected SCENE-FILE TRAJECTORY");
  }
  struct stat sb;
  char copies[800], use[WORD];
  memcpy(use, w[0], WORD);
  if (stat(w[0], &sb) != 0) {
    st->skip_reason = "no scene file here (run from the repository root or give --samples DIR)";
  }
  snprintf(copies, sizeof copies, "%s/%s/scenes", c->out, c->s->name);
  if (c->effects && !st->skip_reason && fig_scene_for(w[0], w[1], copies, use, sizeof use)) {
    return bad(c, "%s", gw_error_message());
  }
  return set_var(c, "scene", use);
}

/* the entry point of command name; NULL with the error set */
static int (*command(fig_ctx *c, const char *name))(int, char **)
{
  for (size_t k = 0; k < sizeof commands / sizeof commands[0]; k++) {
    if (!strcmp(commands[k].name, name)) {
      return commands[k].run;
    }
  }
  bad(c, "unknown command \"%s\" (valid: sim, analyze, plot, render, info, convert)", name);
  return NULL;
}

/* one line of command, arg+in, in, out, scene or figures; "... for X in LIST" at the end of
 * an arg+in, in or out line repeats it for each item */
static int add_line(fig_ctx *c, fig_stage *st, const fig_line *l)
{
  char w[MAX_WORDS][WORD], sub[MAX_WORDS][WORD];
  int n = split(c, l->value, w), loop = 0, items = 1;
  const char *list = NULL;
  if (n >= 5 && strcmp(l->key, "command") && !strcmp(w[n - 4], "for") && !strcmp(w[n - 2], "in")) {
    if (!(list = lookup(c, w[n - 1]))) {
      return -1;
    }
    loop = 1, items = fig_list_count(list), n -= 4;
  }
  int is_arg = !strcmp(l->key, "command") || !strcmp(l->key, "arg+in");
  if (n >= 0 && is_arg && strcmp(l->key, "command") && !st->argc) {
    return bad(c, "arg+in before the command");
  }
  for (int k = 0; n >= 0 && k < items; k++) {
    if (loop && bind(c, w[n + 1], list, k) != 0) {
      return -1;
    }
    for (int j = 0; j < n; j++) {
      if (subst(c, w[j], sub[j], WORD) != 0) {
        return -1;
      }
      if (!strcmp(l->key, "figures") && !sample_named(c, sub[j], strlen(sub[j]))) {
        return bad(c, "figures: no sample \"%s\"", sub[j]);
      }
      int in = !strcmp(l->key, "in") || !strcmp(l->key, "arg+in");
      if (sub[j][0] && ((is_arg && fig_stage_add(st, FIG_ARG, sub[j])) ||
                        (in && fig_stage_add(st, FIG_IN, sub[j])) ||
                        (!strcmp(l->key, "out") && fig_stage_add(st, FIG_OUT, sub[j])))) {
        return bad(c, "%s", gw_error_message());
      }
    }
    c->nvar -= loop;
  }
  return n < 0 ? -1 : !strcmp(l->key, "scene") ? scene(c, st, sub, n) : 0;
}

/* start making (an instance of) template t: the built-in variables, index item */
static int start(fig_ctx *c, fig_sample *s, const fig_tmpl *t, int item)
{
  char i[16];
  snprintf(i, sizeof i, "%d", item);
  c->s = s, c->t = t, c->line = NULL, c->nvar = 0;
  return set_var(c, "out", c->out) || set_var(c, "samples", c->samples) ||
         set_var(c, "quiet", c->quiet ? "--quiet" : "") || set_var(c, "i", i);
}

/* make instance item of template ti of sample si into st: 1 made, 0 made but off
 * (when = false), -1 on error (set) */
static int make_stage(fig_ctx *c, int si, int ti, int item, fig_stage *st)
{
  fig_sample *s = &c->all[si];
  const fig_tmpl *t = &s->tmpl[ti];
  memset(st, 0, sizeof *st);
  st->sample = si, st->tmpl = ti, st->item = item;
  const fig_line *fe = find_line(s, t, "foreach"), *wh = find_line(s, t, "when");
  if (start(c, s, t, item) != 0 || (fe && (c->line = fe, bind_foreach(c, fe, item)) < 0)) {
    return -1;
  }
  int ok = wh ? (c->line = wh, when(c, wh)) : 1;
  if (ok < 0) {
    return -1;
  }
  char title[256], name[400], dir[700];
  c->line = NULL;
  if (subst(c, t->title, title, sizeof title) != 0) {
    return -1;
  }
  snprintf(name, sizeof name, "%s: %s", s->name, title);
  snprintf(dir, sizeof dir, "%s/%s", c->out, s->name);
  fig_stage_name(st, name, dir);
  for (int k = t->first; k < t->first + t->n; k++) {
    c->line = &s->line[k];
    if (strcmp(c->line->key, "foreach") && strcmp(c->line->key, "when") &&
        add_line(c, st, c->line) != 0) {
      return -1;
    }
  }
  c->line = find_line(s, t, "command");
  if (!c->line) {
    return bad(c, "stage [%s] has no command", t->title);
  }
  if (!st->argc) {
    return bad(c, "an empty command");
  }
  st->run = command(c, st->argv[0]);
  if (!st->run) {
    return -1;
  }
  st->run = st->skip_reason ? NULL : st->run; /* its scene file is not here */
  return ok; /* a stage whose when = is false is made all the same: it uses parameters */
}

/* the number of instances of template ti of sample si (its foreach count, or 1) */
static int instances(fig_ctx *c, int si, int ti)
{
  fig_sample *s = &c->all[si];
  const fig_line *fe = find_line(s, &s->tmpl[ti], "foreach");
  if (start(c, s, &s->tmpl[ti], 0) != 0) {
    return -1;
  }
  c->line = fe;
  return fe ? bind_foreach(c, fe, 0) : 1;
}

/* the stage of plan that writes path, or NULL */
static fig_stage *producer(const fig_plan *all, const char *path)
{
  for (int k = 0; k < all->n; k++) {
    for (int j = 0; j < all->st[k]->nout; j++) {
      if (!strcmp(all->st[k]->out[j], path)) {
        return all->st[k];
      }
    }
  }
  return NULL;
}

/* the error for stage st (at its header) */
static int bad_stage(fig_ctx *c, const fig_stage *st, const char *what, const char *name)
{
  c->s = &c->all[st->sample], c->t = &c->s->tmpl[st->tmpl], c->line = NULL;
  return bad(c, "stage \"%s\" %s \"%s\"", st->name, what, name);
}

/* make instance item of template ti of sample si and keep it in all; -1 on error */
static int keep_stage(fig_ctx *c, fig_plan *all, int si, int ti, int item)
{
  fig_stage *st = all->n < FIG_MAX_STAGES ? calloc(1, sizeof *st) : NULL;
  if (!st) {
    gw_error(GW_ERR_NOMEM, "more than %d stages, or out of memory", FIG_MAX_STAGES);
    return -1;
  }
  int rc = make_stage(c, si, ti, item, st);
  for (int k = 0; rc > 0 && k < all->n; k++) { /* they would share a stamp */
    rc = strcmp(all->st[k]->name, st->name) ? 1
                                            : bad_stage(c, st, "has the name of",
                                                        "an "
                                                        "earlier stage");
  }
  for (int j = 0; rc > 0 && j < st->nout; j++) {
    rc = !producer(all, st->out[j]) ? 1
                                    : bad_stage(c, st,
                                                "writes a file an earlier stage "
                                                "writes:",
                                                st->out[j]);
  }
  if (rc > 0) {
    all->st[all->n++] = st;
    return 0;
  }
  free(st);
  return rc < 0 ? -1 : 0;
}

/* every stage of every sample into all */
static int make_all(fig_ctx *c, fig_plan *all)
{
  for (int si = 0; si < c->nall; si++) {
    for (int ti = 0; ti < c->all[si].ntmpl; ti++) {
      int n = instances(c, si, ti);
      for (int item = 0; item < n; item++) {
        if (keep_stage(c, all, si, ti, item) != 0) {
          return -1;
        }
      }
      if (n < 0) {
        return -1;
      }
    }
  }
  return 0;
}

/* 1 when st belongs to figure name: it is its sample's, or it names it in figures = */
static int member(fig_ctx *c, const fig_stage *st, const char *name)
{
  const fig_sample *s = &c->all[st->sample];
  const fig_line *l = find_line(s, &s->tmpl[st->tmpl], "figures");
  if (!l) {
    return !strcmp(name, "all") || !strcmp(name, s->name);
  }
  char w[MAX_WORDS][WORD];
  int n = split(c, l->value, w);
  for (int k = 0; k < n; k++) {
    if (!strcmp(w[k], name) || !strcmp(name, "all")) {
      return 1;
    }
  }
  return 0;
}

/* append st to plan after the stages that write its inputs */
static int pick(fig_ctx *c, const fig_plan *all, fig_plan *plan, fig_stage *st)
{
  if (st->mark == 1) {
    return bad_stage(c, st, "reads, through the stages before it, a file it writes:", st->out[0]);
  }
  if (st->mark == 0) {
    st->mark = 1;
    for (int k = 0; k < st->nin; k++) {
      fig_stage *p = producer(all, st->in[k]);
      if (p && pick(c, all, plan, p) != 0) {
        return -1;
      }
    }
    st->mark = 2;
    plan->st[plan->n++] = st;
  }
  return 0;
}

/* the stages of figure name in order, made again with their side effects (pass 2) */
static int pick_figure(fig_ctx *c, const fig_plan *all, fig_plan *plan, const char *name)
{
  for (int k = 0; k < all->n; k++) {
    if (member(c, all->st[k], name) && pick(c, all, plan, all->st[k]) != 0) {
      return -1;
    }
  }
  c->effects = 1;
  for (int k = 0; k < plan->n; k++) {
    fig_stage *st = plan->st[k];
    if (make_stage(c, st->sample, st->tmpl, st->item, st) < 0) {
      return -1;
    }
  }
  return 0;
}

/* print where the figures (and movies) are */
static void report(const fig_plan *plan)
{
  for (int k = 0; k < plan->n; k++) {
    const fig_stage *s = plan->st[k];
    for (int j = 0; j < s->nout; j++) {
      const char *dot = strrchr(s->out[j], '.');
      if (dot && (!strcmp(dot, ".png") || !strcmp(dot, ".mp4")) && s->run) {
        gw_cli_say("figure", "output: %s", s->out[j]);
      }
    }
  }
}

/* the figure names for messages: "fig1-3, fig4, ..., all" */
static void names(const fig_ctx *c, char *buf, size_t size)
{
  size_t m = 0;
  for (int k = 0; k < c->nall && m < size; k++) {
    m += (size_t)snprintf(buf + m, size - m, "%s, ", c->all[k].name);
  }
  snprintf(buf + (m < size ? m : 0), size - (m < size ? m : 0), "all");
}

/* the header line: what runs, from which parameters, where */
static void header(const fig_ctx *c, const char *name, int small)
{
  char from[4096] = "";
  for (int k = 0, m = 0, first = 1; k < c->nall && m < (int)sizeof from; k++) {
    if (c->all[k].params.n) {
      m += snprintf(from + m, sizeof from - (size_t)m, "%s %s", first ? "" : ",",
                    c->all[k].params.source);
      first = 0;
    }
  }
  gw_cli_say("figure", "%s%s, parameters from%s; outputs in %s/", name, small ? " (small)" : "",
             from, c->out);
}

/* load, make and pick; returns an exit status (-1: go on and run plan) */
static int prepare(fig_ctx *c, fig_plan *all, fig_plan *plan, const char *name, int small)
{
  char valid[400];
  if ((c->nall = fig_samples_load(c->all, FIG_MAX_SAMPLES, c->samples, name)) < 0) {
    return GW_EXIT_RUNTIME;
  }
  names(c, valid, sizeof valid);
  if (strcmp(name, "all") && !sample_named(c, name, strlen(name))) {
    return gw_cli_usage_error(&cmd, "unknown figure \"%s\" (valid: %s)", name, valid);
  }
  for (int k = 0; k < c->nall; k++) {
    int rc = fig_params_load(&c->all[k], c->samples, small);
    if (rc != 0) {
      return rc;
    }
  }
  if (make_all(c, all) != 0) {
    gw_cli_say("figure", "%s", gw_error_message());
    return GW_EXIT_RUNTIME;
  }
  for (int k = 0; k < c->nall; k++) {
    int rc = fig_params_unused(&c->all[k]);
    if (rc != 0) {
      return rc;
    }
  }
  if (pick_figure(c, all, plan, name) != 0) {
    gw_cli_say("figure", "%s", gw_error_message());
    return GW_EXIT_RUNTIME;
  }
  if (!c->quiet) {
    header(c, name, small);
  }
  return -1;
}

int gw_cmd_figure_main(int argc, char **argv)
{
  gw_opt opts[] = {
      {"out", 'o', "DIR", "out", "output root: figures go to DIR/NAME/", NULL},
      {"samples", 0, "DIR", "samples", "folder of the samples' stages.ini and params.ini", NULL},
      {"small", 0, NULL, NULL, "the CI sizes (N of a few hundred, fewer shakes)", NULL},
      {"force", 0, NULL, NULL, "run every stage even when it is up to date", NULL},
      {"quiet", 'q', NULL, NULL, "no progress lines (${quiet} is --quiet)", NULL},
      {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0) {
    return rc;
  }
  if (npos != 1) {
    return gw_cli_usage_error(&cmd, "give one figure NAME");
  }
  fig_ctx c = {.out = gw_cli_str(opts, "out"),
               .samples = gw_cli_str(opts, "samples"),
               .quiet = gw_cli_flag(opts, "quiet"),
               .all = calloc(FIG_MAX_SAMPLES, sizeof(fig_sample))};
  fig_plan all = {0}, plan = {.quiet = c.quiet, .force = gw_cli_flag(opts, "force")};
  if (!c.all) {
    gw_cli_say("figure", "out of memory");
    return GW_EXIT_RUNTIME;
  }
  rc = prepare(&c, &all, &plan, pos[0], gw_cli_flag(opts, "small"));
  if (rc < 0) {
    rc = fig_plan_run(&plan);
    if (rc == GW_EXIT_OK && !c.quiet) {
      report(&plan);
    }
  }
  for (int k = 0; k < all.n; k++) {
    free(all.st[k]);
  }
  fig_samples_free(c.all, c.nall);
  free(c.all);
  return rc;
}
