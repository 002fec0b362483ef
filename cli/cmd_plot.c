/* cli/cmd_plot.c -- granwave plot: PNG figures of analysis tables (the paper's Figs. 1-4).
 *
 * Each figure reads the CSV tables of analyze bulk (ensemble tables give error bars;
 * per-frame tables give bare curves) and draws them with PLplot through gw_plot_png.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "gw_analyze.h"

static const gw_cmd_info cmd = {
    "plot", "KIND [options] -o FIG.png TABLE...",
    "Draw a PNG figure from analysis tables.  KIND is one of\n"
    "  phi     (fig1)  central-zone phi against t, one curve per table\n"
    "  height  (fig2)  mean height Z against t\n"
    "  product (fig3)  normalised product phi Z / (phi Z)(late) against t\n"
    "  anneal  (fig4)  phi (or the --y column) against A, branches and ramps told apart\n"
    "  xy              any columns: --x, --y and optionally --err",
    "Tables come from analyze bulk: an ensemble table (--ensemble) gives standard-error\n"
    "bars, a per-frame table bare curves.  Curves are labelled by --labels, else by the\n"
    "table's amplitude A, else by its file name.  Empty cells are gaps; a curve with no\n"
    "finite point is drawn as none, its label followed by \"(no data)\"."};

/* what one kind of figure draws */
typedef struct plot_kind {
  const char *name, *alias;
  const char *x, *y, *err; /* preferred columns (ensemble table) */
  const char *y_alt;       /* fallback y column (per-frame table), NULL for none */
  const char *xlabel, *ylabel;
} plot_kind;

static const plot_kind kinds[] = {
    {"phi", "fig1", "shake", "phi_mean", "phi_stderr", "phi", "t (shakes)",
     "<φ> in the central zone 0.2Z-1.8Z"},
    {"height", "fig2", "shake", "Z_mean", "Z_stderr", "Z", "t (shakes)",
     "mean height Z (diameters)"},
    {"product", "fig3", "shake", "product_norm", "product_norm_stderr", NULL, "t (shakes)",
     "<φZ> / <φZ>(late)"},
    {"anneal", "fig4", "A", "phi_mean", "phi_stderr", "phi", "shaking amplitude A",
     "<φ> in the central zone 0.2Z-1.8Z"},
    {"xy", NULL, NULL, NULL, NULL, NULL, NULL, NULL},
};
enum { NKINDS = sizeof kinds / sizeof kinds[0], MAX_SERIES = 16 };

/* Curves being assembled, with the arrays they own. */
typedef struct plot_set {
  int n;
  gw_plot_series s[MAX_SERIES];
  double *buf[MAX_SERIES]; /* x, y, err of series k, 3 x n */
  char label[MAX_SERIES][128];
} plot_set;

static const plot_kind *find_kind(const char *name)
{
  for (int k = 0; k < NKINDS; k++) {
    if (!strcmp(name, kinds[k].name) || (kinds[k].alias && !strcmp(name, kinds[k].alias))) {
      return &kinds[k];
    }
  }
  return NULL;
}

/* label of table i: from --labels, the table's A, or its file name */
static void table_label(const char *labels, int i, const gw_table *t, const char *path, char *out,
                        size_t size)
{
  const char *p = labels;
  for (int k = 0; p && k < i; k++) {
    p = strchr(p, ',');
    p = p ? p + 1 : NULL;
  }
  if (p && *p) {
    size_t len = strcspn(p, ",");
    snprintf(out, size, "%.*s", (int)len, p);
    return;
  }
  int ca = gw_table_col(t, "A");
  double a = ca >= 0 && t->nrow ? gw_table_num(t, 0, ca) : NAN;
  if (isfinite(a)) {
    snprintf(out, size, "A = %g", a);
    return;
  }
  const char *slash = strrchr(path, '/');
  snprintf(out, size, "%s", slash ? slash + 1 : path);
}

/* add a series from the rows of t on one branch and ramp (all rows when branch is NULL) */
static gw_status add_series(plot_set *ps, const gw_table *t, int cx, int cy, int ce, int cb, int cr,
                            const char *branch, const char *ramp, const char *label)
{
  if (ps->n == MAX_SERIES) {
    return gw_error(GW_ERR_ARG, "at most %d curves in one figure", MAX_SERIES);
  }
  int k = ps->n;
  double *b = malloc(3 * (t->nrow + 1) * sizeof *b);
  if (!b) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a curve");
  }
  size_t m = 0, n1 = t->nrow + 1, drawn = 0;
  for (size_t r = 0; r < t->nrow; r++) {
    int other =
        branch && (strcmp(gw_table_str(t, r, cb), branch) || strcmp(gw_table_str(t, r, cr), ramp));
    if (other) {
      continue;
    }
    b[m] = gw_table_num(t, r, cx);
    b[n1 + m] = gw_table_num(t, r, cy);
    b[2 * n1 + m] = ce >= 0 ? gw_table_num(t, r, ce) : NAN;
    drawn += isfinite(b[m]) && isfinite(b[n1 + m]);
    m++;
  }
  ps->buf[k] = b;
  // a curve with no finite point (e.g. a model without a front) keeps its legend entry,
  // which says why nothing is drawn instead of showing a line that is not there
  snprintf(ps->label[k], sizeof ps->label[k], "%s%s", label, drawn ? "" : " (no data)");
  ps->s[k] = (gw_plot_series){.label = ps->label[k],
                              .n = m,
                              .x = b,
                              .y = b + n1,
                              .yerr = ce >= 0 ? b + 2 * n1 : NULL,
                              .symbol_only = 0};
  ps->n++;
  return GW_OK;
}

/* item i of a comma list into buf (the last item repeats; an empty item is NULL) */
static const char *list_item(const char *list, int i, char *buf, size_t size)
{
  const char *p = list;
  for (int k = 0; p && k < i && strchr(p, ','); k++) {
    p = strchr(p, ',') + 1;
  }
  if (!p) {
    return NULL;
  }
  snprintf(buf, size, "%.*s", (int)strcspn(p, ","), p);
  return buf[0] ? buf : NULL;
}

/* the columns of a kind in table i, t, or an error naming what is missing */
static gw_status kind_columns(const plot_kind *kd, gw_opt *opts, int i, const gw_table *t,
                              const char *path, int *cx, int *cy, int *ce)
{
  char ybuf[128], ebuf[128];
  const char *x = kd->x ? kd->x : gw_cli_str(opts, "x");
  // anneal draws any column against A when --y names one (the ordered front, say)
  int own = kd->y && !(strcmp(kd->name, "anneal") == 0 && gw_cli_str(opts, "y"));
  const char *y = own ? kd->y : list_item(gw_cli_str(opts, "y"), i, ybuf, sizeof ybuf);
  const char *e = own ? kd->err : list_item(gw_cli_str(opts, "err"), i, ebuf, sizeof ebuf);
  if (!y) {
    return gw_error(GW_ERR_ARG, "--y names no column for table %d (%s)", i + 1, path);
  }
  *cx = gw_table_col(t, x);
  *cy = gw_table_col(t, y);
  *ce = e ? gw_table_col(t, e) : -1;
  if (*cy < 0 && kd->y_alt && own) {
    *cy = gw_table_col(t, kd->y_alt);
    *ce = -1;
  }
  if (*cx < 0 || *cy < 0) {
    return gw_error(GW_ERR_FORMAT, "%s has no column %s (or %s)%s", path, *cx < 0 ? x : y,
                    *cx < 0 ? x : (kd->y_alt ? kd->y_alt : y),
                    kd->y_alt || *cx < 0 ? "" : ": use an ensemble table from analyze bulk");
  }
  return GW_OK;
}

/* Fig. 4: one curve per (branch, ramp), in the order they first appear */
static gw_status add_anneal(plot_set *ps, const gw_table *t, int cx, int cy, int ce,
                            const char *path, const char *prefix)
{
  int cb = gw_table_col(t, "branch"), cr = gw_table_col(t, "ramp");
  if (cb < 0 || cr < 0) {
    return gw_error(GW_ERR_FORMAT, "%s has no branch and ramp columns", path);
  }
  gw_status st = GW_OK;
  for (size_t r = 0; st == GW_OK && r < t->nrow; r++) {
    const char *b = gw_table_str(t, r, cb), *rp = gw_table_str(t, r, cr);
    int seen = 0;
    for (size_t q = 0; q < r && !seen; q++) {
      seen = !strcmp(gw_table_str(t, q, cb), b) && !strcmp(gw_table_str(t, q, cr), rp);
    }
    if (seen) {
      continue;
    }
    char label[128];
    snprintf(label, sizeof label, "%.60s%s%.30s, A %.20s", prefix, *prefix ? ": " : "",
             *b ? b : "no branch", *rp ? rp : "?");
    st = add_series(ps, t, cx, cy, ce, cb, cr, b, rp, label);
  }
  return st;
}

/* read every table and turn it into curves */
static gw_status build_series(const plot_kind *kd, gw_opt *opts, int ntab, char **paths,
                              plot_set *ps)
{
  gw_status st = GW_OK;
  for (int i = 0; st == GW_OK && i < ntab; i++) {
    gw_table *t = NULL;
    st = gw_table_read(paths[i], &t);
    int cx = -1, cy = -1, ce = -1;
    if (st == GW_OK) {
      st = kind_columns(kd, opts, i, t, paths[i], &cx, &cy, &ce);
    }
    char label[128];
    if (st == GW_OK) {
      table_label(gw_cli_str(opts, "labels"), i, t, paths[i], label, sizeof label);
      if (!strcmp(kd->name, "anneal")) {
        st = add_anneal(ps, t, cx, cy, ce, paths[i], ntab > 1 ? label : "");
      } else {
        st = add_series(ps, t, cx, cy, ce, -1, -1, NULL, NULL, label);
      }
    }
    gw_table_free(t);
  }
  return st;
}

/* figure layout from the options */
static int layout(const plot_kind *kd, gw_opt *opts, gw_plot_params *pp)
{
  *pp = gw_plot_params_default();
  long long w = pp->width, h = pp->height;
  int rc;
  if ((rc = gw_cli_long(&cmd, opts, "width", 100, 20000, &w)) >= 0 ||
      (rc = gw_cli_long(&cmd, opts, "height", 100, 20000, &h)) >= 0) {
    return rc;
  }
  pp->width = (int)w;
  pp->height = (int)h;
  pp->title = gw_cli_str(opts, "title");
  pp->xlabel = gw_cli_str(opts, "xlabel") ? gw_cli_str(opts, "xlabel")
                                          : (kd->xlabel ? kd->xlabel : gw_cli_str(opts, "x"));
  pp->ylabel = gw_cli_str(opts, "ylabel") ? gw_cli_str(opts, "ylabel")
                                          : (kd->ylabel ? kd->ylabel : gw_cli_str(opts, "y"));
  pp->xlabel = pp->xlabel ? pp->xlabel : "x";
  pp->ylabel = pp->ylabel ? pp->ylabel : "y";
  pp->logx = gw_cli_flag(opts, "logx");
  static const char *const corners[] = {"tr", "br", "tl", "bl"};
  const char *lg = gw_cli_str(opts, "legend");
  pp->legend_corner = -1;
  for (int k = 0; k < 4; k++) {
    pp->legend_corner = !strcmp(lg, corners[k]) ? k : pp->legend_corner;
  }
  if (pp->legend_corner < 0) {
    return gw_cli_usage_error(&cmd, "--legend must be tr, br, tl or bl, got \"%s\"", lg);
  }
  return -1;
}

int gw_cmd_plot_main(int argc, char **argv)
{
  gw_opt opts[] = {
      {"out", 'o', "FILE", NULL, "output PNG", NULL},
      {"labels", 0, "LIST", NULL, "comma list of curve labels, one per table", NULL},
      {"title", 0, "TEXT", NULL, "figure title", NULL},
      {"xlabel", 0, "TEXT", NULL, "x-axis label", NULL},
      {"ylabel", 0, "TEXT", NULL, "y-axis label", NULL},
      {"x", 0, "COL", NULL, "xy: x column", NULL},
      {"y", 0, "COL", NULL, "xy, anneal: y column (a comma list: one per table, the last repeats)",
       NULL},
      {"err", 0, "COL", NULL, "xy: column of 1-sigma errors (a list, as --y; empty: none)", NULL},
      {"logx", 0, NULL, NULL, "logarithmic t axis", NULL},
      {"legend", 0, "CORNER", "tr", "legend corner: tr, br, tl or bl", NULL},
      {"width", 0, "PX", "1200", "image width in pixels", NULL},
      {"height", 0, "PX", "900", "image height in pixels", NULL},
      {"quiet", 'q', NULL, NULL, "no summary line", NULL},
      {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0) {
    return rc;
  }
  const plot_kind *kd = npos > 0 ? find_kind(pos[0]) : NULL;
  if (!kd) {
    return gw_cli_usage_error(&cmd,
                              npos ? "unknown figure kind \"%s\" (phi, height, product, "
                                     "anneal, xy)"
                                   : "%smissing figure KIND",
                              npos ? pos[0] : "");
  }
  gw_plot_params pp;
  if ((rc = layout(kd, opts, &pp)) >= 0) {
    return rc;
  }
  if (!gw_cli_str(opts, "out") || npos < 2) {
    return gw_cli_usage_error(&cmd, "need -o FIG.png and at least one TABLE");
  }
  if ((rc = gw_cli_binary_output(&cmd, gw_cli_str(opts, "out"))) >= 0) {
    return rc;
  }
  if (!kd->x && (!gw_cli_str(opts, "x") || !gw_cli_str(opts, "y"))) {
    return gw_cli_usage_error(&cmd, "plot xy needs --x COL and --y COL");
  }
  plot_set ps = {0};
  double t0 = gw_clock();
  gw_status st = build_series(kd, opts, npos - 1, pos + 1, &ps);
  if (st == GW_OK) {
    st = gw_plot_png(gw_cli_str(opts, "out"), &pp, ps.n, ps.s);
  }
  for (int k = 0; k < ps.n; k++) {
    free(ps.buf[k]);
  }
  if (st != GW_OK) {
    return gw_cli_runtime_fail(&cmd);
  }
  gw_cli_wrote(&cmd, gw_cli_flag(opts, "quiet"), t0, "%s (%s, %d curve%s)",
               gw_cli_shown(gw_cli_str(opts, "out")), pos[0], ps.n, ps.n == 1 ? "" : "s");
  return GW_EXIT_OK;
}
