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

int main(void)
{
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_commit_renames_into_place),
      cmocka_unit_test(test_abort_keeps_old_file),
      cmocka_unit_test(test_missing_folder_fails_with_path),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
