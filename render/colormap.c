/* render/colormap.c -- colour maps: a viridis-like perceptual ramp, the
 * Okabe-Ito colour-blind-safe categorical palette, and nice tick values. */
#include <math.h>
#include <string.h>

#include "gw_render.h"

/* matplotlib's viridis at 9 evenly spaced points (#440154 #472c7a #3b518b #2c718e
 * #21908d #27ad81 #5cc863 #aadc32 #fde725); linear interpolation between them keeps
 * lightness monotonic, which is what makes it readable in grey and to colour-blind eyes */
static const float viridis[9][3] = {
    {0.267f, 0.004f, 0.329f}, {0.278f, 0.173f, 0.478f}, {0.231f, 0.318f, 0.545f},
    {0.173f, 0.443f, 0.557f}, {0.129f, 0.565f, 0.553f}, {0.153f, 0.678f, 0.506f},
    {0.361f, 0.784f, 0.388f}, {0.667f, 0.863f, 0.196f}, {0.992f, 0.906f, 0.145f}};

/* Okabe & Ito (2008) palette without black, most distinct first */
static const float okabe_ito[8][3] = {
    {0.000f, 0.447f, 0.698f}, /* blue */
    {0.902f, 0.624f, 0.000f}, /* orange */
    {0.000f, 0.620f, 0.451f}, /* bluish green */
    {0.835f, 0.369f, 0.000f}, /* vermillion */
    {0.337f, 0.706f, 0.914f}, /* sky blue */
    {0.800f, 0.475f, 0.655f}, /* reddish purple */
    {0.941f, 0.894f, 0.259f}, /* yellow */
    {0.600f, 0.600f, 0.600f}  /* grey */
};

/* structure classes keep one colour in every figure, whatever else is present */
static const struct {
  const char *name;
  int colour; /* index into okabe_ito */
} known[] = {{"fcc", 2},        {"hcp", 3},   {"bcc", 0},    {"ico", 6},  {"icosahedral", 6},
             {"disordered", 7}, {"other", 7}, {"liquid", 7}, {"solid", 4}};

gw_status gw_cmap_parse(const char *name, gw_cmap *out)
{
  if (!strcmp(name, "viridis")) {
    *out = GW_CMAP_VIRIDIS;
  } else if (!strcmp(name, "categorical")) {
    *out = GW_CMAP_CATEGORICAL;
  } else {
    return gw_error(GW_ERR_ARG, "unknown colormap \"%s\" (valid: viridis, categorical)", name);
  }
  return GW_OK;
}

void gw_cmap_eval(gw_cmap map, double t, float rgb[3])
{
  (void)map;
  t = t < 0 || t != t ? 0 : t > 1 ? 1 : t;
  double x = t * 8;
  int k = x >= 8 ? 7 : (int)x;
  double u = x - k;
  for (int c = 0; c < 3; c++) {
    rgb[c] = (float)((1 - u) * viridis[k][c] + u * viridis[k + 1][c]);
  }
}

void gw_cmap_category(const gw_categories *cats, int k, float rgb[3])
{
  int idx = k;
  if (cats && k >= 0 && k < cats->n) {
    for (size_t j = 0; j < sizeof known / sizeof known[0]; j++) {
      if (!strcmp(cats->name[k], known[j].name)) {
        memcpy(rgb, okabe_ito[known[j].colour], 3 * sizeof *rgb);
        return;
      }
    }
  }
  idx = ((idx % 8) + 8) % 8;
  memcpy(rgb, okabe_ito[idx], 3 * sizeof *rgb);
}

void gw_cmap_apply(gw_cmap map, const gw_categories *cats, double lo, double hi, size_t n,
                   const double *vals, float *rgb)
{
  double span = hi - lo;
  for (size_t i = 0; i < n; i++) {
    if (map == GW_CMAP_CATEGORICAL) {
      gw_cmap_category(cats, (int)llround(vals[i]), rgb + 3 * i);
    } else {
      gw_cmap_eval(map, span > 0 ? (vals[i] - lo) / span : 0.5, rgb + 3 * i);
    }
  }
}

int gw_nice_ticks(double lo, double hi, int max, double *ticks)
{
  if (!(hi > lo) || max < 2) {
    if (max >= 1) {
      ticks[0] = lo;
      return 1;
    }
    return 0;
  }
  double raw = (hi - lo) / (max - 1), mag = pow(10, floor(log10(raw))), step = mag;
  static const double mult[] = {1, 2, 2.5, 5, 10};
  for (int k = 0; k < 5; k++) {
    step = mult[k] * mag;
    if ((hi - lo) / step <= max - 1) {
      break;
    }
  }
  int n = 0;
  for (double t = ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step && n < max; t += step) {
    ticks[n++] = fabs(t) < 1e-12 * step ? 0 : t;
  }
  return n;
}
