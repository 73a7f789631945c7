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
      libboost-dev nlohmann-json3-dev python3 bc libjs-three
      coinor-libclp-dev python3-scipy python3-pandas  # python3-pandas: docs/python.md recipes (tests/python_recipes.test.sh)
      strace)  # strace: syscall delays of tests/faults.test.sh
for arg in "$@"; do
  case "$arg" in
    --browser) pkgs+=(chromium) ;;
    --cluster) pkgs+=(slurmctld slurmd slurm-client munge) ;;
    *) echo "install-deps.sh: unknown option '$arg' (expected --browser or --cluster)" >&2; exit 2 ;;
  esac
done

missing_pkgs() {
  missing=()
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
}
missing_pkgs
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
# Tests may call this script concurrently (ctest -j: the browser check installs
# chromium while the cluster test installs SLURM): one install at a time, then
# look again at what is still missing; apt itself also waits for dpkg's lock.
exec 9>"${TMPDIR:-/tmp}/hexclimb-install-deps.lock"
flock 9
missing_pkgs
[ ${#missing[@]} -eq 0 ] && exit 0
APT=(-o DPkg::Lock::Timeout=900)
$SUDO apt-get "${APT[@]}" update -qq
$SUDO apt-get "${APT[@]}" install -y -qq --no-install-recommends "${missing[@]}"
