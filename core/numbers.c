/* core/numbers.c -- strict number parsing, a fast exact decimal scanner, printf's %g text by
 * integer arithmetic, and shortest exact formatting. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gw_core.h"
#include "gw_version.h"

gw_status gw_parse_double(const char *s, double *out)
{
  char *end;
  double x = gw_scan_double(s, &end); /* strtod's value and end, faster on plain decimals */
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

/* x = m 2^q with m < 2^53 an integer; the decimal exponent e such that x*10^(P-1-e)
 * lies in [10^(P-1), 10^P), and that scaled value split at the integer into floor and a
 * rounding remainder -- all exact 128-bit integer arithmetic, so the digits are those of
 * the exact binary value, as glibc's printf computes them. */
#ifdef __SIZEOF_INT128__
__extension__ typedef unsigned __int128 u128;

/* clang-format off */
static const uint64_t pow10_u64[18] = {
    1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL, 10000000ULL,
    100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL, 1000000000000ULL,
    10000000000000ULL, 100000000000000ULL, 1000000000000000ULL, 10000000000000000ULL,
    100000000000000000ULL};
/* clang-format on */

/* 10^k for k = 0 .. 22 (10^22 < 2^74: m 10^k stays below 2^127) */
static u128 pow10_u128(int k)
{
  return k <= 17 ? pow10_u64[k] : (u128)pow10_u64[17] * pow10_u64[k - 17];
}

/* |x| (finite, non-zero) rounded half-even to p significant digits: the p-digit integer
 * *q and the exponent *x10 of its first digit; 0 when x is outside the exact range
 * (10^(p-1-e) must be at most 10^22 and at least 1), so the caller falls back to printf */
static int round_digits(double x, int p, uint64_t *q, int *x10)
{
  int e2;
  double fr = frexp(fabs(x), &e2);                    /* |x| = fr 2^e2, fr in [0.5, 1) */
  uint64_t m = (uint64_t)ldexp(fr, 53);               /* exact: 53 bits */
  int sh = 53 - e2;                                   /* |x| = m / 2^sh */
  int e = (int)floor((e2 - 1) * 0.30102999566398120); /* floor(log10|x|) or one less */
  for (int tries = 0; tries < 3; tries++) {
    int k = p - 1 - e;
    if (k < 0 || k > 22 || sh > 127 || sh < -8)
      return 0;
    u128 n = (u128)m * pow10_u128(k), fl, rem = 0, half = 0;
    if (sh > 0) {
      fl = n >> sh;
      rem = n & (((u128)1 << sh) - 1);
      half = (u128)1 << (sh - 1);
    } else {
      fl = n << -sh;
    }
    if (fl < pow10_u64[p - 1]) {
      e--;
      continue;
    }
    if (fl >= pow10_u64[p]) {
      e++;
      continue;
    }
    uint64_t r = (uint64_t)fl + (sh > 0 && (rem > half || (rem == half && (fl & 1))));
    if (r == pow10_u64[p]) { /* 9.99.. rounded up to 10.0.. */
      r = pow10_u64[p - 1];
      e++;
    }
    *q = r;
    *x10 = e;
    return 1;
  }
  return 0;
}

/* the %g layout of the p digits q with first-digit exponent x10: fixed for -4 <= x10 < p,
 * exponential otherwise, trailing zeros and a bare point dropped (C11 7.21.6.1) */
static int layout_g(int neg, uint64_t q, int x10, int p, char *buf)
{
  char d[17];
  for (int i = p - 1; i >= 0; i--, q /= 10)
    d[i] = (char)('0' + q % 10);
  int nd = p;
  while (nd > 1 && d[nd - 1] == '0')
    nd--;
  char *o = buf;
  if (neg)
    *o++ = '-';
  if (x10 >= -4 && x10 < p) {
    if (x10 < 0) {
      *o++ = '0';
      *o++ = '.';
      for (int i = 0; i < -x10 - 1; i++)
        *o++ = '0';
      memcpy(o, d, (size_t)nd);
      o += nd;
    } else {
      memcpy(o, d, (size_t)x10 + 1);
      o += x10 + 1;
      if (nd > x10 + 1) {
        *o++ = '.';
        memcpy(o, d + x10 + 1, (size_t)(nd - x10 - 1));
        o += nd - x10 - 1;
      }
    }
  } else {
    *o++ = d[0];
    if (nd > 1) {
      *o++ = '.';
      memcpy(o, d + 1, (size_t)nd - 1);
      o += nd - 1;
    }
    *o++ = 'e';
    *o++ = x10 < 0 ? '-' : '+';
    int a = x10 < 0 ? -x10 : x10;
    if (a >= 100)
      *o++ = (char)('0' + a / 100);
    *o++ = (char)('0' + a / 10 % 10);
    *o++ = (char)('0' + a % 10);
  }
  *o = '\0';
  return (int)(o - buf);
}
#endif

int gw_format_g(double x, int digits, char *buf)
{
#ifdef __SIZEOF_INT128__
  int p = digits < 1 ? 1 : digits;
  if (p <= 17 && isfinite(x)) {
    if (x == 0.0) {
      int neg = signbit(x) != 0;
      memcpy(buf, "-0" + !neg, 3 - (size_t)!neg);
      return 1 + neg;
    }
    uint64_t q;
    int x10;
    if (round_digits(x, p, &q, &x10))
      return layout_g(signbit(x) != 0, q, x10, p, buf);
  }
#endif
  return snprintf(buf, GW_FORMAT_G_SIZE, "%.*g", digits, x);
}

char *gw_format_double(double x, char *buf, size_t size)
{
  /* the shortest of 15, 16, 17 digits that reads back exactly: A=0.29 stays 0.29 */
  char t[GW_FORMAT_G_SIZE];
  for (int digits = 15; digits <= 17; digits++) {
    char *end;
    gw_format_g(x, digits, t);
    if (gw_scan_double(t, &end) == x)
      break;
  }
  snprintf(buf, size, "%s", t);
  return buf;
}

/* the digits at *c into *w while they fit 19 significant digits (*nd counts them; more
 * set *nd past 19); returns the digits read */
static int scan_digits(const char **c, uint64_t *w, int *nd)
{
  int n = 0;
  for (; **c >= '0' && **c <= '9'; (*c)++, n++) {
    if (*w == 0 && **c == '0')
      continue; /* a leading zero */
    if (++*nd <= 19)
      *w = *w * 10 + (uint64_t)(**c - '0');
  }
  return n;
}

#ifdef __SIZEOF_INT128__
/* w 10^e10 correctly rounded for 2^53 < w < 2^64 (17 to 19 digits, as the simulator
 * writes them) and -21 <= e10 <= 19, by exact integers: a product below 2^128, or w
 * shifted to the top of 128 bits divided by 10^-e10, whose remainder is folded into the
 * quotient's lowest bit (the quotient keeps at least 55 bits, so that bit lies below the
 * rounding bit); the one rounding is the conversion to double, and scaling by a power of
 * two is exact.  Returns 0 outside that range. */
static int scale_exact(uint64_t w, int e10, double *x)
{
  if (e10 > 19 || e10 < -21)
    return 0;
  if (e10 >= 0) {
    *x = (double)((u128)w * pow10_u128(e10));
    return 1;
  }
  int sh = 64 + __builtin_clzll(w);
  u128 n = (u128)w << sh, d = pow10_u128(-e10), q = n / d;
  *x = ldexp((double)(q | (n - q * d != 0)), -sh);
  return 1;
}
#else
static int scale_exact(uint64_t w, int e10, double *x)
{
  (void)w, (void)e10, (void)x;
  return 0;
}
#endif

/* Clinger's fast path: an integer w <= 2^53 times or divided by 10^k, k <= 22, is one
 * operation on two exact doubles, rounded once, hence strtod's correctly rounded value;
 * longer integers take the exact path above; everything else (more than 19 digits,
 * larger exponents, hex, inf, nan, a token not followed by a separator) goes to strtod
 * itself. */
double gw_scan_double(const char *s, char **end)
{
  static const double p10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char *c = s + (*s == '-' || *s == '+');
  uint64_t w = 0;
  int nd = 0, any = scan_digits(&c, &w, &nd), e10 = 0;
  if (*c == '.') {
    c++;
    const char *f = c;
    any += scan_digits(&c, &w, &nd);
    e10 = -(int)(c - f);
  }
  if (any && (*c == 'e' || *c == 'E')) {
    c++;
    int eneg = *c == '-', x = 0;
    c += *c == '-' || *c == '+';
    if (*c < '0' || *c > '9')
      any = 0;
    for (; *c >= '0' && *c <= '9'; c++)
      x = x < 10000 ? x * 10 + (*c - '0') : x;
    e10 += eneg ? -x : x;
  }
  int sep = *c == '\0' || *c == ' ' || *c == '\t' || *c == ',' || *c == '\n' || *c == '\r';
  if (!any || !sep || nd > 19)
    return strtod(s, end);
  double x;
  if (w == 0)
    x = 0.0;
  else if (w <= (1ULL << 53) && e10 >= -22 && e10 <= 22)
    x = e10 < 0 ? (double)w / p10[-e10] : (double)w * p10[e10];
  else if (w <= (1ULL << 53) || !scale_exact(w, e10, &x))
    return strtod(s, end);
  *end = (char *)(uintptr_t)c; /* strtod's signature: the end in the caller's string */
  return *s == '-' ? -x : x;
}

const char *gw_version(void)
{
  return GW_VERSION_STRING;
}
