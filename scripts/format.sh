#!/bin/sh
# scripts/format.sh [--check] -- clang-format every C and C++ file the repository tracks, by
# the rules of .clang-format; with --check, change nothing and fail naming the files that
# differ (CI runs this through `make format-check`).
set -eu
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format: clang-format is needed (make deps)" >&2; exit 2; }
files=$(git ls-files '*.c' '*.h' '*.cpp' | grep -v '^tests/fuzz/\(corpus\|crashes\)/')
if [ "${1:-}" = "--check" ]; then
  bad=0
  for f in $files; do
    if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
      echo "format: $f differs from .clang-format (run make format)" >&2
      bad=$((bad + 1))
    fi
  done
  [ "$bad" -eq 0 ] || { echo "format: $bad files to reformat" >&2; exit 1; }
  echo "format: $(echo "$files" | wc -l) files as .clang-format wants"
else
  echo "$files" | xargs clang-format -i
fi
