#!/usr/bin/env python3
"""Every mutation of tests/mutate/mutations.txt still applies: its file exists and its text
occurs exactly once there.  Code that moves or is reformatted would otherwise leave `make
mutate` with mutants that no longer apply; this check runs in `make test` and names them."""
import os
import sys

root, listing = sys.argv[1], sys.argv[2]
bad = 0
for lineno, line in enumerate(open(listing, encoding="utf-8"), 1):
    line = line.rstrip("\n")
    if not line.strip() or line.lstrip().startswith("#"):
        continue
    parts = [p.strip() for p in line.split("@@")]
    where = "%s:%d" % (os.path.relpath(listing, root), lineno)
    if len(parts) != 4:
        print("%s: want 'file @@ find @@ replace @@ description'" % where)
        bad += 1
        continue
    path, find, repl, _ = parts
    full = os.path.join(root, path)
    if not os.path.isfile(full):
        print("%s: no file %s" % (where, path))
        bad += 1
        continue
    count = open(full, encoding="utf-8").read().count(find)
    if count != 1 or find == repl:
        print("%s: '%s' occurs %d times in %s, want once" % (where, find, count, path))
        bad += 1
print("mutations: %s" % ("all apply" if not bad else "%d do not apply" % bad))
sys.exit(1 if bad else 0)
