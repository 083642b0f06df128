#!/usr/bin/env bash
# The install-space check (.ci/run runs it after ./setup.sh and ./test.sh): the workspace works from its install
# space alone, as on a UAV's companion computer.
#   1. copy src/ to a temporary workspace and `catkin_make install` it there into a temporary prefix (its own build
#      and devel folders: the repository's devel build is untouched), in an environment with no workspace sourced;
#   2. delete that copy, then, in a fresh environment that sources only the venv and <prefix>/setup.bash, and where
#      the repository's src/, devel/ and build/ are hidden (a private mount namespace, when the machine allows one):
#      check that nothing of the repository's source is on ROS_PACKAGE_PATH, PYTHONPATH, CMAKE_PREFIX_PATH or PATH,
#      run the main job (uav4pe-sim with its defaults), uav4pe-config check conf7.1, every installed command's
#      --help, the shipped-data loaders, and a short ROS simulation mission (simulation.launch, 30 s, no vision) on
#      a private master, which must write its result.
# Any failing step stops the check with a message naming it and the end of its output. Exit 0 only if all pass.
#   tests/install_space_check.sh
# UAV4PE_KEEP_INSTALL_CHECK=1 keeps the temporary folder for inspection; UAV4PE_INSTALL_CHECK_SOURCE=DIR checks
# another source space (for example a `git archive` of a commit) instead of the repository's src/.
set -eo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
SELF="$ROOT/tests/$(basename "${BASH_SOURCE[0]}")"
PACKAGES=(uav4pe_msgs uav4pe_environments uav4pe_mission_planner uav4pe_vision uav4pe_hardware uav4pe_navigation
          uav4pe_experiments)
COMMANDS=(uav4pe-sim uav4pe-experiments uav4pe-config uav4pe-preflight uav4pe-px4-emulator uav4pe-planner-bench
          uav4pe-gazebo-world uav4pe-mission)
say() { printf 'install-check: %s\n' "$*"; }
die() { printf 'install-check: FAILED: %s\n' "$*" >&2; exit 1; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

# run_step TITLE COMMAND...: run it with its output in a log; on failure show the log's end and stop.
run_step() {
  local title=$1 t log rc=0; shift
  t=$(now); log="$WORK/logs/$(echo "$title" | tr -c 'a-zA-Z0-9\n' '_' | cut -c1-60).log"
  "$@" > "$log" 2>&1 || rc=$?
  if [ $rc -ne 0 ]; then
    if grep -q -E 'Traceback|Error|has died' "$log"; then
      echo "    first errors:" >&2
      grep -E -m 12 -A 3 'Traceback|Error|has died' "$log" | cut -c1-240 | sed 's/^/    | /' >&2
      echo "    end of output:" >&2
    fi
    tail -n 25 "$log" | cut -c1-240 | sed 's/^/    | /' >&2
    die "$title (exit $rc; full output: $log)"
  fi
  say "ok   $title ($(since "$t") s)"
  STEP_LOG=$log
}

clean_env() {   # a login-free environment: nothing of the caller's shell (no devel space, no PYTHONPATH)
  env -i HOME="$HOME" LANG=C.UTF-8 TMPDIR="${TMPDIR:-/tmp}" \
    PATH="$ROOT/.venv/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin" "$@"
}

# ------------------------------------------------------------------------------------------------ phase 2
# Runs inside the clean environment (and, when possible, a private mount namespace): everything from the install.
if [ "${1:-}" = "--from-install" ]; then
  WORK=$2; HIDE=$3
  INSTALL=$WORK/install
  if [ "$HIDE" = hide ]; then
    for d in src devel build; do
      [ -d "$ROOT/$d" ] && mount -t tmpfs -o ro,size=4k,mode=755 uav4pe-hidden "$ROOT/$d"
    done
    [ -z "$(ls -A "$ROOT/src")" ] || die "could not hide $ROOT/src"
  fi
  set +u; source "$INSTALL/setup.bash"
  export ROS_HOME=$WORK/ros_home ROS_IP=127.0.0.1 MAVLINK20=1
  unset ROS_MASTER_URI
  mkdir -p "$ROS_HOME" "$WORK/run"
  cd "$WORK/run"

  check_paths() {
    local var entry bad=0 ok=0
    for var in ROS_PACKAGE_PATH PYTHONPATH CMAKE_PREFIX_PATH PATH LD_LIBRARY_PATH; do
      IFS=: read -r -a entries <<< "${!var}"
      for entry in "${entries[@]}"; do
        case "$entry" in
          "$ROOT/.venv/"*) ;;                                   # the venv: Python and the pip packages only
          "$ROOT"|"$ROOT/"*|"$WORK/ws"*) echo "$var holds $entry (the source tree)"; bad=1 ;;
          "$INSTALL"*) ok=1 ;;
        esac
      done
      echo "$var=${!var}"
    done
    [ $ok -eq 1 ] || { echo "no variable points at the install space $INSTALL"; bad=1; }
    case ":$ROS_PACKAGE_PATH:" in *":$INSTALL/share:"*) ;; *) echo "ROS_PACKAGE_PATH lacks $INSTALL/share"; bad=1 ;; esac
    return $bad
  }
  run_step "environment: only the install space on the paths" check_paths

  sim_job() {
    uav4pe-sim --out "$WORK/run/sim" || return
    result=$WORK/run/sim/conf7.1_map-16A_seed0.result.json
    [ -s "$result" ] || { echo "uav4pe-sim wrote no $result"; return 1; }
    python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); print("result:", r["endReason"], "after", r["missionTime_s"], "s, explored", r["exploredArea"], "%")' "$result"
  }
  run_step "main job: uav4pe-sim (conf7.1, map-16A, seed 0)" sim_job
  sed -n '1p' "$STEP_LOG" | sed 's/^/    /'
  run_step "uav4pe-config check conf7.1" uav4pe-config check conf7.1
  sed 's/^/    /' "$STEP_LOG" | cut -c1-110

  commands_help() {
    local c
    for c in "${COMMANDS[@]}"; do
      path=$(command -v "$c") || { echo "$c is not on PATH"; return 1; }
      [ "$path" = "$INSTALL/bin/$c" ] || { echo "$c comes from $path, not $INSTALL/bin"; return 1; }
      "$c" --help > /dev/null || { echo "$c --help failed"; return 1; }
    done
  }
  run_step "the ${#COMMANDS[@]} commands are in <prefix>/bin and answer --help" commands_help

  loaders() {
    python3 - "$INSTALL" "${PACKAGES[@]}" <<'EOF' || return 1
import importlib, pathlib, sys
install, packages = pathlib.Path(sys.argv[1]), sys.argv[2:]
from uav4pe_environments import resources
for pkg in packages:
    share = resources.share_dir(pkg)
    assert share == install / "share" / pkg, "%s found at %s, not in the install space" % (pkg, share)
    if pkg != "uav4pe_msgs":
        module = importlib.import_module(pkg)
        assert install in pathlib.Path(module.__file__).parents, "%s imported from %s" % (pkg, module.__file__)
    assert resources.source_space(pkg) is None, "%s has a source space" % pkg
from uav4pe_environments.maps import available_maps, load_map
from uav4pe_environments.rviz_screenshot import default_config
from uav4pe_hardware.manifest import load_manifest, load_px4_params
from uav4pe_mission_planner.config import load_config, shipped_config_paths
from uav4pe_navigation.config import load_navigation_config
from uav4pe_experiments import paths
grid = load_map("map-16A")
print("load_map('map-16A'): %dx%d cells; maps %s" % (grid.cells.shape + (", ".join(available_maps()),)))
print("load_navigation_config():", type(load_navigation_config()).__name__, "and navigation_as_run:",
      type(load_navigation_config("navigation_as_run")).__name__)
manifest = load_manifest()
print("load_manifest():", manifest.name, "; load_px4_params():", len(load_px4_params()), "parameters")
print("load_config('conf7.1'):", load_config("conf7.1").policy, "; shipped configurations:", len(shipped_config_paths()))
assert len(shipped_config_paths()) == 23
print("rviz view:", default_config().relative_to(install))
csvs = paths.legacy_csvs()
assert len(csvs) == 3 and all(install in p.parents for p in csvs), csvs
assert len(list(paths.legacy_configurations_dir().glob("*.cfg"))) == 23
assert paths.workspace_root() is None
print("2022 reference data:", paths.legacy_data_dir().relative_to(install), "(3 CSVs, 23 configurations)")
EOF
    local pkg node
    for node in uav4pe_environments/emulator uav4pe_environments/camera uav4pe_hardware/mavlink_bridge \
                uav4pe_hardware/px4_emulator uav4pe_mission_planner/mission_planner uav4pe_navigation/navigation \
                uav4pe_vision/vision; do
      [ -x "$INSTALL/lib/$node" ] || { echo "node script $INSTALL/lib/$node is not installed"; return 1; }
    done
    for pkg in uav4pe_navigation/launch/simulation.launch uav4pe_navigation/launch/emulation.launch \
               uav4pe_navigation/launch/real.launch uav4pe_vision/launch/vision.launch uav4pe_vision/config/vision.yaml; do
      [ -f "$INSTALL/share/$pkg" ] || { echo "$INSTALL/share/$pkg is not installed"; return 1; }
    done
  }
  run_step "shipped data and nodes found in the install space (loaders, share folders, node scripts)" loaders
  sed 's/^/    /' "$STEP_LOG"

  ros_mission() {
    local port out=$WORK/run/ros
    port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
    export ROS_MASTER_URI=http://127.0.0.1:$port
    timeout --signal=INT --kill-after=20 150 roslaunch -p "$port" uav4pe_navigation simulation.launch \
      max_run_time:=30 vision:=false out:="$out" run_name:=install_check < /dev/null || echo "roslaunch exit $?"
    [ -s "$out/install_check.result.json" ] || { echo "the ROS mission wrote no $out/install_check.result.json"; return 1; }
    python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); print("result:", r["endReason"], "after", r["missionTime_s"], "s, explored", r["exploredArea"], "%")' "$out/install_check.result.json"
  }
  run_step "ROS simulation mission: roslaunch uav4pe_navigation simulation.launch max_run_time:=30 vision:=false" ros_mission
  tail -n 1 "$STEP_LOG" | sed 's/^/    /'
  exit 0
fi

# ------------------------------------------------------------------------------------------------ phase 1
T0=$(now)
[ -x "$ROOT/.venv/bin/python3" ] || die "no $ROOT/.venv: run ./setup.sh first"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/uav4pe-install-check.XXXXXX")
mkdir -p "$WORK/ws" "$WORK/logs"
cleanup() {
  local rc=$?
  if [ -n "${UAV4PE_KEEP_INSTALL_CHECK:-}" ] || [ $rc -ne 0 ]; then say "kept $WORK (logs in $WORK/logs)"
  else rm -rf "$WORK"; fi
}
trap cleanup EXIT
say "workspace copy, build and install space in $WORK"

SOURCE=${UAV4PE_INSTALL_CHECK_SOURCE:-$ROOT/src}
[ -f "$SOURCE/CMakeLists.txt" ] || die "$SOURCE is not a catkin source space (no CMakeLists.txt)"
copy_sources() {
  mkdir -p "$WORK/ws/src" && tar -C "$SOURCE" --exclude=__pycache__ --exclude='*.pyc' -cf - . | tar -C "$WORK/ws/src" -xf -
}
run_step "copy $SOURCE to a temporary workspace" copy_sources

build_install() {
  (cd "$WORK/ws" && clean_env catkin_make install -j2 -DCMAKE_INSTALL_PREFIX="$WORK/install" \
    -DPYTHON_EXECUTABLE="$ROOT/.venv/bin/python3" -DCATKIN_ENABLE_TESTING=OFF)
}
run_step "catkin_make install (separate build and devel folders)" build_install

source_gone() {
  rm -rf "$WORK/ws"
  local refs
  refs=$(grep -rlI -e "$WORK/ws" "$WORK/install" || true)
  [ -z "$refs" ] || { echo "installed files refer to the deleted build or source copy:"; echo "$refs"; return 1; }
}
run_step "delete the workspace copy; no installed file refers to it" source_gone

if clean_env unshare -m --propagation private true 2>/dev/null; then
  HIDE=hide
  say "the repository's src/, devel/ and build/ are hidden from the checks (private mount namespace)"
else
  HIDE=keep
  say "note: no private mount namespace here (needs root); the repository's src/ stays on disk, off every path"
fi
run_in_install() {
  if [ "$HIDE" = hide ]; then
    clean_env unshare -m --propagation private bash "$SELF" --from-install "$WORK" hide
  else
    clean_env bash "$SELF" --from-install "$WORK" keep
  fi
}
run_in_install || die "a check from the install space failed (see above)"
say "PASSED in $(since "$T0") s"
