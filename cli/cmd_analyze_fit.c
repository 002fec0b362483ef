/* cli/cmd_analyze_fit.c -- granwave analyze fit|model: compaction laws and the
 * consolidation-wave model, fitted to the small CSV tables that bulk and front write. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cli.h"
#include "gw_analyze.h"

/* ----------------------------------------------------------------------- fit */

static const gw_cmd_info fit_cmd = {
    "analyze fit", "[options] --in TABLE.csv -o fit.json",
    "Fit compaction laws to phi(t) from a table: the inverse-logarithmic law of Knight et\n"
    "al. (1995), phi_f - dphi / (1 + B ln(1 + t/tau)), and the stretched exponential\n"
    "phi_inf - (phi_inf - phi_0) exp(-(t/tau)^beta), with 1-sigma errors (covariance\n"
    "scaled by chi2/dof), reduced chi2, AICc, BIC and Akaike weights.",
    "Rows whose x, y (or sigma) are empty are left out.  A law that does not converge is\n"
    "reported in the JSON with converged=false and the reason; the command fails (exit 1,\n"
    "no output) only if no law could be fitted.  With --allow-no-fit that is a result, not\n"
    "a failure: the JSON is written with \"converged\": false at the top, each law's\n"
    "reason, \"preferred\": null, the curves' columns empty, one warning line on stderr\n"
    "and exit 0 (granwave figure fits this way).  \"converged\" at the top is true when\n"
    "at least one law converged."};

/* x, y and sigma of the usable rows */
typedef struct fit_data {
  size_t n;
  double *t, *y, *s; /* s NULL when unweighted */
} fit_data;

/* the column named by option name, or a usage error */
static int fit_column(const gw_table *tab, const char *path, const char *name, int *col)
{
  *col = gw_table_col(tab, name);
  if (*col < 0) {
    gw_error(GW_ERR_FORMAT, "%s has no column \"%s\"", path, name);
    return 0;
  }
  return 1;
}

/* pick the rows with finite values inside [tmin, tmax] */
static gw_status fit_load(const char *path, gw_opt *opts, double tmin, double tmax, fit_data *d)
{
  gw_table *tab;
  gw_status st = gw_table_read(path, &tab);
  if (st != GW_OK) {
    return st;
  }
  const char *sname = gw_cli_str(opts, "sigma");
  int cx, cy, cs = -1;
  if (!fit_column(tab, path, gw_cli_str(opts, "x"), &cx) ||
      !fit_column(tab, path, gw_cli_str(opts, "y"), &cy) ||
      (sname && !fit_column(tab, path, sname, &cs))) {
    gw_table_free(tab);
    return GW_ERR_FORMAT;
  }
  d->t = malloc(3 * (tab->nrow + 1) * sizeof *d->t);
  if (!d->t) {
    gw_table_free(tab);
    return gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
  }
  d->y = d->t + tab->nrow + 1;
  d->s = cs >= 0 ? d->y + tab->nrow + 1 : NULL;
  d->n = 0;
  for (size_t r = 0; r < tab->nrow; r++) {
    double t = gw_table_num(tab, r, cx), y = gw_table_num(tab, r, cy);
    double s = cs >= 0 ? gw_table_num(tab, r, cs) : 1.0;
    if (isfinite(t) && isfinite(y) && isfinite(s) && s > 0.0 && t >= tmin && t <= tmax) {
      d->t[d->n] = t;
      d->y[d->n] = y;
      if (d->s) {
        d->s[d->n] = s;
      }
      d->n++;
    }
  }
  gw_table_free(tab);
  return GW_OK;
}

/* one law's result as JSON */
static cJSON *fit_json_law(gw_law law, gw_status st, const char *why, const gw_law_fit *f,
                           double weight)
{
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "law", gw_law_name(law));
  cJSON_AddBoolToObject(o, "converged", st == GW_OK);
  if (st != GW_OK) {
    cJSON_AddStringToObject(o, "error", why);
    return o;
  }
  cJSON *p = cJSON_AddObjectToObject(o, "parameters");
  for (int k = 0; k < GW_LAW_NP; k++) {
    cJSON *q = cJSON_AddObjectToObject(p, gw_law_param_name(law, k));
    gw_cli_json_num(q, "value", f->p[k]);
    gw_cli_json_num(q, "error", f->err[k]);
  }
  cJSON *cov = cJSON_AddArrayToObject(o, "covariance");
  for (int a = 0; a < GW_LAW_NP; a++) {
    cJSON_AddItemToArray(cov, cJSON_CreateDoubleArray(f->cov + a * GW_LAW_NP, GW_LAW_NP));
  }
  gw_cli_json_num(o, "chi2", f->chi2);
  cJSON_AddNumberToObject(o, "dof", f->dof);
  gw_cli_json_num(o, "chi2_red", f->chi2_red);
  gw_cli_json_num(o, "aicc", f->aic);
  gw_cli_json_num(o, "bic", f->bic);
  gw_cli_json_num(o, "akaike_weight", weight);
  cJSON_AddNumberToObject(o, "iterations", f->iter);
  return o;
}

/* which laws --law names */
static int fit_laws(gw_opt *opts, gw_law *laws, int *nlaw)
{
  const char *l = gw_cli_str(opts, "law");
  *nlaw = 0;
  if (!strcmp(l, "knight") || !strcmp(l, "both")) {
    laws[(*nlaw)++] = GW_LAW_KNIGHT;
  }
  if (!strcmp(l, "kww") || !strcmp(l, "both")) {
    laws[(*nlaw)++] = GW_LAW_KWW;
  }
  if (*nlaw == 0) {
    return gw_cli_usage_error(&fit_cmd, "--law must be knight, kww or both, got \"%s\"", l);
  }
  return -1;
}

/* the fitted curves at the data times, one row per time */
static gw_status fit_write_curve(const char *path, const fit_data *d, int nlaw, const gw_law *laws,
                                 const gw_law_fit *fits, const gw_status *sts)
{
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st != GW_OK) {
    return st;
  }
  fputs("t,y", af.fp);
  for (int k = 0; k < nlaw; k++) {
    fprintf(af.fp, ",%s", gw_law_name(laws[k]));
  }
  fputc('\n', af.fp);
  for (size_t i = 0; i < d->n; i++) {
    gw_csv_num(af.fp, d->t[i], 1);
    gw_csv_num(af.fp, d->y[i], 0);
    for (int k = 0; k < nlaw; k++) {
      gw_csv_num(af.fp, sts[k] == GW_OK ? gw_law_eval(laws[k], fits[k].p, d->t[i]) : NAN, 0);
    }
    fputc('\n', af.fp);
  }
  return gw_afile_commit(&af);
}

/* one warning line for a table no law fits (--allow-no-fit): every law's reason */
static void fit_warn_none(gw_opt *opts, int nlaw, char why[][512])
{
  char all[1200] = "";
  for (int k = 0, m = 0; k < nlaw && m < (int)sizeof all; k++) {
    m += snprintf(all + m, sizeof all - (size_t)m, "%s%s", k ? "; " : "", why[k]);
  }
  gw_cli_say(fit_cmd.name, "warning: %s: no law converged (%s); writing converged=false to %s",
             gw_cli_str(opts, "in"), all, gw_cli_shown(gw_cli_str(opts, "out")));
}

/* fit every law, report each, and write the JSON (and curves) */
static gw_status fit_run(const fit_data *d, gw_opt *opts, int nlaw, const gw_law *laws)
{
  gw_law_fit fits[2];
  gw_status sts[2];
  char why[2][512];
  int nok = 0, allow = gw_cli_flag(opts, "allow-no-fit");
  for (int k = 0; k < nlaw; k++) {
    sts[k] = gw_law_fit_run(laws[k], d->n, d->t, d->y, d->s, &fits[k]);
    snprintf(why[k], sizeof why[k], "%s", sts[k] == GW_OK ? "" : gw_error_message());
    nok += sts[k] == GW_OK;
  }
  // with --allow-no-fit a table no law fits is one warning line, not a line per law
  for (int k = 0; k < nlaw && !(allow && nok == 0); k++) {
    if (sts[k] != GW_OK) {
      gw_cli_say(fit_cmd.name, "%s", why[k]);
    }
  }
  if (nok == 0 && !allow) {
    return gw_error(sts[0],
                    "%s: no law could be fitted: %s (--allow-no-fit writes the "
                    "JSON with converged=false)",
                    gw_cli_str(opts, "in"), why[0]);
  }
  if (nok == 0) {
    fit_warn_none(opts, nlaw, why);
  }
  // Akaike weights over the laws that converged
  gw_law_fit okfits[2];
  double w[2], wk[2] = {NAN, NAN};
  for (int k = 0, j = 0; k < nlaw; k++) {
    if (sts[k] == GW_OK) {
      okfits[j++] = fits[k];
    }
  }
  if (nok > 0) {
    gw_law_akaike_weights(nok, okfits, w);
  }
  for (int k = 0, j = 0; k < nlaw; k++) {
    wk[k] = sts[k] == GW_OK ? w[j++] : NAN;
  }
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "command", "analyze fit");
  cJSON_AddStringToObject(o, "input", gw_cli_str(opts, "in"));
  cJSON_AddStringToObject(o, "x", gw_cli_str(opts, "x"));
  cJSON_AddStringToObject(o, "y", gw_cli_str(opts, "y"));
  if (d->s) {
    cJSON_AddStringToObject(o, "sigma", gw_cli_str(opts, "sigma"));
  }
  cJSON_AddNumberToObject(o, "points", (double)d->n);
  cJSON_AddBoolToObject(o, "converged", nok > 0);
  cJSON *arr = cJSON_AddArrayToObject(o, "fits");
  int best = -1;
  for (int k = 0; k < nlaw; k++) {
    cJSON_AddItemToArray(arr, fit_json_law(laws[k], sts[k], why[k], &fits[k], wk[k]));
    best = sts[k] == GW_OK && (best < 0 || wk[k] > wk[best]) ? k : best;
  }
  if (best >= 0) {
    cJSON_AddStringToObject(o, "preferred", gw_law_name(laws[best]));
  } else {
    cJSON_AddNullToObject(o, "preferred");
  }
  gw_status st = gw_cli_write_json(gw_cli_str(opts, "out"), o);
  cJSON_Delete(o);
  const char *curve = gw_cli_str(opts, "curve");
  if (st == GW_OK && curve) {
    st = fit_write_curve(curve, d, nlaw, laws, fits, sts);
  }
  return st;
}

int gw_cmd_analyze_fit_main(int argc, char **argv)
{
  gw_opt opts[] = {
      {"in", 'i', "FILE", NULL, "input table from analyze bulk, '-' for stdin (or as an argument)",
       NULL},
      {"out", 'o', "FILE", NULL, "output JSON ('-' for stdout)", NULL},
      {"x", 0, "COL", "shake", "time column", NULL},
      {"y", 0, "COL", "phi_mean", "packing-fraction column", NULL},
      {"sigma", 0, "COL", NULL, "column of 1-sigma errors (default: unweighted)", NULL},
      {"law", 0, "L", "both", "knight, kww or both", NULL},
      {"tmin", 0, "T", NULL, "use rows with t >= T", NULL},
      {"tmax", 0, "T", NULL, "use rows with t <= T", NULL},
      {"curve", 0, "FILE", NULL, "also write the fitted curves as CSV", NULL},
      {"allow-no-fit", 0, NULL, NULL,
       "no law converging is a result: write converged=false, exit 0", NULL},
      {"quiet", 'q', NULL, NULL, "no summary line", NULL},
      {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, nlaw, rc = gw_cli_parse(&fit_cmd, opts, argc, argv, &npos, pos);
  const char *in = NULL;
  if (rc < 0 && (rc = gw_cli_input(&fit_cmd, opts, npos, pos, &in)) < 0) {
    gw_cli_opt(opts, "in")->value = in; /* a positional TABLE is --in TABLE */
  }
  double tmin = -INFINITY, tmax = INFINITY;
  gw_law laws[2];
  if (rc >= 0 || (rc = gw_cli_double(&fit_cmd, opts, "tmin", &tmin)) >= 0 ||
      (rc = gw_cli_double(&fit_cmd, opts, "tmax", &tmax)) >= 0 ||
      (rc = fit_laws(opts, laws, &nlaw)) >= 0) {
    return rc;
  }
  if (!gw_cli_str(opts, "out")) {
    return gw_cli_usage_error(&fit_cmd, "missing -o OUT");
  }
  fit_data d = {0};
  double t0 = gw_clock();
  gw_status st = fit_load(in, opts, tmin, tmax, &d);
  if (st == GW_OK) {
    st = fit_run(&d, opts, nlaw, laws);
  }
  free(d.t);
  if (st != GW_OK) {
    return gw_cli_runtime_fail(&fit_cmd);
  }
  static const char *const written[] = {"out", "curve", NULL};
  gw_cli_wrote_outputs(&fit_cmd, opts, written, t0, "%zu point%s, %d law%s", d.n,
                       d.n == 1 ? "" : "s", nlaw, nlaw == 1 ? "" : "s");
  return GW_EXIT_OK;
}

/* --------------------------------------------------------------------- model */

static const gw_cmd_info model_cmd = {
    "analyze model",
    "[options] (--sim ENS.csv | --phi0 P --phimax P --z00 H) (--speed V | --front F.csv | "
    "--fit-speed)",
    "The consolidation-wave model (seed eqs. 1-7, eq. 8 with its first term squared): a\n"
    "front at z_max(t) with phimax below and phi0 above.  Predicts Z(t), the central-zone\n"
    "phi(t) over 0.2Z-1.8Z and the normalised product phi Z / (phimax Z(inf)), and, with\n"
    "--sim, sets them beside a simulation's ensemble table and reports the differences.",
    "The front starts at the base at t = 0 and moves at constant --speed (diameters per\n"
    "shake), or at the speed that best fits the simulation's phi(t) (--fit-speed, weighted\n"
    "by phi_stderr, its error where chi2 rises by chi2/dof), or follows a measured front\n"
    "table (the h column of analyze front averaged per shake, linear in between, from 0\n"
    "at t = 0, continued with the mean speed of its last points).  It stops where it meets\n"
    "the surface.  From --sim, phi0 defaults to the first phi, z00 to 2 Z(0) and phimax\n"
    "to the mean phi of the last --late rows.  phimax = phi0 is allowed (the bed then does\n"
    "not change).  Rows: shake,z_max,z0,Z,phi,product,regime, and with --sim also\n"
    "Z_sim,Z_sim_err,phi_sim,phi_sim_err,product_sim,product_sim_err.  The JSON names\n"
    "the --front table in \"front\".  A --front table with no fitted height fails (exit\n"
    "1, no output), unless --allow-no-front: then it is a result (a bed that compacts\n"
    "without a resolvable front): one warning line, exit 0, the same table with the\n"
    "model columns empty, and the JSON with \"front\": null, \"why\" and the model's\n"
    "rms and product_min_model null (granwave figure runs the model this way)."};

/* A front trajectory: measured points (t, h) or a constant speed. */
typedef struct front_path {
  gw_wave_path p;
  int none;      /* --allow-no-front and the table has no height: no model */
  char why[512]; /* why there is no model, when none */
} front_path;

/* the simulation columns the model compares with */
typedef struct sim_cols {
  gw_table *tab;
  int t, Z, Ze, phi, phie, prod, prode;
} sim_cols;

/* no fitted height in the front table: an error, or with allow the result "no front"
 * (a bed can compact without a resolvable front; that is physics, not a failure) */
static gw_status front_path_none(const char *path, size_t nrow, int allow, front_path *fp)
{
  snprintf(fp->why, sizeof fp->why,
           "%s holds no fitted front heights (analyze front "
           "resolved no step in its %zu rows)",
           path, nrow);
  if (!allow) {
    return gw_error(GW_ERR_FORMAT, "%s; --allow-no-front records that as a result", fp->why);
  }
  fp->none = 1;
  return GW_OK;
}

/* a measured front: fitted heights averaged per shake, in shake order */
static gw_status front_path_load(const char *path, int allow, front_path *fp)
{
  gw_table *tab;
  gw_status st = gw_table_read(path, &tab);
  if (st != GW_OK) {
    return st;
  }
  int cs = gw_table_col(tab, "shake"), ch = gw_table_col(tab, "h");
  if (cs < 0 || ch < 0) {
    gw_table_free(tab);
    return gw_error(GW_ERR_FORMAT, "%s needs columns shake and h (from analyze front)", path);
  }
  size_t nrow = tab->nrow;
  double *t = malloc(2 * (nrow ? nrow : 1) * sizeof *t), *h = t + (nrow ? nrow : 1);
  st = t ? GW_OK : gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
  for (size_t r = 0; st == GW_OK && r < nrow; r++) {
    t[r] = gw_table_num(tab, r, cs);
    h[r] = gw_table_num(tab, r, ch);
  }
  gw_table_free(tab);
  if (st == GW_OK) {
    st = gw_wave_path_points(nrow, t, h, &fp->p);
  }
  free(t);
  if (st == GW_OK && fp->p.n == 0) {
    st = front_path_none(path, nrow, allow, fp);
  }
  return st;
}

/* find the simulation columns, ensemble names first, per-frame names second */
static gw_status sim_load(const char *path, sim_cols *s)
{
  gw_status st = gw_table_read(path, &s->tab);
  if (st != GW_OK) {
    return st;
  }
  const gw_table *t = s->tab;
  s->t = gw_table_col(t, "shake");
  s->Z = gw_table_col(t, "Z_mean") >= 0 ? gw_table_col(t, "Z_mean") : gw_table_col(t, "Z");
  s->phi = gw_table_col(t, "phi_mean") >= 0 ? gw_table_col(t, "phi_mean") : gw_table_col(t, "phi");
  s->Ze = gw_table_col(t, "Z_stderr");
  s->phie = gw_table_col(t, "phi_stderr");
  s->prod = gw_table_col(t, "product_norm");
  s->prode = gw_table_col(t, "product_norm_stderr");
  if (s->t < 0 || s->Z < 0 || s->phi < 0 || t->nrow == 0) {
    return gw_error(GW_ERR_FORMAT,
                    "%s needs rows with shake, Z (or Z_mean) and phi (or "
                    "phi_mean): a table from analyze bulk",
                    path);
  }
  return GW_OK;
}

/* a simulation cell, NaN when the column is absent */
static double sim_num(const sim_cols *s, size_t r, int c)
{
  return c >= 0 ? gw_table_num(s->tab, r, c) : NAN;
}

/* defaults of phi0, z00 and phimax from the simulation */
static gw_status model_defaults(const sim_cols *s, gw_opt *opts, long long late, gw_wave_params *wp)
{
  size_t n = s->tab->nrow, k = (size_t)late < n ? (size_t)late : n;
  if (!gw_cli_str(opts, "phi0")) {
    wp->phi0 = sim_num(s, 0, s->phi);
  }
  if (!gw_cli_str(opts, "z00")) {
    wp->z00 = 2.0 * sim_num(s, 0, s->Z);
  }
  if (!gw_cli_str(opts, "phimax")) {
    double sum = 0.0;
    for (size_t r = n - k; r < n; r++) {
      sum += sim_num(s, r, s->phi);
    }
    wp->phimax = sum / (double)k;
  }
  return gw_wave_check(wp);
}

/* accumulated squared differences model - simulation */
typedef struct model_diff {
  double phi2, Z2, prod2;
  size_t n, nprod, nsim; /* rows compared, of them with a product, simulation rows */
  double dip_model, dip_sim;
} model_diff;

/* one output row; with a simulation also its columns and the differences.  w is NULL
 * when there is no model (no front): its columns are left empty, the row keeps its shape */
static void model_row(FILE *fp, double t, const gw_wave_state *w, const sim_cols *s, size_t r,
                      double late_phiZ, model_diff *d)
{
  gw_csv_num(fp, t, 1);
  const double v[] = {w ? w->zmax : NAN, w ? w->z0 : NAN, w ? w->Z : NAN, w ? w->phi : NAN,
                      w ? w->product : NAN};
  for (int k = 0; k < 5; k++) {
    gw_csv_num(fp, v[k], 0);
  }
  if (w) {
    gw_csv_int(fp, w->regime, 0);
    d->dip_model = fmin(d->dip_model, w->product);
  } else {
    gw_csv_num(fp, NAN, 0);
  }
  if (s) {
    double Z = sim_num(s, r, s->Z), phi = sim_num(s, r, s->phi);
    double prod = s->prod >= 0 ? sim_num(s, r, s->prod) : phi * Z / late_phiZ;
    const double u[] = {Z,    sim_num(s, r, s->Ze),   phi, sim_num(s, r, s->phie),
                        prod, sim_num(s, r, s->prode)};
    for (int k = 0; k < 6; k++) {
      gw_csv_num(fp, u[k], 0);
    }
    d->nsim++;
    if (isfinite(prod)) {
      d->dip_sim = fmin(d->dip_sim, prod);
    }
    if (w) {
      d->Z2 += (w->Z - Z) * (w->Z - Z);
      d->phi2 += (w->phi - phi) * (w->phi - phi);
      d->n++;
    }
    if (w && isfinite(prod)) {
      d->prod2 += (w->product - prod) * (w->product - prod);
      d->nprod++;
    }
  }
  fputc('\n', fp);
}

/* the late-time phi Z of a per-frame table (mean over its last rows) */
static double sim_late_phiZ(const sim_cols *s, long long late)
{
  size_t n = s->tab->nrow, k = (size_t)late < n ? (size_t)late : n;
  double sum = 0.0;
  for (size_t r = n - k; r < n; r++) {
    sum += sim_num(s, r, s->phi) * sim_num(s, r, s->Z);
  }
  return sum / (double)k;
}

/* fit the constant front speed to the simulation's phi (weighted by its errors if all
 * rows have them) */
static gw_status model_fit_speed(const sim_cols *s, const gw_wave_params *wp, gw_wave_speed_fit *f)
{
  size_t n = s->tab->nrow, m = 0;
  double *buf = malloc(3 * n * sizeof *buf);
  if (!buf) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a speed fit");
  }
  int weighted = s->phie >= 0;
  for (size_t r = 0; r < n; r++) {
    double t = sim_num(s, r, s->t), phi = sim_num(s, r, s->phi), e = sim_num(s, r, s->phie);
    if (isfinite(t) && isfinite(phi)) {
      buf[m] = t;
      buf[n + m] = phi;
      buf[2 * n + m++] = e;
      weighted = weighted && e > 0.0;
    }
  }
  gw_status st = gw_wave_fit_speed(wp, m, buf, buf + n, weighted ? buf + 2 * n : NULL, f);
  free(buf);
  return st;
}

/* the model summary */
static cJSON *model_summary(const gw_wave_params *wp, const front_path *fp, const char *front,
                            const model_diff *d, int with_sim, const gw_wave_speed_fit *sf)
{
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "command", "analyze model");
  cJSON_AddNumberToObject(o, "phi0", wp->phi0);
  cJSON_AddNumberToObject(o, "phimax", wp->phimax);
  cJSON_AddNumberToObject(o, "z00", wp->z00);
  cJSON_AddNumberToObject(o, "zone_lo", wp->zone_lo);
  cJSON_AddNumberToObject(o, "zone_hi", wp->zone_hi);
  cJSON_AddNumberToObject(o, "z_final", gw_wave_zfinal(wp));
  if (front && fp->none) {
    cJSON_AddNullToObject(o, "front");
    cJSON_AddStringToObject(o, "why", fp->why);
  } else if (front) {
    cJSON_AddStringToObject(o, "front", front);
  }
  if (front) {
    cJSON_AddNumberToObject(o, "front_points", (double)fp->p.n);
  } else {
    cJSON_AddNumberToObject(o, "speed", fp->p.speed);
  }
  if (sf) {
    cJSON *f = cJSON_AddObjectToObject(o, "speed_fit");
    gw_cli_json_num(f, "speed", sf->v);
    gw_cli_json_num(f, "error", sf->v_err);
    gw_cli_json_num(f, "chi2", sf->chi2);
    cJSON_AddNumberToObject(f, "dof", sf->dof);
    gw_cli_json_num(f, "chi2_red", sf->chi2_red);
  }
  gw_cli_json_num(o, "product_min_model", d->dip_model);
  // with no front there is no model to compare: its keys stay, null, so readers find them
  if (with_sim && d->nsim) {
    gw_cli_json_num(o, "product_min_sim", d->dip_sim);
    gw_cli_json_num(o, "rms_phi", d->n ? sqrt(d->phi2 / (double)d->n) : NAN);
    gw_cli_json_num(o, "rms_Z", d->n ? sqrt(d->Z2 / (double)d->n) : NAN);
    gw_cli_json_num(o, "rms_product", d->nprod ? sqrt(d->prod2 / (double)d->nprod) : NAN);
  }
  return o;
}

/* evaluate at the simulation's times, or on a grid, and write the table */
static gw_status model_write(const char *out, const gw_wave_params *wp, const front_path *fp,
                             const sim_cols *s, double t_end, double dt, long long late,
                             model_diff *d)
{
  gw_afile af;
  gw_status st = gw_afile_open(out, &af);
  if (st != GW_OK) {
    return st;
  }
  static const char *const head[] = {
      "shake", "z_max",     "z0",      "Z",           "phi",         "product",        "regime",
      "Z_sim", "Z_sim_err", "phi_sim", "phi_sim_err", "product_sim", "product_sim_err"};
  gw_csv_header(af.fp, s ? 13 : 7, head);
  d->dip_model = d->dip_sim = INFINITY;
  double late_phiZ = s ? sim_late_phiZ(s, late) : NAN;
  size_t n = s ? s->tab->nrow : (size_t)floor(t_end / dt + 1e-9) + 1;
  for (size_t r = 0; r < n; r++) {
    double t = s ? sim_num(s, r, s->t) : (double)r * dt;
    gw_wave_state w;
    if (!fp->none) {
      gw_wave_eval(wp, gw_wave_path_at(&fp->p, t), &w);
    }
    model_row(af.fp, t, fp->none ? NULL : &w, s, r, late_phiZ, d);
  }
  return gw_afile_commit(&af);
}

/* the model's numeric options */
static int model_options(gw_opt *opts, gw_wave_params *wp, front_path *fp, double *t_end,
                         double *dt, long long *late)
{
  int rc;
  if ((rc = gw_cli_double(&model_cmd, opts, "phi0", &wp->phi0)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "phimax", &wp->phimax)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "z00", &wp->z00)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "zone-lo", &wp->zone_lo)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "zone-hi", &wp->zone_hi)) >= 0 ||
      (rc = gw_cli_double(&model_cmd, opts, "speed", &fp->p.speed)) >= 0 ||
      (rc = gw_cli_positive(&model_cmd, opts, "t-end", t_end)) >= 0 ||
      (rc = gw_cli_positive(&model_cmd, opts, "dt", dt)) >= 0 ||
      (rc = gw_cli_long(&model_cmd, opts, "late", 1, 1000000000, late)) >= 0) {
    return rc;
  }
  int have_speed = gw_cli_str(opts, "speed") != NULL, have_front = !!gw_cli_str(opts, "front");
  int fit = gw_cli_flag(opts, "fit-speed");
  if (have_speed + have_front + fit != 1) {
    return gw_cli_usage_error(&model_cmd,
                              "give exactly one of --speed V, --front FILE and --fit-speed");
  }
  if (fit && !gw_cli_str(opts, "sim")) {
    return gw_cli_usage_error(&model_cmd, "--fit-speed needs --sim");
  }
  if (gw_cli_flag(opts, "allow-no-front") && !have_front) {
    return gw_cli_usage_error(&model_cmd, "--allow-no-front goes with --front FILE");
  }
  if (have_speed && !(fp->p.speed >= 0.0)) {
    return gw_cli_usage_error(&model_cmd, "--speed must be >= 0");
  }
  int sim = gw_cli_str(opts, "sim") != NULL;
  if (!sim &&
      (!gw_cli_str(opts, "phi0") || !gw_cli_str(opts, "phimax") || !gw_cli_str(opts, "z00"))) {
    return gw_cli_usage_error(&model_cmd, "without --sim, give --phi0, --phimax and --z00");
  }
  if (!gw_cli_str(opts, "out")) {
    return gw_cli_usage_error(&model_cmd, "missing -o OUT");
  }
  return -1;
}

/* the one warning line of --allow-no-front: which table, and what is written */
static void model_warn_none(const front_path *fp, gw_opt *opts)
{
  const char *json = gw_cli_str(opts, "json");
  gw_cli_say(model_cmd.name, "warning: %s; writing %s with the model columns empty%s%s", fp->why,
             gw_cli_shown(gw_cli_str(opts, "out")), json ? " and \"front\": null to " : "",
             json ? gw_cli_shown(json) : "");
}

int gw_cmd_analyze_model_main(int argc, char **argv)
{
  gw_opt opts[] = {
      {"out", 'o', "FILE", NULL, "output CSV table ('-' for stdout)", NULL},
      {"sim", 0, "FILE", NULL, "simulation table from analyze bulk (--ensemble)", NULL},
      {"phi0", 0, "P", NULL, "initial packing fraction (default: first sim phi)", NULL},
      {"phimax", 0, "P", NULL, "consolidated packing fraction (default: late sim phi)", NULL},
      {"z00", 0, "H", NULL, "initial surface height z0(0) (default: 2 Z(0))", NULL},
      {"speed", 0, "V", NULL, "constant front speed, diameters per shake", NULL},
      {"front", 0, "FILE", NULL, "measured front table from analyze front", NULL},
      {"fit-speed", 0, NULL, NULL, "fit the constant front speed to the sim's phi(t)", NULL},
      {"late", 0, "K", "10", "phimax default: mean phi of the last K sim rows", NULL},
      {"t-end", 0, "T", "1000", "without --sim: last time of the grid", NULL},
      {"dt", 0, "T", "1", "without --sim: time step of the grid", NULL},
      {"zone-lo", 0, "F", "0.2", "lower zone plane, F * Z", NULL},
      {"zone-hi", 0, "F", "1.8", "upper zone plane, F * Z", NULL},
      {"json", 0, "FILE", NULL, "write a JSON summary", NULL},
      {"allow-no-front", 0, NULL, NULL,
       "a --front table with no fitted height is a result: no model, \"front\": null, exit 0",
       NULL},
      {"quiet", 'q', NULL, NULL, "no summary line", NULL},
      {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&model_cmd, opts, argc, argv, &npos, pos);
  gw_wave_params wp = gw_wave_params_make(NAN, NAN, NAN);
  front_path fp = {0};
  double t_end = 1000.0, dt = 1.0;
  long long late = 10;
  if (rc >= 0 || (rc = model_options(opts, &wp, &fp, &t_end, &dt, &late)) >= 0) {
    return rc;
  }
  if (npos > 0) {
    return gw_cli_usage_error(&model_cmd, "unexpected argument \"%s\"", pos[0]);
  }
  sim_cols s = {0};
  const char *sim = gw_cli_str(opts, "sim"), *front = gw_cli_str(opts, "front");
  gw_status st = sim ? sim_load(sim, &s) : GW_OK;
  if (st == GW_OK) {
    st = sim ? model_defaults(&s, opts, late, &wp) : gw_wave_check(&wp);
  }
  if (st == GW_OK && front) {
    st = front_path_load(front, gw_cli_flag(opts, "allow-no-front"), &fp);
  }
  if (st == GW_OK && fp.none) {
    model_warn_none(&fp, opts);
  }
  gw_wave_speed_fit sf;
  int fit = gw_cli_flag(opts, "fit-speed");
  if (st == GW_OK && fit) {
    st = model_fit_speed(&s, &wp, &sf);
    fp.p.speed = sf.v;
  }
  model_diff d = {0};
  double t0 = gw_clock();
  if (st == GW_OK) {
    st = model_write(gw_cli_str(opts, "out"), &wp, &fp, sim ? &s : NULL, t_end, dt, late, &d);
  }
  const char *json = gw_cli_str(opts, "json");
  if (st == GW_OK && json) {
    cJSON *o = model_summary(&wp, &fp, front, &d, sim != NULL, fit ? &sf : NULL);
    st = gw_cli_write_json(json, o);
    cJSON_Delete(o);
  }
  size_t rows = s.tab ? s.tab->nrow : (size_t)floor(t_end / dt + 1e-9) + 1;
  gw_table_free(s.tab);
  gw_wave_path_free(&fp.p);
  if (st != GW_OK) {
    return gw_cli_runtime_fail(&model_cmd);
  }
  static const char *const written[] = {"out", "json", NULL};
  gw_cli_wrote_outputs(&model_cmd, opts, written, t0, "%zu row%s%s", rows, rows == 1 ? "" : "s",
                       fp.none ? ", no front" : "");
  return GW_EXIT_OK;
}
