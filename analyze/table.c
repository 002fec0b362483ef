/* analyze/table.c -- small CSV tables: the tidy outputs of the analysis commands, read
 * back by fit, model and plot.  Cells may be quoted ("a,b", with "" for a quote); an empty
 * cell or one that is not a number reads as NaN in the numeric view.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gw_analyze.h"

/* one parsed line: cells are NUL-terminated pieces of a private copy */
typedef struct csv_line {
  int n, cap;
  char **cell;
  char *buf;
} csv_line;

/* split text into cells, honouring quotes; text is consumed into l->buf */
static gw_status csv_split(const char *text, csv_line *l)
{
  size_t len = strlen(text);
  free(l->buf);
  l->buf = malloc(len + 1);
  if (!l->buf)
    return gw_error(GW_ERR_NOMEM, "out of memory reading a CSV line");
  l->n = 0;
  char *w = l->buf;
  const char *r = text;
  for (;;) {
    if (l->n == l->cap) {
      int cap = l->cap ? 2 * l->cap : 16;
      char **c = realloc(l->cell, (size_t)cap * sizeof *c);
      if (!c)
        return gw_error(GW_ERR_NOMEM, "out of memory reading a CSV line");
      l->cell = c;
      l->cap = cap;
    }
    l->cell[l->n++] = w;
    int quoted = *r == '"';
    r += quoted;
    while (*r && (quoted || *r != ',')) {
      if (quoted && *r == '"') {
        if (r[1] != '"') {
          quoted = 0;
          r++;
          continue;
        }
        r++;
      }
      *w++ = *r++;
    }
    *w++ = '\0';
    if (*r != ',')
      return GW_OK;
    r++;
  }
}

/* strip a trailing newline (and carriage return) */
static void chomp(char *s)
{
  size_t n = strlen(s);
  while (n && (s[n - 1] == '\n' || s[n - 1] == '\r'))
    s[--n] = '\0';
}

/* duplicate a string */
static char *dup_str(const char *s)
{
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d)
    memcpy(d, s, n);
  return d;
}

/* take the header row */
static gw_status table_header(gw_table *t, const csv_line *l)
{
  t->name = calloc((size_t)l->n, sizeof *t->name);
  if (!t->name)
    return gw_error(GW_ERR_NOMEM, "out of memory reading a CSV header");
  t->ncol = l->n;
  for (int c = 0; c < l->n; c++)
    if (!(t->name[c] = dup_str(l->cell[c])))
      return gw_error(GW_ERR_NOMEM, "out of memory reading a CSV header");
  return GW_OK;
}

/* append one data row */
static gw_status table_row(gw_table *t, const csv_line *l, size_t *cap, const char *path,
                           long lineno)
{
  if (l->n != t->ncol)
    return gw_error_at(GW_ERR_FORMAT, path, lineno, "row has %d cells, the header has %d", l->n,
                       t->ncol);
  size_t nc = (size_t)t->ncol;
  if (t->nrow == *cap) {
    size_t c = *cap ? 2 * *cap : 256;
    char **cell = realloc(t->cell, c * nc * sizeof *cell);
    if (cell)
      t->cell = cell;
    double *num = realloc(t->num, c * nc * sizeof *num);
    if (num)
      t->num = num;
    long *line = realloc(t->line, c * sizeof *line);
    if (line)
      t->line = line;
    if (!cell || !num || !line)
      return gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
    *cap = c;
  }
  for (size_t c = 0; c < nc; c++) {
    char *s = dup_str(l->cell[c]);
    if (!s)
      return gw_error(GW_ERR_NOMEM, "out of memory reading %s", path);
    double v;
    t->cell[t->nrow * nc + c] = s;
    t->num[t->nrow * nc + c] = gw_parse_double(s, &v) == GW_OK ? v : NAN;
  }
  gw_error_clear();
  t->line[t->nrow++] = lineno;
  return GW_OK;
}

/* read every line of fp into t */
static gw_status table_parse(FILE *fp, const char *path, gw_table *t)
{
  csv_line l = {0};
  char *line = NULL;
  size_t linecap = 0, cap = 0;
  long lineno = 0;
  gw_status st = GW_OK;
  while (st == GW_OK && getline(&line, &linecap, fp) >= 0) {
    lineno++;
    chomp(line);
    if (line[0] == '\0' || line[0] == '#')
      continue;
    st = csv_split(line, &l);
    if (st == GW_OK)
      st = t->name ? table_row(t, &l, &cap, path, lineno) : table_header(t, &l);
  }
  if (st == GW_OK && ferror(fp))
    st = gw_error_at(GW_ERR_IO, path, 0, "read error");
  if (st == GW_OK && !t->name)
    st = gw_error_at(GW_ERR_FORMAT, path, 0, "empty table: no header row");
  free(line);
  free(l.cell);
  free(l.buf);
  return st;
}

gw_status gw_table_read(const char *path, gw_table **out)
{
  *out = NULL;
  int is_stdin = strcmp(path, "-") == 0;
  FILE *fp = is_stdin ? stdin : fopen(path, "r");
  if (!fp)
    return gw_error_at(GW_ERR_IO, path, 0, "cannot open for reading");
  gw_table *t = calloc(1, sizeof *t);
  gw_status st = t ? table_parse(fp, path, t) : gw_error(GW_ERR_NOMEM, "out of memory");
  if (!is_stdin)
    fclose(fp);
  if (st != GW_OK) {
    gw_table_free(t);
    return st;
  }
  *out = t;
  return GW_OK;
}

void gw_table_free(gw_table *t)
{
  if (!t)
    return;
  for (size_t i = 0; t->cell && i < t->nrow * (size_t)t->ncol; i++)
    free(t->cell[i]);
  for (int c = 0; t->name && c < t->ncol; c++)
    free(t->name[c]);
  free(t->cell);
  free(t->line);
  free(t->num);
  free(t->name);
  free(t);
}

int gw_table_col(const gw_table *t, const char *name)
{
  for (int c = 0; c < t->ncol; c++)
    if (strcmp(t->name[c], name) == 0)
      return c;
  return -1;
}

double gw_table_num(const gw_table *t, size_t r, int c)
{
  return t->num[r * (size_t)t->ncol + (size_t)c];
}

const char *gw_table_str(const gw_table *t, size_t r, int c)
{
  return t->cell[r * (size_t)t->ncol + (size_t)c];
}

void gw_csv_header(FILE *fp, int ncol, const char *const *names)
{
  for (int c = 0; c < ncol; c++)
    gw_csv_str(fp, names[c], c == 0);
  fputc('\n', fp);
}

/* a cell's text after its separator, in one locked stdio call */
static void csv_cell(FILE *fp, char *cell, int len, int first)
{
  fwrite(cell + first, 1, (size_t)len + 1 - (size_t)first, fp);
}

void gw_csv_num(FILE *fp, double x, int first)
{
  char buf[GW_FORMAT_G_SIZE + 1] = ",";
  int len = isfinite(x) ? (int)strlen(gw_format_double(x, buf + 1, sizeof buf - 1)) : 0;
  csv_cell(fp, buf, len, first);
}

void gw_csv_num_digits(FILE *fp, double x, int digits, int first)
{
  /* one exact conversion per number (gw_format_g); the shortest exact form adds up to
   * two more and a strtod */
  if (digits <= 0 || digits >= GW_CSV_EXACT) {
    gw_csv_num(fp, x, first);
    return;
  }
  char buf[GW_FORMAT_G_SIZE + 1] = ",";
  csv_cell(fp, buf, isfinite(x) ? gw_format_g(x, digits, buf + 1) : 0, first);
}

void gw_csv_int(FILE *fp, long long x, int first)
{
  char buf[24], *o = buf + sizeof buf; /* digits from the end; sign and separator before */
  unsigned long long u = x < 0 ? 0ULL - (unsigned long long)x : (unsigned long long)x;
  do
    *--o = (char)('0' + u % 10);
  while (u /= 10);
  if (x < 0)
    *--o = '-';
  *--o = ',';
  csv_cell(fp, o, (int)(buf + sizeof buf - o) - 1, first);
}

void gw_csv_str(FILE *fp, const char *s, int first)
{
  if (!first)
    fputc(',', fp);
  if (!strpbrk(s, ",\"\n")) {
    fputs(s, fp);
    return;
  }
  fputc('"', fp);
  for (; *s; s++) {
    if (*s == '"')
      fputc('"', fp);
    fputc(*s, fp);
  }
  fputc('"', fp);
}
