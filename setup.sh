#!/usr/bin/env bash
# One-command setup of the UAV4PE workspace on Debian 12: apt packages, the Python venv, the catkin build.
# Idempotent and non-interactive; run as root or as a user with sudo. A second run takes a few seconds.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
ROOT=$PWD
say() { printf 'setup: %s\n' "$*"; }
die() { printf 'setup: error: %s\n' "$*" >&2; exit 1; }
t0=$(date +%s)

# 1. Debian packages from apt-packages.txt (the only list), installed only when missing.
[ -r apt-packages.txt ] || die "apt-packages.txt is missing"
pkgs=(); lines=()
n=0
while IFS= read -r line || [ -n "$line" ]; do
  n=$((n + 1))
  line=${line%%#*}; line=$(echo "$line" | xargs)
  [ -n "$line" ] || continue
  case "$line" in
    *[!a-z0-9.+-]*) die "apt-packages.txt line $n: '$line' is not a Debian package name" ;;
  esac
  pkgs+=("$line"); lines+=("$n")
done < apt-packages.txt
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || die "not root and no sudo: cannot install ${missing[*]}"
    SUDO=sudo
  fi
  say "apt: ${#missing[@]} of ${#pkgs[@]} packages missing, updating the package index"
  $SUDO apt-get update -q >/dev/null
  for i in "${!pkgs[@]}"; do
    p=${pkgs[$i]}
    if [[ " ${missing[*]} " == *" $p "* ]] && [ -z "$(apt-cache policy "$p" 2>/dev/null | awk '/Candidate:/ && $2 != "(none)" {print $2}')" ]; then
      die "apt-packages.txt line ${lines[$i]}: unknown Debian package '$p' (no installation candidate)"
    fi
  done
  say "apt: installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  say "apt: all ${#pkgs[@]} packages already installed"
fi

# 2. The venv, made from Debian's Python so that Debian's rospy, cv2 and tf2 stay importable.
if [ ! -x .venv/bin/python3 ] || ! .venv/bin/python3 -c 'import rospy' 2>/dev/null; then
  say "venv: creating .venv from /usr/bin/python3 (--system-site-packages)"
  rm -rf .venv
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
req_stamp=.venv/.uav4pe-requirements.sha
req_sum=$(cat requirements.txt requirements-dev.txt constraints.txt | sha256sum | cut -d' ' -f1)
if [ "$(cat "$req_stamp" 2>/dev/null)" != "$req_sum" ]; then
  say "venv: installing requirements.txt and requirements-dev.txt (constraints: constraints.txt)"
  .venv/bin/python3 -m pip install -q --disable-pip-version-check -c constraints.txt -r requirements.txt \
    -r requirements-dev.txt
  .venv/bin/python3 -c 'import numpy, sys; sys.exit(0 if int(numpy.__version__.split(".")[0]) < 2 else "NumPy 2 entered the venv; check constraints.txt")'
  echo "$req_sum" > "$req_stamp"
else
  say "venv: requirements already installed"
fi

# 3. The catkin build (the repository root is the workspace).
say "catkin: building the workspace"
mkdir -p build devel/lib/python3/dist-packages
exec 9>build/.uav4pe-build.lock && flock 9       # two builds at once would corrupt build/
set +u; source .venv/bin/activate; set -u
catkin_make -DPYTHON_EXECUTABLE="$ROOT/.venv/bin/python3" -DCATKIN_ENABLE_TESTING=ON > .catkin_make.log 2>&1 \
  || { tail -n 40 .catkin_make.log >&2; die "catkin_make failed (full log: .catkin_make.log)"; }
say "OK in $(( $(date +%s) - t0 )) s. Enter the environment with: source env.sh (or prefix commands with ./uav4pe)"
