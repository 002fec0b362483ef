/* analyze/plot.c -- line and error-bar figures as PNG through PLplot's cairo driver.
 *
 * PLplot keeps global state, so each figure gets a stream of its own, ended before
 * returning.  Two of its habits need care in a library: plexit() calls exit() after any
 * handler, so a fatal PLplot error is caught with a longjmp out of the exit handler; and
 * plabort() only prints, so its message is kept and turned into a gw_status.  The PNG goes
 * to the temporary file of a gw_afile through plsfile(), so an interrupted plot never
 * leaves a half image under the final name.
 */
#include <math.h>
#include <setjmp.h>
#include <string.h>
#include <unistd.h>

#include <plplot.h>

#include "gw_analyze.h"

/* cmap0: white background, black ink, then the Okabe-Ito colour-blind-safe palette */
static const int plot_palette[][3] = {{255, 255, 255}, {0, 0, 0},      {0, 114, 178},
                                      {213, 94, 0},    {0, 158, 115},  {204, 121, 167},
                                      {230, 159, 0},   {86, 180, 233}, {240, 228, 66}};
enum { PLOT_NCOL = sizeof plot_palette / sizeof plot_palette[0], PLOT_FIRST_SERIES = 2 };

/* open circles, crosses, squares, triangles, diamonds, plus (the seed's Fig. 1 uses the
 * first two); UTF-8 so the legend and the data show the same glyph */
static const char *const plot_symbols[] = {"○", "×", "□", "△", "◇", "+"};
enum { PLOT_NSYM = sizeof plot_symbols / sizeof plot_symbols[0] };

static jmp_buf plot_jmp;
static char plot_abort_msg[256];

/* plexit() would exit the program: jump back into gw_plot_png instead */
static int plot_on_exit(const char *msg)
{
  snprintf(plot_abort_msg, sizeof plot_abort_msg, "%s", msg ? msg : "PLplot error");
  longjmp(plot_jmp, 1);
}

/* plabort() only prints: remember its message */
static void plot_on_abort(const char *msg)
{
  snprintf(plot_abort_msg, sizeof plot_abort_msg, "%s", msg ? msg : "PLplot error");
}

gw_plot_params gw_plot_params_default(void)
{
  gw_plot_params p = {.title = NULL,
                      .xlabel = "x",
                      .ylabel = "y",
                      .width = 1200,
                      .height = 900,
                      .logx = 0,
                      .legend_corner = 0};
  return p;
}

/* x as plotted: log10 on a log axis, NaN where it cannot be shown */
static double plot_x(const gw_plot_params *par, double x)
{
  if (!par->logx)
    return x;
  return x > 0.0 ? log10(x) : NAN;
}

/* data range of every drawable point, error bars included */
static int plot_range(const gw_plot_params *par, int ns, const gw_plot_series *s, double *lim)
{
  lim[0] = lim[2] = INFINITY;
  lim[1] = lim[3] = -INFINITY;
  for (int k = 0; k < ns; k++)
    for (size_t i = 0; i < s[k].n; i++) {
      double x = plot_x(par, s[k].x[i]), y = s[k].y[i];
      double e = s[k].yerr && isfinite(s[k].yerr[i]) ? s[k].yerr[i] : 0.0;
      if (!isfinite(x) || !isfinite(y))
        continue;
      lim[0] = fmin(lim[0], x);
      lim[1] = fmax(lim[1], x);
      lim[2] = fmin(lim[2], y - e);
      lim[3] = fmax(lim[3], y + e);
    }
  if (!(lim[1] >= lim[0]))
    return 0;
  for (int a = 0; a < 4; a += 2) {
    double pad =
        lim[a + 1] > lim[a] ? 0.05 * (lim[a + 1] - lim[a]) : 0.05 * fmax(fabs(lim[a]), 1.0);
    lim[a] -= pad;
    lim[a + 1] += pad;
  }
  return 1;
}

/* draw one series: error bars, joining line, symbols; skips non-finite points */
static void plot_series(const gw_plot_params *par, const gw_plot_series *s, int k)
{
  plcol0(PLOT_FIRST_SERIES + k % (PLOT_NCOL - PLOT_FIRST_SERIES));
  PLFLT x[256], y[256], lo[256], hi[256];
  size_t i = 0;
  while (i < s->n) {
    // chunks of finite points, so a gap breaks the line instead of bridging it
    int m = 0, me = 0;
    PLFLT ex[256];
    for (; i < s->n && m < 256; i++) {
      double xi = plot_x(par, s->x[i]), yi = s->y[i];
      if (!isfinite(xi) || !isfinite(yi)) {
        if (m)
          break;
        continue;
      }
      x[m] = xi;
      y[m++] = yi;
      if (s->yerr && isfinite(s->yerr[i])) {
        ex[me] = xi;
        lo[me] = yi - s->yerr[i];
        hi[me++] = yi + s->yerr[i];
      }
    }
    if (me)
      plerry(me, ex, lo, hi);
    if (m > 1 && !s->symbol_only)
      plline(m, x, y);
    // a dense curve keeps its line but shows at most about 40 symbols, so it stays legible
    size_t stride = s->symbol_only || s->n <= 60 ? 1 : (s->n + 39) / 40;
    int ms = 0;
    for (int j = 0; j < m; j += (int)stride) {
      x[ms] = x[j];
      y[ms++] = y[j];
    }
    if (ms)
      plstring(ms, x, y, plot_symbols[k % PLOT_NSYM]);
    if (m == 256 && i < s->n)
      i--; // repeat the last point so the line stays joined across chunks
  }
}

/* legend in the requested corner */
static void plot_legend(const gw_plot_params *par, int ns, const gw_plot_series *s)
{
  enum { MAXL = 16 };
  int n = ns < MAXL ? ns : MAXL;
  PLINT opt[MAXL], tcol[MAXL], lcol[MAXL], lsty[MAXL], scol[MAXL], snum[MAXL];
  PLFLT lwid[MAXL], sscale[MAXL];
  const char *text[MAXL], *sym[MAXL];
  for (int k = 0; k < n; k++) {
    opt[k] = (s[k].symbol_only ? 0 : PL_LEGEND_LINE) | PL_LEGEND_SYMBOL;
    tcol[k] = 1;
    lcol[k] = scol[k] = PLOT_FIRST_SERIES + k % (PLOT_NCOL - PLOT_FIRST_SERIES);
    lsty[k] = 1;
    lwid[k] = 2.0;
    sscale[k] = 1.0;
    snum[k] = 1;
    text[k] = s[k].label ? s[k].label : "";
    sym[k] = plot_symbols[k % PLOT_NSYM];
  }
  static const PLINT corner[4] = {
      PL_POSITION_RIGHT | PL_POSITION_TOP, PL_POSITION_RIGHT | PL_POSITION_BOTTOM,
      PL_POSITION_LEFT | PL_POSITION_TOP, PL_POSITION_LEFT | PL_POSITION_BOTTOM};
  PLFLT w, h;
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           corner[par->legend_corner & 3] | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 0.02, 0.02,
           0.1, 0, 1, 1, 0, 0, n, opt, 1.0, 1.0, 2.0, 0.0, tcol, text, NULL, NULL, NULL, NULL, lcol,
           lsty, lwid, scol, sscale, snum, sym);
}

/* the whole figure on the current stream */
static void plot_draw(const gw_plot_params *par, int ns, const gw_plot_series *s, const double *lim)
{
  pladv(0);
  plvpor(0.15, 0.96, 0.15, par->title ? 0.91 : 0.96);
  plwind(lim[0], lim[1], lim[2], lim[3]);
  plcol0(1);
  plwidth(1.5);
  plbox(par->logx ? "bcnstl" : "bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  pllab(par->xlabel, par->ylabel, par->title ? par->title : "");
  plwidth(2.0);
  for (int k = 0; k < ns; k++)
    plot_series(par, &s[k], k);
  plwidth(1.0);
  if (ns > 0)
    plot_legend(par, ns, s);
}

/* start a stream of our own writing a PNG into fp */
static void plot_begin(const gw_plot_params *par, FILE *fp)
{
  PLINT strm;
  plmkstrm(&strm);
  plsdev("pngcairo");
  plsfile(fp);
  plspage(0.0, 0.0, par->width, par->height, 0, 0);
  plscmap0n(PLOT_NCOL);
  for (int c = 0; c < PLOT_NCOL; c++)
    plscol0(c, plot_palette[c][0], plot_palette[c][1], plot_palette[c][2]);
  plinit();
  plschr(0.0, 1.3);
}

/* a second stream on the same open file */
static FILE *plot_dup(FILE *fp)
{
  fflush(fp);
  int fd = dup(fileno(fp));
  FILE *d = fd >= 0 ? fdopen(fd, "wb") : NULL;
  if (fd >= 0 && !d)
    close(fd);
  return d;
}

gw_status gw_plot_png(const char *path, const gw_plot_params *par, int ns, const gw_plot_series *s)
{
  double lim[4];
  if (par->width < 100 || par->height < 100)
    return gw_error(GW_ERR_ARG, "figure of %dx%d pixels is too small", par->width, par->height);
  if (!plot_range(par, ns, s, lim))
    return gw_error(GW_ERR_ARG, "nothing to plot: no finite points%s",
                    par->logx ? " with x > 0 on a log axis" : "");
  gw_afile af;
  gw_status st = gw_afile_open(path, &af);
  if (st != GW_OK)
    return st;
  plot_abort_msg[0] = '\0';
  plsexit(plot_on_exit);
  plsabort(plot_on_abort);
  if (setjmp(plot_jmp)) {
    gw_afile_abort(&af);
    return gw_error(GW_ERR_IO, "%s: PLplot failed: %s", path, plot_abort_msg);
  }
  // PLplot closes the file it is given when the stream ends: give it a duplicate
  FILE *dup_fp = plot_dup(af.fp);
  if (!dup_fp) {
    gw_afile_abort(&af);
    return gw_error(GW_ERR_IO, "%s: cannot duplicate the output for PLplot", path);
  }
  plot_begin(par, dup_fp);
  plot_draw(par, ns, s, lim);
  plend1();
  plsexit(NULL);
  plsabort(NULL);
  if (plot_abort_msg[0]) {
    gw_afile_abort(&af);
    return gw_error(GW_ERR_IO, "%s: PLplot failed: %s", path, plot_abort_msg);
  }
  return gw_afile_commit(&af);
}
