# tests/lib/harness.sh -- the checks the shell tests share; source it after setting T, the
# test's temporary folder.  Each check counts a pass or prints one FAIL line.
pass=0
fail=0

ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect STATUS CMD...: run CMD, check its exit status; its output goes to $T/stdout, $T/stderr
expect() {
  want=$1
  shift
  "$@" >"$T/stdout" 2>"$T/stderr"
  got=$?
  if [ "$got" -eq "$want" ]; then ok; else bad "exit $got, wanted $want: $*"; cat "$T/stderr"; fi
}

# contains FILE TEXT: FILE (text or binary) holds a line matching TEXT
contains() {
  if grep -a -q -- "$2" "$1"; then ok; else bad "$1 lacks '$2'"; sed 's/^/    /' "$1" | head -5; fi
}

# only_files "A B ": the folder $T/out holds exactly these entries
only_files() {
  have=$(ls -A "$T/out" | tr '\n' ' ')
  if [ "$have" = "$1" ]; then ok; else bad "out/ holds '$have', wanted '$1'"; fi
}

# finish NAME: print the tally in the "N passed, N failed" form and set the exit status
finish() {
  echo "$1: $pass passed, $fail failed"
  [ "$fail" -eq 0 ]
}
