/* core/rng.c -- GSL generators by name, derived seeds, exact state save and restore. */
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "gw_core.h"

struct gw_rng {
  gsl_rng *r;
};

static const gsl_rng_type *find_type(const char *name)
{
  for (const gsl_rng_type **t = gsl_rng_types_setup(); *t; t++) {
    if (!strcmp((*t)->name, name)) {
      return *t;
    }
  }
  return NULL;
}

gw_status gw_rng_alloc(const char *name, unsigned long long seed, gw_rng **out)
{
  *out = NULL;
  const char *n = name ? name : "mt19937";
  const gsl_rng_type *type = find_type(n);
  if (!type) {
    return gw_error(GW_ERR_ARG, "unknown GSL random number generator \"%s\"", n);
  }
  gw_rng *g = malloc(sizeof *g);
  if (!g || !(g->r = gsl_rng_alloc(type))) {
    free(g);
    return gw_error(GW_ERR_NOMEM, "out of memory for a random number generator");
  }
  /* zero the state first so padding bytes are defined and saved states are reproducible */
  memset(gsl_rng_state(g->r), 0, gsl_rng_size(g->r));
  gsl_rng_set(g->r, (unsigned long)seed);
  *out = g;
  return GW_OK;
}

void gw_rng_free(gw_rng *r)
{
  if (r) {
    gsl_rng_free(r->r);
    free(r);
  }
}

double gw_rng_uniform(gw_rng *r)
{
  return gsl_rng_uniform(r->r);
}

double gw_rng_uniform_pos(gw_rng *r)
{
  return gsl_rng_uniform_pos(r->r);
}

void *gw_rng_gsl(gw_rng *r)
{
  return r->r;
}

const char *gw_rng_name(const gw_rng *r)
{
  return gsl_rng_name(r->r);
}

/* splitmix64's finaliser: consecutive inputs give unrelated outputs */
static unsigned long long mix64(unsigned long long z)
{
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

unsigned long long gw_rng_derive_seed(unsigned long long master, unsigned long long k)
{
  /* keep it within 32 bits: many GSL generators use only the low 32 bits of a seed */
  unsigned long long s = mix64(mix64(master) ^ mix64(k + 1)) & 0xffffffffULL;
  return s ? s : 1;
}

gw_status gw_rng_save(const gw_rng *r, FILE *fp)
{
  const unsigned char *b = gsl_rng_state(r->r);
  size_t n = gsl_rng_size(r->r);
  fprintf(fp, "%s ", gsl_rng_name(r->r));
  for (size_t i = 0; i < n; i++) {
    fprintf(fp, "%02x", b[i]);
  }
  fputc('\n', fp);
  return ferror(fp) ? gw_error(GW_ERR_IO, "error writing generator state") : GW_OK;
}

static int hexval(int c)
{
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  return -1;
}

gw_status gw_rng_load(gw_rng *r, FILE *fp)
{
  char name[64];
  if (fscanf(fp, "%63s", name) != 1 || fgetc(fp) != ' ') {
    return gw_error(GW_ERR_FORMAT, "generator state: missing generator name");
  }
  if (strcmp(name, gsl_rng_name(r->r)) != 0) {
    return gw_error(GW_ERR_FORMAT, "generator state is for \"%s\", not \"%s\"", name,
                    gsl_rng_name(r->r));
  }
  size_t n = gsl_rng_size(r->r);
  unsigned char *tmp = malloc(n);
  if (!tmp) {
    return gw_error(GW_ERR_NOMEM, "out of memory");
  }
  for (size_t i = 0; i < n; i++) {
    int hi = hexval(fgetc(fp)), lo = hexval(fgetc(fp));
    if (hi < 0 || lo < 0) {
      free(tmp);
      return gw_error(GW_ERR_FORMAT, "generator state: bad or short hex data");
    }
    tmp[i] = (unsigned char)(hi * 16 + lo);
  }
  int c = fgetc(fp);
  if (c != '\n' && c != EOF) {
    free(tmp);
    return gw_error(GW_ERR_FORMAT, "generator state: trailing data");
  }
  memcpy(gsl_rng_state(r->r), tmp, n);
  free(tmp);
  return GW_OK;
}
