#!/bin/sh
# Install the Debian packages granwave needs; does nothing when all are present.
# Only runs apt-get update when something is missing.  Non-interactive.
set -eu

here=$(dirname "$0")
pkgs=$(grep -v '^#' "$here/debian-packages.txt" | tr '\n' ' ')

missing=""
for p in $pkgs; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done

if [ -z "$missing" ]; then
  echo "deps: all $(echo $pkgs | wc -w) Debian packages present"
  exit 0
fi

echo "deps: installing:$missing"
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "deps: need root (or sudo) to install:$missing" >&2; exit 1; }
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
# Another apt-get or unattended-upgrades may hold the dpkg and lists locks: wait for them
# (DPkg::Lock::Timeout covers the dpkg lock; the lists lock of "update" is retried).
wait=${GW_APT_LOCK_WAIT:-600}
tries=$((wait / 10 + 1))
n=1
until $sudo apt-get -o DPkg::Lock::Timeout="$wait" update -qq; do
  if [ "$n" -ge "$tries" ]; then
    echo "deps: apt-get update failed (the package lists stayed locked or unreachable for ${wait} s)" >&2
    exit 1
  fi
  echo "deps: apt-get update failed, retrying in 10 s (another package manager running?)" >&2
  n=$((n + 1))
  sleep 10
done
# shellcheck disable=SC2086
$sudo apt-get -o DPkg::Lock::Timeout="$wait" install -y -qq --no-install-recommends $missing
