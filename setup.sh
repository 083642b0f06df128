#!/usr/bin/env bash
# One-command setup of the UAV4PE workspace on Debian 12: apt packages, the Python venv, the catkin build.
#   ./setup.sh [runtime | experiments | development]     (default: development, i.e. everything)
# runtime: what the nodes need (a companion computer); experiments: also campaigns, analysis and search;
# development: also the test command's tools and the benchmarks. Each profile includes the smaller ones.
# Idempotent and non-interactive; run as root or as a user with sudo. A second run takes a few seconds.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
ROOT=$PWD
say() { printf 'setup: %s\n' "$*"; }
die() { printf 'setup: error: %s\n' "$*" >&2; exit 1; }
t0=$(date +%s)

PROFILES=(runtime experiments development)
profile=${1:-development}
[ $# -le 1 ] || die "too many arguments; usage: ./setup.sh [runtime | experiments | development]"
rank=-1
for i in "${!PROFILES[@]}"; do [ "${PROFILES[$i]}" = "$profile" ] && rank=$i; done
[ "$rank" -ge 0 ] || die "unknown profile '$profile' (runtime, experiments or development)"
say "profile: $profile"

# 1. Debian packages from apt-packages.txt (the only list), installed only when missing. A line "[profile]" starts
#    the packages of that profile (and of every larger one); the lines before the first header are runtime's.
[ -r apt-packages.txt ] || die "apt-packages.txt is missing"
pkgs=(); lines=()
n=0; section=0
while IFS= read -r line || [ -n "$line" ]; do
  n=$((n + 1))
  line=${line%%#*}; line=$(echo "$line" | xargs)
  [ -n "$line" ] || continue
  if [[ "$line" == \[*\] ]]; then
    name=${line:1:${#line}-2}; section=-1
    for i in "${!PROFILES[@]}"; do [ "${PROFILES[$i]}" = "$name" ] && section=$i; done
    [ "$section" -ge 0 ] || die "apt-packages.txt line $n: unknown profile '$name' (runtime, experiments, development)"
    continue
  fi
  case "$line" in
    *[!a-z0-9.+-]*) die "apt-packages.txt line $n: '$line' is not a Debian package name" ;;
  esac
  [ "$section" -le "$rank" ] || continue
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
  say "apt: all ${#pkgs[@]} packages of the profile already installed"
fi

# 2. The venv, made from Debian's Python so that Debian's rospy, tf2 and NumPy stay importable, and the profile's
#    fully pinned packages (requirements/<profile>.txt, compiled from requirements/<profile>.in).
lock=requirements/$profile.txt
[ -r "$lock" ] && [ -r requirements/debian.txt ] || die "$lock or requirements/debian.txt is missing"
if [ ! -x .venv/bin/python3 ] || ! .venv/bin/python3 -c 'import rospy' 2>/dev/null; then
  say "venv: creating .venv from /usr/bin/python3 (--system-site-packages)"
  rm -rf .venv
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
req_stamp=.venv/.uav4pe-requirements.sha
req_sum=$( (echo "$profile"; cat "$lock" requirements/debian.txt) | sha256sum | cut -d' ' -f1)
if [ "$(cat "$req_stamp" 2>/dev/null)" != "$req_sum" ]; then
  # A venv copy of a package Debian provides (requirements/debian.txt) shadows Debian's: remove it, so that pip
  # finds Debian's copy and leaves it (a NumPy 1.26 over Debian's 1.24 breaks the modules built against 1.24).
  shadowing=$(.venv/bin/python3 - requirements/debian.txt <<'EOF'
import importlib.metadata, re, site, sys
names = [re.split(r"[=<>~! ]", line, 1)[0] for line in open(sys.argv[1]) if line.strip() and line[0] != "#"]
venv_site = site.getsitepackages()[:1]
installed = {d.metadata["Name"].lower().replace("_", "-") for d in importlib.metadata.distributions(path=venv_site)}
print(" ".join(n for n in names if n.lower().replace("_", "-") in installed and n.lower() != "setuptools"))
EOF
)
  if [ -n "$shadowing" ]; then
    say "venv: removing the venv's own copies of Debian-provided $shadowing"
    .venv/bin/python3 -m pip uninstall -y -q $shadowing
  fi
  say "venv: installing $lock"
  .venv/bin/python3 -m pip install -q --disable-pip-version-check -r "$lock"
  .venv/bin/python3 - <<'EOF' || die "NumPy in the venv is not Debian's; see requirements/debian.txt"
import numpy, sys
ok = numpy.__file__.startswith("/usr/lib/python3/dist-packages/")
print("setup: NumPy %s from %s" % (numpy.__version__, numpy.__file__), file=sys.stderr if not ok else sys.stdout)
sys.exit(0 if ok else 1)
EOF
  echo "$req_sum" > "$req_stamp"
else
  say "venv: $lock already installed"
fi

# 3. The catkin build (the repository root is the workspace); the rostests only from the development profile.
testing=OFF; [ "$profile" = development ] && testing=ON
say "catkin: building the workspace (tests $testing)"
mkdir -p build devel/lib/python3/dist-packages
exec 9>build/.uav4pe-build.lock && flock 9       # two builds at once would corrupt build/
set +u; source .venv/bin/activate; set -u
catkin_make -DPYTHON_EXECUTABLE="$ROOT/.venv/bin/python3" -DCATKIN_ENABLE_TESTING=$testing > .catkin_make.log 2>&1 \
  || { tail -n 40 .catkin_make.log >&2; die "catkin_make failed (full log: .catkin_make.log)"; }
say "OK ($profile) in $(( $(date +%s) - t0 )) s. Enter the environment with: source env.sh (or prefix commands with ./uav4pe)"
