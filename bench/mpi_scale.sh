#!/bin/sh
# bench/mpi_scale.sh GRANWAVE [SHAKES] [R] [REPEATS] -- an ensemble on the threads of one
# process against the same ensemble over P = 1 and 2 MPI ranks (docs/MPI.md), and the
# overhead per task and per job: R realizations of SHAKES shakes at A = 0.5 of a 1300-sphere
# bed, then 64 empty tasks (0 shakes).  Prints wall and CPU seconds, the median of REPEATS
# runs each, interleaved so that the machine's load falls on every configuration alike.
set -eu
G=$1
S=${2:-10}
R=${3:-4}
N=${4:-3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
[ "$(id -u)" = 0 ] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
CORES=$(nproc)

"$G" sim deposit --n 1300 --box 10x10 --seed 1 -o "$T/bed.xyz" -q

# one KIND ARGS...: run, append "wall cpu" to $T/KIND
one() {
  kind=$1; shift
  /usr/bin/time -f '%e %U %S' -o "$T/t" "$@" >/dev/null 2>&1
  awk '{ printf "%s %.2f\n", $1, $2 + $3 }' "$T/t" >>"$T/$kind"
}
median() { sort -n -k"$2" "$T/$1" | awk -v k="$2" '{ v[NR] = $k } END { print v[int((NR + 1) / 2)] }'; }

run() { # SHAKES R: the three configurations, REPEATS times, interleaved
  A="--in $T/bed.xyz --amplitude 0.5 --shakes $1 --every 5 --seed 3 --realizations $2 -q"
  for i in $(seq 1 "$N"); do
    one "threads$1" "$G" sim shake $A --threads "$CORES" -o "$T/a.xyz"
    one "p1_$1" mpirun --oversubscribe -n 1 "$G" sim shake $A -o "$T/b.xyz"
    one "p2_$1" mpirun --oversubscribe -n 2 "$G" sim shake $A -o "$T/c.xyz"
    cmp -s "$T/a.xyz" "$T/b.xyz" && cmp -s "$T/a.xyz" "$T/c.xyz" || { echo "outputs differ" >&2; exit 1; }
  done
}

echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $CORES cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
run "$S" "$R"
run 0 64
echo "| configuration | ensemble: wall s | CPU s | 64 empty tasks: wall s | CPU s |"
echo "|---|---|---|---|---|"
for k in threads p1_ p2_; do
  case $k in
    threads) name="1 process, $CORES threads" ;;
    p1_) name="mpirun -n 1 ($CORES threads)" ;;
    p2_) name="mpirun -n 2 (1 thread each)" ;;
  esac
  a=$k$S
  b=${k}0
  [ $k = threads ] && a=threads$S && b=threads0
  echo "| $name | $(median "$a" 1) | $(median "$a" 2) | $(median "$b" 1) | $(median "$b" 2) |"
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
