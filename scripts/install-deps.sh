#!/usr/bin/env bash
# Installs every Debian package hexclimb needs to build, test and run.
# Idempotent: packages already present are not reinstalled.
#   scripts/install-deps.sh            build + test packages
#   scripts/install-deps.sh --browser  also Chromium (report rendering check)
#   scripts/install-deps.sh --cluster  also SLURM + munge (cluster test)
set -euo pipefail

pkgs=(build-essential cmake pkg-config git
      libbullet-dev libeigen3-dev libsqlite3-dev sqlite3
      libtomlplusplus-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
      libboost-dev nlohmann-json3-dev python3 bc)
for arg in "$@"; do
  case "$arg" in
    --browser) pkgs+=(chromium) ;;
    --cluster) pkgs+=(slurmctld slurmd slurm-client munge) ;;
    *) echo "install-deps.sh: unknown option '$arg' (expected --browser or --cluster)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
