/* core/numbers.c -- strict number parsing and shortest exact formatting. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gw_core.h"
#include "gw_version.h"

gw_status gw_parse_double(const char *s, double *out)
{
  char *end;
  errno = 0;
  double x = strtod(s, &end);
  if (end == s || *end != '\0' || !isfinite(x)) {
    return GW_ERR_FORMAT;
  }
  *out = x;
  return GW_OK;
}

gw_status gw_parse_ll(const char *s, long long *out)
{
  char *end;
  errno = 0;
  long long x = strtoll(s, &end, 10);
  if (end == s || *end != '\0' || errno == ERANGE) {
    return GW_ERR_FORMAT;
  }
  *out = x;
  return GW_OK;
}

char *gw_format_double(double x, char *buf, size_t size)
{
  /* the shortest of 15, 16, 17 digits that reads back exactly: A=0.29 stays 0.29 */
  for (int digits = 15; digits <= 17; digits++) {
    snprintf(buf, size, "%.*g", digits, x);
    if (strtod(buf, NULL) == x) {
      break;
    }
  }
  return buf;
}

const char *gw_version(void)
{
  return GW_VERSION_STRING;
}
