/* tests/fuzz/fuzz_numbers.c -- the number parsers (core/numbers.c) and the command-line
 * option parser with its number, range and selection helpers (cli/opts.c).  The input is
 * an argument vector, one argument a line. */
#include <math.h>

#include "cli.h"
#include "fuzz.h"

#define MAX_ARGS 64

static gw_opt table[] = {
    {"amplitude", 'a', "A", NULL, "a number", NULL},
    {"shakes", 'n', "N", "10", "an integer in range", NULL},
    {"frames", 0, "I:J:K", NULL, "a frame range", NULL},
    {"shake", 0, "LIST", NULL, "shakes", NULL},
    {"branch", 0, "B", NULL, "a branch", NULL},
    {"ramp", 0, "R", NULL, "a ramp", NULL},
    {"tol", 0, "T", "1e-6", "a tolerance", NULL},
    GW_CLI_READ_OPTS,
    {"quiet", 'q', NULL, NULL, "a flag", NULL},
    {NULL, 0, NULL, NULL, NULL, NULL},
};

static const gw_cmd_info cmd = {"fuzz", "[options] FILE", "fuzzes the option parser", NULL};

/* a number that parses must be finite and survive formatting exactly */
static void check_number(const char *t)
{
  double x, y;
  long long k;
  char buf[40];
  if (gw_parse_double(t, &x) == GW_OK) {
    if (!isfinite(x) || gw_parse_double(gw_format_double(x, buf, sizeof buf), &y) != GW_OK ||
        memcmp(&x, &y, sizeof x) != 0) {
      abort();
    }
  }
  if (gw_parse_ll(t, &k) == GW_OK) {
    snprintf(buf, sizeof buf, "%lld", k);
    if (gw_parse_ll(buf, &k) != GW_OK) {
      abort();
    }
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  static int quiet;
  if (!quiet) {
    quiet = freopen("/dev/null", "w", stdout) != NULL; /* --help text */
  }
  char *text = gw_fuzz_string(data, size);
  char *argv[MAX_ARGS + 1], *pos[MAX_ARGS + 1];
  int argc = 0;
  argv[argc++] = "fuzz";
  for (char *save = NULL, *t = strtok_r(text, "\n", &save); t && argc < MAX_ARGS;
       t = strtok_r(NULL, "\n", &save)) {
    argv[argc++] = t;
    check_number(t);
  }
  argv[argc] = NULL;
  for (gw_opt *o = table; o->name; o++) {
    o->value = NULL;
  }
  int npos = 0;
  if (gw_cli_parse(&cmd, table, argc, argv, &npos, pos) < 0) {
    double a = 0;
    long long n = 0;
    gw_select s;
    gw_read_opts ro;
    gw_cli_double(&cmd, table, "amplitude", &a);
    if (gw_cli_long(&cmd, table, "shakes", 0, 1LL << 40, &n) < 0 && (n < 0 || n > 1LL << 40)) {
      abort();
    }
    if (gw_cli_select(&cmd, table, &s) < 0) {
      gw_select_free(&s);
    }
    gw_cli_read_opts(&cmd, table, &ro);
  }
  free(text);
  return 0;
}
