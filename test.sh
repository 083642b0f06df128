#!/usr/bin/env bash
# The UAV4PE test command: catkin_lint (strict), every rostest launch test, then the pytest suites.
# Extra arguments go to pytest (for example: ./test.sh -x -k maps). Exits non-zero on any failure.
set -eo pipefail            # no -u: catkin's setup.bash reads unset variables
cd "$(dirname "${BASH_SOURCE[0]}")"
source ./env.sh
unset ROS_MASTER_URI        # rostest and the pytest fixtures each start their own master on a free port
rc=0
echo "== catkin_lint --strict"
catkin_lint -W2 --strict -q src || rc=1
mapfile -t rostests < <(find src -path '*/test/*.test' | sort)
for t in "${rostests[@]}"; do
  pkg=$(basename "$(dirname "$(dirname "$t")")")
  echo "== rostest $pkg $(basename "$t")"
  rostest "$pkg" "$(basename "$t")" || rc=1   # (emulation picks free MAVLink ports itself)
done
echo "== pytest"
# Two workers (pytest-xdist): every integration test has its own ROS master on a free port, so they run side by
# side; UAV4PE_TEST_WORKERS=0 runs them in this process, one after another.
python -m pytest -n "${UAV4PE_TEST_WORKERS:-2}" "$@" || rc=1
exit $rc
