/* cli/cmd_figure.c -- granwave figure NAME: run a sample of samples/ end to end.
 *
 * Each figure is a pipeline of the existing subcommands, called in process with built
 * argv arrays: sim (deposit, shake, anneal) -> analyze (bulk, fit, front, model, order)
 * -> plot, and render for Fig. 5 when this granwave has the render command.  Outputs go
 * to OUT/<sample>/ (OUT defaults to out/); samples share stages through these folders
 * (the front sample reuses the fig1-3 ensembles and the fig4 anneal), and the runner in
 * figure_run.c skips every stage whose stamp shows the same command and unchanged inputs.
 * Parameters come from samples/<sample>/params.ini ([full], or [small] with --small) over
 * the built-in defaults of figure_params.c.
 */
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
    "Outputs go to DIR/NAME/ (fig5 also uses DIR/fig4/ and DIR/front/).  A stage whose\n"
    "command and inputs (size and mtime) match its stamp in DIR/NAME/.stamps/ and whose\n"
    "outputs exist is reused.  Parameters: SAMPLES/NAME/params.ini, section [full] or\n"
    "[small], over built-in defaults of the same values.  Progress goes to stderr.  A\n"
    "compaction fit that does not converge is recorded (fit-A*.json with converged=false\n"
    "and why, one warning line), not a failed stage; so is an amplitude whose beds show\n"
    "no resolvable consolidation front (front/model-front-A*.json with \"front\": null\n"
    "and why, the model columns empty, its curve \"(no data)\" in the model plots).\n"
    "Exit status: 0 success, 1 runtime error (a stage failed), 2 usage error."};

/* what a pipeline builder needs */
typedef struct fig_ctx {
  fig_plan plan;
  const char *out;     /* output root */
  const char *samples; /* samples folder */
  int small, quiet;
  fig_params p13, p4, pf;
} fig_ctx;

#define D13 "%s/fig1-3"
#define D4 "%s/fig4"

/* a new stage or NULL (error printed by the caller through gw_error_message) */
static fig_stage *stage(fig_ctx *c, const char *name, const char *dir,
                        int (*run)(int, char **), const char *cmdname)
{
  return fig_stage_new(&c->plan, name, dir, run, NULL, cmdname);
}

/* --quiet for the stages that take it */
static void quiet_arg(const fig_ctx *c, fig_stage *s)
{
  if (c->quiet) {
    fig_arg(s, "--quiet");
  }
}

/* ------------------------------------------------------------------ fig1-3 */

/* the deposit of a sample's beds: sim deposit into dir/bed.xyz */
static int add_deposit(fig_ctx *c, const char *sample, const fig_params *p, const char *dir)
{
  char name[96];
  snprintf(name, sizeof name, "%s: deposit", sample);
  fig_stage *s = stage(c, name, dir, gw_cmd_sim_main, "sim");
  if (!s) {
    return -1;
  }
  fig_arg(s, "deposit");
  fig_arg(s, "--n=%s", fig_param(p, "n"));
  fig_arg(s, "--box=%s", fig_param(p, "box"));
  fig_arg(s, "--realizations=%s", fig_param(p, "realizations"));
  fig_arg(s, "--seed=%s", fig_param(p, "seed"));
  fig_arg(s, "--out=%s/bed.xyz", dir);
  quiet_arg(c, s);
  fig_out(s, "%s/bed.xyz", dir);
  return 0;
}

/* analyze bulk of dir/TRAJ.xyz into dir/TABLE.csv (and the ensemble table ENS.csv unless
 * NULL, normalised over the last late frames) */
static int add_bulk(fig_ctx *c, const char *name, const char *dir, const char *traj,
                    const char *table, const char *ens, const char *late)
{
  fig_stage *s = stage(c, name, dir, gw_cmd_analyze_main, "analyze");
  if (!s) {
    return -1;
  }
  fig_arg(s, "bulk");
  fig_arg(s, "--in=%s/%s.xyz", dir, traj);
  fig_arg(s, "--out=%s/%s.csv", dir, table);
  if (ens) {
    fig_arg(s, "--ensemble=%s/%s.csv", dir, ens);
    fig_arg(s, "--late=%s", late);
    fig_out(s, "%s/%s.csv", dir, ens);
  }
  fig_arg(s, "--json=%s/%s.json", dir, table);
  quiet_arg(c, s);
  fig_in(s, "%s/%s.xyz", dir, traj);
  fig_out(s, "%s/%s.csv", dir, table);
  fig_out(s, "%s/%s.json", dir, table);
  return 0;
}

/* shake the fig1-3 beds at amplitude k of the list: dir/A<a>.xyz and its log */
static int add_shake(fig_ctx *c, int k, const char *dir)
{
  const fig_params *p = &c->p13;
  char a[64], t[64], e[64], name[96];
  fig_list_item(fig_param(p, "amplitudes"), k, a, sizeof a);
  fig_list_item(fig_param(p, "shakes"), k, t, sizeof t);
  fig_list_item(fig_param(p, "every"), k, e, sizeof e);
  snprintf(name, sizeof name, "fig1-3: shake A = %s", a);
  fig_stage *s = stage(c, name, dir, gw_cmd_sim_main, "sim");
  if (!s) {
    return -1;
  }
  fig_arg(s, "shake");
  fig_arg(s, "--in=%s/bed.xyz", dir);
  fig_arg(s, "--amplitude=%s", a);
  fig_arg(s, "--shakes=%s", t);
  fig_arg(s, "--every=%s", e);
  fig_arg(s, "--realizations=%s", fig_param(p, "realizations"));
  fig_arg(s, "--seed=%lld", atoll(fig_param(p, "seed")) + 1 + k);
  fig_arg(s, "--out=%s/A%s.xyz", dir, a);
  fig_arg(s, "--log=%s/A%s-log.csv", dir, a);
  quiet_arg(c, s);
  fig_in(s, "%s/bed.xyz", dir);
  fig_out(s, "%s/A%s.xyz", dir, a);
  fig_out(s, "%s/A%s-log.csv", dir, a);
  return 0;
}

/* deposit, one shake run per amplitude, bulk measures of each */
static int add_fig13_sim(fig_ctx *c)
{
  const char *amps = fig_param(&c->p13, "amplitudes");
  char dir[600], a[64], name[96], traj[80], table[80], ens[80];
  snprintf(dir, sizeof dir, D13, c->out);
  if (add_deposit(c, "fig1-3", &c->p13, dir) != 0) {
    return -1;
  }
  for (int k = 0; k < fig_list_count(amps); k++) {
    fig_list_item(amps, k, a, sizeof a);
    snprintf(name, sizeof name, "fig1-3: bulk A = %s", a);
    snprintf(traj, sizeof traj, "A%s", a);
    snprintf(table, sizeof table, "bulk-A%s", a);
    snprintf(ens, sizeof ens, "ens-A%s", a);
    if (add_shake(c, k, dir) != 0 ||
        add_bulk(c, name, dir, traj, table, ens, fig_param(&c->p13, "late")) != 0) {
      return -1;
    }
  }
  return 0;
}

/* one plot of every amplitude's ensemble table */
static int add_fig13_plot(fig_ctx *c, const char *kind, const char *png, const char *legend)
{
  const char *amps = fig_param(&c->p13, "amplitudes");
  char dir[600], a[64], name[96], labels[256] = "";
  snprintf(dir, sizeof dir, D13, c->out);
  snprintf(name, sizeof name, "fig1-3: plot %s", png);
  fig_stage *s = stage(c, name, dir, gw_cmd_plot_main, "plot");
  if (!s) {
    return -1;
  }
  fig_arg(s, "%s", kind);
  fig_arg(s, "--out=%s/%s", dir, png);
  fig_arg(s, "--legend=%s", legend);
  for (int k = 0; k < fig_list_count(amps); k++) {
    size_t m = strlen(labels);
    snprintf(labels + m, sizeof labels - m, "%sA = %s", k ? "," : "",
             fig_list_item(amps, k, a, sizeof a));
  }
  fig_arg(s, "--labels=%s", labels);
  for (int k = 0; k < fig_list_count(amps); k++) {
    fig_list_item(amps, k, a, sizeof a);
    fig_arg(s, "%s/ens-A%s.csv", dir, a);
    fig_in(s, "%s/ens-A%s.csv", dir, a);
  }
  fig_out(s, "%s/%s", dir, png);
  return 0;
}

/* compaction-law fits of every amplitude, and Figs. 1-3 */
static int add_fig13_results(fig_ctx *c)
{
  const char *amps = fig_param(&c->p13, "amplitudes");
  char dir[600], a[64], name[96];
  snprintf(dir, sizeof dir, D13, c->out);
  for (int k = 0; k < fig_list_count(amps); k++) {
    fig_list_item(amps, k, a, sizeof a);
    snprintf(name, sizeof name, "fig1-3: fit A = %s", a);
    fig_stage *s = stage(c, name, dir, gw_cmd_analyze_main, "analyze");
    if (!s) {
      return -1;
    }
    fig_arg(s, "fit");
    fig_arg(s, "--in=%s/ens-A%s.csv", dir, a);
    fig_arg(s, "--out=%s/fit-A%s.json", dir, a);
    fig_arg(s, "--sigma=phi_stderr");
    fig_arg(s, "--curve=%s/fit-A%s-curve.csv", dir, a);
    // a law that does not converge on a small or short run is a result to record
    // (converged=false and why, checked by check_figure.py), not a reason to stop
    fig_arg(s, "--allow-no-fit");
    fig_in(s, "%s/ens-A%s.csv", dir, a);
    fig_out(s, "%s/fit-A%s.json", dir, a);
  }
  return add_fig13_plot(c, "phi", "fig1.png", "br") || add_fig13_plot(c, "height", "fig2.png", "tr") ||
         add_fig13_plot(c, "product", "fig3.png", "br");
}

/* -------------------------------------------------------------------- fig4 */

/* sim anneal of the fig4 beds: realization 0 alone (with the Fig. 5 frames) or all */
static int add_anneal(fig_ctx *c, const char *name, const char *dir, const char *traj, int one)
{
  const fig_params *p = &c->p4;
  fig_stage *s = stage(c, name, dir, gw_cmd_sim_main, "sim");
  if (!s) {
    return -1;
  }
  fig_arg(s, "anneal");
  fig_arg(s, "--in=%s/bed.xyz", dir);
  fig_arg(s, "--ramp=%s", fig_param(p, "ramp"));
  fig_arg(s, "--step=%s", fig_param(p, "step"));
  fig_arg(s, "--every=%s", fig_param(p, "every"));
  if (one) {
    fig_arg(s, "--at=%s", fig_param(p, "at"));
  }
  fig_arg(s, "--realizations=%s", fig_param(p, "realizations"));
  if (one) {
    fig_arg(s, "--realization=0");
  }
  fig_arg(s, "--seed=%lld", atoll(fig_param(p, "seed")) + 1);
  fig_arg(s, "--out=%s/%s.xyz", dir, traj);
  fig_arg(s, "--log=%s/%s-log.csv", dir, traj);
  quiet_arg(c, s);
  fig_in(s, "%s/bed.xyz", dir);
  fig_out(s, "%s/%s.xyz", dir, traj);
  fig_out(s, "%s/%s-log.csv", dir, traj);
  return 0;
}

/* plot anneal of dir/TABLE.csv into dir/PNG */
static int add_anneal_plot(fig_ctx *c, const char *dir, const char *table, const char *png,
                           const char *title)
{
  char name[96];
  snprintf(name, sizeof name, "fig4: plot %s", png);
  fig_stage *s = stage(c, name, dir, gw_cmd_plot_main, "plot");
  if (!s) {
    return -1;
  }
  fig_arg(s, "anneal");
  fig_arg(s, "--out=%s/%s", dir, png);
  fig_arg(s, "--legend=tr"); /* the branches meet low on the right, at high A */
  fig_arg(s, "--title=%s", title);
  fig_arg(s, "%s/%s.csv", dir, table);
  fig_in(s, "%s/%s.csv", dir, table);
  fig_out(s, "%s/%s", dir, png);
  return 0;
}

/* the deposit and the one annealed realization Fig. 5 shows, its bulk table and curve */
static int add_fig4_single(fig_ctx *c)
{
  char dir[600], title[128];
  snprintf(dir, sizeof dir, D4, c->out);
  snprintf(title, sizeof title, "annealed shaking, one realization (N = %s)",
           fig_param(&c->p4, "n"));
  return add_deposit(c, "fig4", &c->p4, dir) ||
         add_anneal(c, "fig4: anneal (realization 0, Fig. 5 frames)", dir, "anneal", 1) ||
         add_bulk(c, "fig4: bulk (realization 0)", dir, "anneal", "bulk", NULL, NULL) ||
         add_anneal_plot(c, dir, "bulk", "fig4-single.png", title);
}

/* the ensemble of annealed runs and its curve with error bars */
static int add_fig4_ensemble(fig_ctx *c)
{
  char dir[600], title[128];
  snprintf(dir, sizeof dir, D4, c->out);
  if (atoll(fig_param(&c->p4, "realizations")) < 2) {
    return 0;
  }
  snprintf(title, sizeof title, "annealed shaking, %s realizations (N = %s)",
           fig_param(&c->p4, "realizations"), fig_param(&c->p4, "n"));
  return add_anneal(c, "fig4: anneal ensemble", dir, "anneal-ens", 0) ||
         add_bulk(c, "fig4: bulk ensemble", dir, "anneal-ens", "bulk-ens", "ens", "10") ||
         add_anneal_plot(c, dir, "ens", "fig4.png", title);
}

/* structure of realization 0: per-sphere classes (for Fig. 5) and the crystalline front */
static int add_fig4_order(fig_ctx *c)
{
  char dir[600];
  snprintf(dir, sizeof dir, D4, c->out);
  fig_stage *s = stage(c, "fig4: order and classes", dir, gw_cmd_analyze_main, "analyze");
  if (!s) {
    return -1;
  }
  fig_arg(s, "order");
  fig_arg(s, "--in=%s/anneal.xyz", dir);
  fig_arg(s, "--fields=%s", fig_param(&c->pf, "order_fields"));
  fig_arg(s, "--dz=%s", fig_param(&c->pf, "order_dz"));
  fig_arg(s, "--out=%s/order.csv", dir);
  fig_arg(s, "--xyz-out=%s/anneal-classes.xyz", dir);
  fig_arg(s, "--layers=%s/order-layers.csv", dir);
  fig_arg(s, "--summary=%s/order-summary.csv", dir);
  quiet_arg(c, s);
  fig_in(s, "%s/anneal.xyz", dir);
  fig_out(s, "%s/anneal-classes.xyz", dir);
  fig_out(s, "%s/order-layers.csv", dir);
  fig_out(s, "%s/order-summary.csv", dir);
  return 0;
}

/* layer-resolved order of realization 0 on layers cut at the minima of the centre-height
 * profile: per-sphere psi6/psi4 (fig4/anneal-psi.xyz, the Fig. 5 psi6 strip), the per-layer
 * table and the ordered front per frame (front/order-*.csv, speeds in front/order.json).
 * A stage of its own because psi6 needs physical layers: in the 1-diameter slabs of the
 * class stage a slab can hold two close-packed layers and psi6 cancels (docs/ORDER.md). */
static int add_layer_order(fig_ctx *c)
{
  char d4[600], df[600];
  snprintf(d4, sizeof d4, D4, c->out);
  snprintf(df, sizeof df, "%s/front", c->out);
  fig_stage *s = stage(c, "front: layer-resolved order", df, gw_cmd_analyze_main, "analyze");
  if (!s) {
    return -1;
  }
  fig_arg(s, "order");
  fig_arg(s, "--in=%s/anneal.xyz", d4);
  fig_arg(s, "--fields=%s", fig_param(&c->pf, "layer_fields"));
  fig_arg(s, "--layer-cut=%s", fig_param(&c->pf, "layer_cut"));
  fig_arg(s, "--speed-window=%s", fig_param(&c->pf, "speed_window"));
  fig_arg(s, "--xyz-out=%s/anneal-psi.xyz", d4);
  fig_arg(s, "--layers=%s/order-layers.csv", df);
  fig_arg(s, "--summary=%s/order-summary.csv", df);
  fig_arg(s, "--json=%s/order.json", df);
  quiet_arg(c, s);
  fig_in(s, "%s/anneal.xyz", d4);
  fig_out(s, "%s/anneal-psi.xyz", d4);
  fig_out(s, "%s/order-layers.csv", df);
  fig_out(s, "%s/order-summary.csv", df);
  fig_out(s, "%s/order.json", df);
  return 0;
}

/* -------------------------------------------------------------------- fig5 */

/* one strip: the sample's scene when it points at our trajectory, else a rewritten copy */
static int add_strip(fig_ctx *c, const char *scene_name, const char *traj)
{
  char dir4[600], dir5[600], scene[700], want[800], name[96];
  snprintf(dir4, sizeof dir4, D4, c->out);
  snprintf(dir5, sizeof dir5, "%s/fig5", c->out);
  snprintf(scene, sizeof scene, "%s/fig5/%s.ini", c->samples, scene_name);
  snprintf(want, sizeof want, "%s/%s", dir4, traj);
  snprintf(name, sizeof name, "fig5: render %s strip", scene_name);
  struct stat sb;
  if (stat(scene, &sb) != 0) {
    return fig_stage_new(&c->plan, name, dir5, NULL,
                         "no scene file here (run from the repository root or give "
                         "--samples DIR)", "render") ? 0 : -1;
  }
  fig_stage *s = stage(c, name, dir5, gw_cmd_render_main, "render");
  if (!s) {
    return -1;
  }
  fig_arg(s, "strip");
  if (fig_mkdirs(dir4) != 0) {
    return -1;
  }
  if (!fig_scene_points_at(scene, want)) {
    char copy[700];
    snprintf(copy, sizeof copy, "%s/scenes", dir5);
    if (fig_mkdirs(copy) != 0) {
      return -1;
    }
    snprintf(copy, sizeof copy, "%s/scenes/%s.ini", dir5, scene_name);
    if (fig_scene_rewrite(scene, copy, dir4) != 0) {
      return -1;
    }
    snprintf(scene, sizeof scene, "%s", copy);
  }
  fig_arg(s, "--scene=%s", scene);
  fig_arg(s, "--out=%s/%s.png", dir5, scene_name);
  quiet_arg(c, s);
  fig_in(s, "%s", scene);
  fig_in(s, "%s", want);
  fig_out(s, "%s/%s.png", dir5, scene_name);
  return 0;
}

/* ------------------------------------------------------------------- front */

/* the consolidation front of one amplitude's ensemble and the wave model against it */
static int add_front_amp(fig_ctx *c, const char *a)
{
  const fig_params *p = &c->pf;
  char d13[600], df[600], name[96];
  snprintf(d13, sizeof d13, D13, c->out);
  snprintf(df, sizeof df, "%s/front", c->out);
  snprintf(name, sizeof name, "front: consolidation front A = %s", a);
  fig_stage *s = stage(c, name, df, gw_cmd_analyze_main, "analyze");
  if (!s) {
    return -1;
  }
  fig_arg(s, "front");
  fig_arg(s, "--in=%s/A%s.xyz", d13, a);
  fig_arg(s, "--ensemble");
  fig_arg(s, "--dz=%s", fig_param(p, "dz"));
  fig_arg(s, "--speed-window=%s", fig_param(p, "speed_window"));
  fig_arg(s, "--min-signif=%s", fig_param(p, "min_signif"));
  fig_arg(s, "--out=%s/front-A%s.csv", df, a);
  fig_arg(s, "--json=%s/front-A%s.json", df, a);
  quiet_arg(c, s);
  fig_in(s, "%s/A%s.xyz", d13, a);
  fig_out(s, "%s/front-A%s.csv", df, a);
  const char *how[] = {"measured front", "fitted speed"};
  for (int k = 0; k < 2; k++) {
    snprintf(name, sizeof name, "front: model A = %s, %s", a, how[k]);
    if (!(s = stage(c, name, df, gw_cmd_analyze_main, "analyze"))) {
      return -1;
    }
    fig_arg(s, "model");
    fig_arg(s, "--sim=%s/ens-A%s.csv", d13, a);
    if (k == 0) {
      fig_arg(s, "--front=%s/front-A%s.csv", df, a);
      // a bed that compacts without a resolvable front is a result to record ("front":
      // null and why, checked by check_figure.py), as a fit that does not converge is
      fig_arg(s, "--allow-no-front");
    } else {
      fig_arg(s, "--fit-speed");
    }
    fig_arg(s, "--late=%s", fig_param(&c->p13, "late"));
    fig_arg(s, "--out=%s/model-%s-A%s.csv", df, k ? "fit" : "front", a);
    fig_arg(s, "--json=%s/model-%s-A%s.json", df, k ? "fit" : "front", a);
    fig_in(s, "%s/ens-A%s.csv", d13, a);
    if (k == 0) {
      fig_in(s, "%s/front-A%s.csv", df, a);
    }
    fig_out(s, "%s/model-%s-A%s.csv", df, k ? "fit" : "front", a);
    fig_out(s, "%s/model-%s-A%s.json", df, k ? "fit" : "front", a);
  }
  return 0;
}

/* plot xy of the same-named tables: name, png, y list, err list, labels, tables */
static fig_stage *xy_plot(fig_ctx *c, const char *dir, const char *png, const char *y,
                          const char *err, const char *labels)
{
  char name[96];
  snprintf(name, sizeof name, "%s: plot %s", strstr(dir, "front") ? "front" : "fig", png);
  fig_stage *s = stage(c, name, dir, gw_cmd_plot_main, "plot");
  if (s) {
    fig_arg(s, "xy");
    fig_arg(s, "--out=%s/%s", dir, png);
    fig_arg(s, "--x=shake");
    fig_arg(s, "--xlabel=t (shakes)");
    fig_arg(s, "--y=%s", y);
    if (err) {
      fig_arg(s, "--err=%s", err);
    }
    fig_arg(s, "--labels=%s", labels);
    fig_out(s, "%s/%s", dir, png);
  }
  return s;
}

/* table dir/prefix<a>.csv as an argument that is also an input */
static void table(fig_stage *s, const char *dir, const char *prefix, const char *a)
{
  fig_arg(s, "%s/%s%s.csv", dir, prefix, a);
  fig_in(s, "%s/%s%s.csv", dir, prefix, a);
}

/* the ordered front against A, one curve per branch and ramp (Fig. 5's measurement) */
static int add_front_vs_A(fig_ctx *c, const char *df)
{
  fig_stage *s = stage(c, "front: plot ordered-front-A.png", df, gw_cmd_plot_main, "plot");
  if (!s) {
    return -1;
  }
  fig_arg(s, "anneal");
  fig_arg(s, "--out=%s/ordered-front-A.png", df);
  fig_arg(s, "--y=ordered_h");
  fig_arg(s, "--err=ordered_h_err");
  fig_arg(s, "--ylabel=ordered front height (diameters)");
  fig_arg(s, "--title=annealed run, realization 0: the ordered front against A");
  fig_arg(s, "%s/order-summary.csv", df);
  fig_in(s, "%s/order-summary.csv", df);
  fig_out(s, "%s/ordered-front-A.png", df);
  return 0;
}

/* the consolidation fronts of every amplitude, and the class fractions of the anneal */
static int add_front_curves(fig_ctx *c, const char *df)
{
  const char *amps = fig_param(&c->p13, "amplitudes");
  char d4[600], a[64], labels[256] = "";
  snprintf(d4, sizeof d4, D4, c->out);
  for (int k = 0; k < fig_list_count(amps); k++) {
    size_t m = strlen(labels);
    snprintf(labels + m, sizeof labels - m, "%sA = %s", k ? "," : "",
             fig_list_item(amps, k, a, sizeof a));
  }
  fig_stage *s = xy_plot(c, df, "front.png", "h", "h_err", labels);
  if (!s) {
    return -1;
  }
  fig_arg(s, "--ylabel=consolidation front height h (diameters)");
  for (int k = 0; k < fig_list_count(amps); k++) {
    table(s, df, "front-A", fig_list_item(amps, k, a, sizeof a));
  }
  if (!(s = xy_plot(c, df, "crystalline.png", "fcc,hcp,bcc", NULL, "fcc,hcp,bcc"))) {
    return -1;
  }
  fig_arg(s, "--ylabel=fraction of spheres");
  fig_arg(s, "--title=annealed run, realization 0: crystalline classes");
  for (int k = 0; k < 3; k++) {
    table(s, d4, "order-summary", "");
  }
  // the ordered front and the count of ordered layers under it: the count is always
  // finite, so the figure is drawn (a flat 0) even when no frame has a front
  if (!(s = xy_plot(c, df, "ordered-front.png", "ordered_h,ordered_layers", "ordered_h_err,",
                    "ordered front height,ordered layers from the base"))) {
    return -1;
  }
  fig_arg(s, "--ylabel=height (diameters) / layers");
  fig_arg(s, "--title=annealed run, realization 0: the ordered front");
  fig_arg(s, "--legend=tl");
  for (int k = 0; k < 2; k++) {
    table(s, df, "order-summary", "");
  }
  return add_front_vs_A(c, df);
}

/* the model against the simulation at amplitude a: phi (w = 0) or the product (w = 1) */
static int add_model_plot(fig_ctx *c, const char *df, const char *a, int w)
{
  const char *what = w ? "product" : "phi";
  char png[160], y[64], e[64];
  snprintf(png, sizeof png, "model-%s-A%s.png", what, a);
  snprintf(y, sizeof y, "%s_sim,%s,%s", what, what, what);
  snprintf(e, sizeof e, "%s_sim_err,,", what);
  fig_stage *s = xy_plot(c, df, png, y, e, "simulation,model (measured front),model (fitted speed)");
  if (!s) {
    return -1;
  }
  fig_arg(s, "--ylabel=%s", w ? "normalised product φZ" : "<φ> in the central zone");
  fig_arg(s, "--title=consolidation-wave model, A = %s", a);
  fig_arg(s, "--legend=%s", w ? "tr" : "br");
  table(s, df, "model-front-A", a);
  table(s, df, "model-front-A", a);
  table(s, df, "model-fit-A", a);
  return 0;
}

/* the front plots: consolidation fronts, crystalline classes, model against sim */
static int add_front_plots(fig_ctx *c)
{
  const char *amps = fig_param(&c->p13, "amplitudes");
  char df[600], a[64];
  snprintf(df, sizeof df, "%s/front", c->out);
  if (add_front_curves(c, df) != 0) {
    return -1;
  }
  for (int k = 0; k < fig_list_count(amps); k++) {
    fig_list_item(amps, k, a, sizeof a);
    if (add_model_plot(c, df, a, 0) != 0 || add_model_plot(c, df, a, 1) != 0) {
      return -1;
    }
  }
  return 0;
}

/* ---------------------------------------------------------------- pipelines */

/* the stages of figure name; -1 on an unknown name (usage) or a build error (runtime) */
static int build(fig_ctx *c, const char *name)
{
  int all = !strcmp(name, "all");
  int rc = 0;
  if (all || !strcmp(name, "fig1-3")) {
    rc = rc || add_fig13_sim(c) || add_fig13_results(c);
  }
  if (all || !strcmp(name, "fig4")) {
    rc = rc || add_fig4_single(c) || add_fig4_ensemble(c);
  }
  if (all || !strcmp(name, "fig5")) {
    if (!all) {
      rc = rc || add_fig4_single(c);
    }
    rc = rc || add_fig4_order(c) || add_layer_order(c) || add_strip(c, "height", "anneal.xyz") ||
         add_strip(c, "class", "anneal-classes.xyz") || add_strip(c, "psi6", "anneal-psi.xyz");
  }
  if (all || !strcmp(name, "front")) {
    if (!all) {
      rc = rc || add_fig13_sim(c) || add_fig4_single(c) || add_fig4_order(c) ||
           add_layer_order(c);
    }
    const char *amps = fig_param(&c->p13, "amplitudes");
    char a[64];
    for (int k = 0; !rc && k < fig_list_count(amps); k++) {
      rc = add_front_amp(c, fig_list_item(amps, k, a, sizeof a));
    }
    rc = rc || add_front_plots(c);
  }
  return rc;
}

static int known(const char *name)
{
  static const char *const names[] = {"fig1-3", "fig4", "fig5", "front", "all"};
  for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
    if (!strcmp(name, names[k])) {
      return 1;
    }
  }
  return 0;
}

/* print where the figures are */
static void report(const fig_ctx *c)
{
  fprintf(stderr, "granwave figure: outputs:\n");
  for (int k = 0; k < c->plan.n; k++) {
    const fig_stage *s = c->plan.st[k];
    for (int j = 0; j < s->nout; j++) {
      const char *dot = strrchr(s->out[j], '.');
      if (dot && !strcmp(dot, ".png") && s->run) {
        fprintf(stderr, "  %s\n", s->out[j]);
      }
    }
  }
}

int gw_cmd_figure_main(int argc, char **argv)
{
  gw_opt opts[] = {{"out", 'o', "DIR", "out", "output root: figures go to DIR/NAME/", NULL},
                   {"samples", 0, "DIR", "samples", "folder of the samples' params.ini", NULL},
                   {"small", 0, NULL, NULL, "the CI sizes (N of a few hundred, fewer shakes)", NULL},
                   {"force", 0, NULL, NULL, "run every stage even when it is up to date", NULL},
                   {"quiet", 'q', NULL, NULL, "no progress lines (stages run with --quiet)", NULL},
                   {0}};
  char *pos[argc > 0 ? argc : 1];
  int npos, rc = gw_cli_parse(&cmd, opts, argc, argv, &npos, pos);
  if (rc >= 0) {
    return rc;
  }
  if (npos != 1 || !known(pos[0])) {
    return gw_cli_usage_error(&cmd, npos == 1 ? "unknown figure \"%s\" (valid: fig1-3, fig4, "
                                                "fig5, front, all)"
                                              : "%sgive one figure NAME",
                              npos == 1 ? pos[0] : "");
  }
  fig_ctx c = {.out = gw_cli_str(opts, "out"), .samples = gw_cli_str(opts, "samples"),
               .small = gw_cli_flag(opts, "small"), .quiet = gw_cli_flag(opts, "quiet")};
  c.plan.quiet = c.quiet;
  c.plan.force = gw_cli_flag(opts, "force");
  if ((rc = fig_params_load(&c.p13, c.samples, "fig1-3", c.small)) ||
      (rc = fig_params_load(&c.p4, c.samples, "fig4", c.small)) ||
      (rc = fig_params_load(&c.pf, c.samples, "front", c.small))) {
    return rc;
  }
  if (!c.quiet) {
    fprintf(stderr, "granwave figure: %s%s, parameters from %s, %s, %s; outputs in %s/\n",
            pos[0], c.small ? " (small)" : "", c.p13.source, c.p4.source, c.pf.source, c.out);
  }
  if (build(&c, pos[0]) != 0) {
    fprintf(stderr, "granwave figure: %s\n", gw_error_message());
    fig_plan_free(&c.plan);
    return GW_EXIT_RUNTIME;
  }
  rc = fig_plan_run(&c.plan);
  if (rc == GW_EXIT_OK && !c.quiet) {
    report(&c);
  }
  fig_plan_free(&c.plan);
  return rc;
}
