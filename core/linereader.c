/* core/linereader.c -- buffered, line-counting input that refuses binary data. */
#include <stdlib.h>
#include <string.h>

#include "internal.h"

#define CHUNK (1 << 16)

gw_status gw_lines_init(gw_lines *l, FILE *fp, const char *path)
{
  memset(l, 0, sizeof *l);
  l->fp = fp;
  l->path = path;
  l->cap = 2 * CHUNK;
  l->buf = malloc(l->cap + 1);
  if (!l->buf) {
    return gw_error(GW_ERR_NOMEM, "out of memory for a read buffer");
  }
  return GW_OK;
}

void gw_lines_free(gw_lines *l)
{
  free(l->buf);
  l->buf = NULL;
}

/* make room and read more bytes after the unconsumed tail; returns bytes read */
static gw_status fill(gw_lines *l, size_t *got)
{
  if (l->pos > 0) {
    memmove(l->buf, l->buf + l->pos, l->len - l->pos);
    l->len -= l->pos;
    l->pos = 0;
  }
  if (l->cap - l->len < CHUNK) {
    if (l->cap >= GW_LINE_MAX + CHUNK) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno + 1,
                         "line longer than %d bytes (binary or corrupt input?)", GW_LINE_MAX);
    }
    char *b = realloc(l->buf, 2 * l->cap + 1);
    if (!b) {
      return gw_error(GW_ERR_NOMEM, "out of memory for a read buffer");
    }
    l->buf = b;
    l->cap *= 2;
  }
  *got = fread(l->buf + l->len, 1, l->cap - l->len, l->fp);
  if (*got == 0 && ferror(l->fp)) {
    return gw_error_at(GW_ERR_IO, l->path, l->lineno + 1, "read error");
  }
  l->len += *got;
  return GW_OK;
}

static gw_status find_line(gw_lines *l, char **line, size_t *len, int consume)
{
  for (;;) {
    char *start = l->buf + l->pos;
    char *nl = memchr(start, '\n', l->len - l->pos);
    size_t got = 1;
    if (!nl && !l->eof) {
      gw_status st = fill(l, &got);
      if (st != GW_OK) {
        return st;
      }
      if (got == 0) {
        l->eof = 1;
      }
      continue;
    }
    size_t n = nl ? (size_t)(nl - start) : l->len - l->pos;
    if (!nl && n == 0) {
      *line = NULL;
      *len = 0;
      return GW_OK;
    }
    if (n > GW_LINE_MAX) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno + 1,
                         "line longer than %d bytes (binary or corrupt input?)", GW_LINE_MAX);
    }
    if (memchr(start, '\0', n)) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno + 1,
                         "NUL byte in input: this is not a text trajectory");
    }
    start[n] = '\0'; /* overwrites the newline, or the spare byte after the buffer */
    size_t m = n;
    if (m > 0 && start[m - 1] == '\r') {
      start[--m] = '\0';
    }
    l->pos += nl ? n + 1 : n;
    l->lineno++;
    if (!consume) {
      /* keep it for the next gw_lines_next: the buffer is not touched until then */
      l->peeked = start;
      l->peeked_len = m;
    }
    *line = start;
    *len = m;
    return GW_OK;
  }
}

gw_status gw_lines_next(gw_lines *l, char **line, size_t *len)
{
  if (l->peeked) {
    *line = l->peeked;
    *len = l->peeked_len;
    l->peeked = NULL;
    return GW_OK;
  }
  return find_line(l, line, len, 1);
}

gw_status gw_lines_peek(gw_lines *l, char **line, size_t *len)
{
  if (l->peeked) {
    *line = l->peeked;
    *len = l->peeked_len;
    return GW_OK;
  }
  return find_line(l, line, len, 0);
}

/* Finds each line's end with one memchr and the buffer's first NUL byte with one more per
 * fill, not one a line: a skipped line costs about what finding its newline costs. */
gw_status gw_lines_skip(gw_lines *l, size_t n, size_t *done)
{
  size_t k = 0;
  if (n > 0 && l->peeked) { /* already checked and counted */
    l->peeked = NULL;
    k++;
  }
  char *nul = NULL;
  int stale = 1; /* nul not yet looked for in the buffer as it is now */
  while (k < n) {
    char *start = l->buf + l->pos, *end = l->buf + l->len;
    char *nl = memchr(start, '\n', (size_t)(end - start));
    if (!nl && !l->eof) {
      size_t got = 1;
      gw_status st = fill(l, &got);
      if (st != GW_OK) {
        return st;
      }
      l->eof = got == 0;
      stale = 1;
      continue;
    }
    if (!nl && start == end) {
      break; /* the end of the file */
    }
    char *stop = nl ? nl : end;
    if ((size_t)(stop - start) > GW_LINE_MAX) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno + 1,
                         "line longer than %d bytes (binary or corrupt input?)", GW_LINE_MAX);
    }
    if (stale) {
      nul = memchr(start, '\0', (size_t)(end - start));
      stale = 0;
    }
    if (nul && nul < stop) {
      return gw_error_at(GW_ERR_FORMAT, l->path, l->lineno + 1,
                         "NUL byte in input: this is not a text trajectory");
    }
    l->pos = (size_t)(stop - l->buf) + (nl != NULL);
    l->lineno++;
    k++;
  }
  *done = k;
  return GW_OK;
}

int gw_split(char *s, char **tok, int max)
{
  int n = 0;
  while (*s && n < max) {
    while (*s == ' ' || *s == '\t') {
      s++;
    }
    if (!*s) {
      break;
    }
    tok[n++] = s;
    while (*s && *s != ' ' && *s != '\t') {
      s++;
    }
    if (*s) {
      *s++ = '\0';
    }
  }
  return n;
}

int gw_next_double(char **s, double *out)
{
  char *end;
  double x = gw_scan_double(*s, &end);
  if (end == *s || (*end != '\0' && *end != ' ' && *end != '\t')) {
    return 0;
  }
  *out = x;
  *s = end;
  return 1;
}
