/* core/error.c -- per-thread error messages and a replaceable handler. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "gw_core.h"

#define GW_MSG_MAX 1024

static _Thread_local char last_msg[GW_MSG_MAX];
static gw_error_handler handler;
static void *handler_user;

static gw_status record(gw_status status, const char *prefix, const char *fmt, va_list ap)
{
  size_t len = (size_t)snprintf(last_msg, sizeof last_msg, "%s", prefix);
  if (len < sizeof last_msg) {
    vsnprintf(last_msg + len, sizeof last_msg - len, fmt, ap);
  }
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

gw_status gw_error_at(gw_status status, const char *file, long line, const char *fmt, ...)
{
  char prefix[512];
  if (line > 0) {
    snprintf(prefix, sizeof prefix, "%s:%ld: ", file, line);
  } else {
    snprintf(prefix, sizeof prefix, "%s: ", file);
  }
  va_list ap;
  va_start(ap, fmt);
  record(status, prefix, fmt, ap);
  va_end(ap);
  return status;
}

const char *gw_error_message(void) { return last_msg; }

void gw_error_clear(void) { last_msg[0] = '\0'; }

void gw_error_set_handler(gw_error_handler h, void *user)
{
  handler = h;
  handler_user = user;
}

const char *gw_status_name(gw_status status)
{
  switch (status) {
  case GW_OK: return "ok";
  case GW_END: return "end of input";
  case GW_ERR_IO: return "i/o error";
  case GW_ERR_FORMAT: return "format error";
  case GW_ERR_NOMEM: return "out of memory";
  case GW_ERR_ARG: return "invalid argument";
  case GW_ERR_RANGE: return "no match";
  case GW_ERR_NUMERIC: return "numerical failure";
  }
  return "unknown status";
}
