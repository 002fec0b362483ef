/* core/error.c -- per-thread error messages and a replaceable handler. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "gw_core.h"

#define GW_MSG_MAX 1024

static _Thread_local char last_msg[GW_MSG_MAX];
static gw_error_handler handler;
static void *handler_user;

/* length of the valid UTF-8 sequence at s that is not a C1 control, else 0 */
static size_t utf8_printable(const unsigned char *s)
{
  size_t n = s[0] >= 0xf0 ? 4 : s[0] >= 0xe0 ? 3 : s[0] >= 0xc2 ? 2 : 0;
  if (n == 0 || s[0] > 0xf4) {
    return 0;
  }
  for (size_t k = 1; k < n; k++) {
    if ((s[k] & 0xc0) != 0x80) {
      return 0;
    }
  }
  /* overlong, surrogate, beyond U+10FFFF, and U+0080..U+009F (C1: CSI is U+009B) */
  if ((s[0] == 0xe0 && s[1] < 0xa0) || (s[0] == 0xed && s[1] >= 0xa0) ||
      (s[0] == 0xf0 && s[1] < 0x90) || (s[0] == 0xf4 && s[1] >= 0x90) ||
      (s[0] == 0xc2 && s[1] < 0xa0)) {
    return 0;
  }
  return n;
}

size_t gw_error_escape(char *dst, size_t size, const char *src)
{
  static const char named[] = "\aa\bb\tt\nn\vv\ff\rr";
  const unsigned char *s = (const unsigned char *)src;
  size_t k = 0;
  if (size == 0) {
    return 0;
  }
  while (*s) {
    char piece[8];
    size_t len = 1, take = 1;
    const char *nm = *s < 0x20 ? strchr(named, *s) : NULL;
    if (*s >= 0x20 && *s < 0x7f) {
      piece[0] = (char)*s;
    } else if (nm && (nm - named) % 2 == 0) {
      piece[0] = '\\';
      piece[1] = nm[1];
      len = 2;
    } else if (*s >= 0x80 && (take = utf8_printable(s)) > 0) {
      memcpy(piece, s, take);
      len = take;
    } else {
      take = 1;
      len = (size_t)snprintf(piece, sizeof piece, "\\x%02x", *s);
    }
    if (k + len >= size) {
      break; /* never cut an escape or a character in half */
    }
    memcpy(dst + k, piece, len);
    k += len;
    s += take;
  }
  dst[k] = '\0';
  return k;
}

__attribute__((format(printf, 3, 0))) static gw_status record(gw_status status, const char *prefix,
                                                              const char *fmt, va_list ap)
{
  /* format aside first: an argument may be last_msg itself (re-issuing a message) */
  char raw[GW_MSG_MAX];
  size_t len = (size_t)snprintf(raw, sizeof raw, "%s", prefix);
  if (len < sizeof raw) {
    vsnprintf(raw + len, sizeof raw - len, fmt, ap);
  }
  /* messages quote input: its control bytes must not reach a terminal raw */
  gw_error_escape(last_msg, sizeof last_msg, raw);
  if (handler) {
    handler(status, last_msg, handler_user);
  }
  return status;
}

gw_status gw_error(gw_status status, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  record(status, "", fmt, ap);
  va_end(ap);
  return status;
}

static void location(char *buf, size_t size, const char *file, long line)
{
  if (line > 0) {
    snprintf(buf, size, "%s:%ld: ", file, line);
  } else {
    snprintf(buf, size, "%s: ", file);
  }
}

gw_status gw_error_at(gw_status status, const char *file, long line, const char *fmt, ...)
{
  char prefix[512];
  location(prefix, sizeof prefix, file, line);
  va_list ap;
  va_start(ap, fmt);
  record(status, prefix, fmt, ap);
  va_end(ap);
  return status;
}

gw_status gw_error_prefix(gw_status status, const char *file, long line)
{
  char msg[GW_MSG_MAX];
  snprintf(msg, sizeof msg, "%s", last_msg);
  return gw_error_at(status, file, line, "%s", msg);
}

const char *gw_error_message(void)
{
  return last_msg;
}

void gw_error_clear(void)
{
  last_msg[0] = '\0';
}

void gw_error_set_handler(gw_error_handler h, void *user)
{
  handler = h;
  handler_user = user;
}

const char *gw_status_name(gw_status status)
{
  switch (status) {
    case GW_OK:
      return "ok";
    case GW_END:
      return "end of input";
    case GW_ERR_IO:
      return "i/o error";
    case GW_ERR_FORMAT:
      return "format error";
    case GW_ERR_NOMEM:
      return "out of memory";
    case GW_ERR_ARG:
      return "invalid argument";
    case GW_ERR_RANGE:
      return "no match";
    case GW_ERR_NUMERIC:
      return "numerical failure";
  }
  return "unknown status";
}
