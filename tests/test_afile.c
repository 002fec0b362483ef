/* tests/test_afile.c -- atomic output: all or nothing under the final name. */
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gw_test.h"

static int count_entries(const char *dir)
{
  DIR *d = opendir(dir);
  int n = 0;
  for (struct dirent *e; (e = readdir(d));) {
    n += e->d_name[0] != '.' || (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."));
  }
  closedir(d);
  return n;
}

static void test_commit_renames_into_place(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200];
  snprintf(path, sizeof path, "%s/out.csv", dir);
  gw_afile af;
  assert_int_equal(gw_afile_open(path, &af), GW_OK);
  fputs("a,b\n1,2\n", af.fp);
  struct stat st;
  assert_int_not_equal(stat(path, &st), 0); /* not there until commit */
  assert_int_equal(gw_afile_commit(&af), GW_OK);
  size_t len;
  char *text = gw_test_slurp(path, &len);
  assert_string_equal(text, "a,b\n1,2\n");
  free(text);
  assert_int_equal(count_entries(dir), 1); /* no temporary left behind */
  assert_int_equal(stat(path, &st), 0);
  mode_t mask = umask(0);
  umask(mask);
  assert_int_equal(st.st_mode & 0777, 0666 & ~mask);
  remove(path);
  rmdir(dir);
  free(dir);
}

static void test_abort_keeps_old_file(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200];
  snprintf(path, sizeof path, "%s/out.xyz", dir);
  gw_test_write(path, "old\n", 4);
  gw_afile af;
  assert_int_equal(gw_afile_open(path, &af), GW_OK);
  fputs("half a frame", af.fp);
  gw_afile_abort(&af);
  size_t len;
  char *text = gw_test_slurp(path, &len);
  assert_string_equal(text, "old\n");
  free(text);
  assert_int_equal(count_entries(dir), 1);
  remove(path);
  rmdir(dir);
  free(dir);
}

static void test_missing_folder_fails_with_path(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200];
  snprintf(path, sizeof path, "%s/no/such/out.xyz", dir);
  gw_afile af;
  assert_int_equal(gw_afile_open(path, &af), GW_ERR_IO);
  assert_non_null(strstr(gw_error_message(), path));
  rmdir(dir);
  free(dir);
}

/* the text of path, or NULL when it does not exist */
static char *text_of(const char *path)
{
  size_t len;
  return access(path, F_OK) == 0 ? gw_test_slurp(path, &len) : NULL;
}

/* Part mode: OUT.part while writing, OUT after commit, nothing else left. */
static void test_part_fresh_commits(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200], part[4300];
  snprintf(path, sizeof path, "%s/run.xyz", dir);
  snprintf(part, sizeof part, "%s.part", path);
  gw_test_write(part, "stale from an old run\n", 22); /* a fresh part starts empty */
  gw_afile af;
  assert_int_equal(gw_afile_open_part(path, -1, 1, &af), GW_OK);
  fputs("frame 0\n", af.fp);
  fflush(af.fp);
  char *t = text_of(part);
  assert_string_equal(t, "frame 0\n");
  free(t);
  assert_null(text_of(path));
  assert_int_equal(gw_afile_commit(&af), GW_OK);
  t = text_of(path);
  assert_string_equal(t, "frame 0\n");
  free(t);
  assert_int_equal(count_entries(dir), 1);
  remove(path);
  rmdir(dir);
  free(dir);
}

/* Resuming cuts the part back to the checkpointed length and appends from there. */
static void test_part_resume_cuts_back(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200], part[4300];
  snprintf(path, sizeof path, "%s/run.csv", dir);
  snprintf(part, sizeof part, "%s.part", path);
  gw_test_write(part, "row1\nrow2\nhalf a ro", 19);
  gw_afile af;
  assert_int_equal(gw_afile_open_part(path, 10, 1, &af), GW_OK);
  fputs("row3\n", af.fp);
  assert_int_equal(gw_afile_finish(&af, 1), GW_OK);
  char *t = text_of(path);
  assert_string_equal(t, "row1\nrow2\nrow3\n");
  free(t);
  assert_null(text_of(part));
  remove(path);
  rmdir(dir);
  free(dir);
}

/* A failed run keeps its part when checkpointed (keep), removes it otherwise; gw_afile_keep
 * closes a part without renaming it; resuming a part that is not there is an argument error
 * that creates nothing. */
static void test_part_keep_and_abort(void **state)
{
  (void)state;
  char *dir = gw_test_tmpdir(), path[4200], part[4300];
  snprintf(path, sizeof path, "%s/run.xyz", dir);
  snprintf(part, sizeof part, "%s.part", path);
  gw_afile af;
  assert_int_equal(gw_afile_open_part(path, -1, 1, &af), GW_OK);
  fputs("kept\n", af.fp);
  assert_int_equal(gw_afile_finish(&af, 0), GW_OK);
  char *t = text_of(part);
  assert_string_equal(t, "kept\n");
  free(t);
  assert_null(text_of(path));

  assert_int_equal(gw_afile_open_part(path, 5, 1, &af), GW_OK);
  fputs("more\n", af.fp);
  assert_int_equal(gw_afile_keep(&af), GW_OK);
  assert_null(af.fp);
  t = text_of(part);
  assert_string_equal(t, "kept\nmore\n");
  free(t);

  assert_int_equal(gw_afile_open_part(path, -1, 0, &af), GW_OK);
  fputs("gone\n", af.fp);
  gw_afile_abort(&af);
  assert_null(text_of(part));
  assert_int_equal(count_entries(dir), 0);

  assert_int_equal(gw_afile_open_part(path, 3, 1, &af), GW_ERR_ARG);
  assert_non_null(strstr(gw_error_message(), part));
  assert_int_equal(count_entries(dir), 0);
  assert_int_equal(gw_afile_finish(&af, 1), GW_OK); /* a file never opened: nothing to do */
  assert_int_equal(count_entries(dir), 0);
  rmdir(dir);
  free(dir);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_part_fresh_commits),
      cmocka_unit_test(test_part_resume_cuts_back),
      cmocka_unit_test(test_part_keep_and_abort),
      cmocka_unit_test(test_commit_renames_into_place),
      cmocka_unit_test(test_abort_keeps_old_file),
      cmocka_unit_test(test_missing_folder_fails_with_path),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
