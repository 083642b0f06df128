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
  rostest "$pkg" "$(basename "$t")" || rc=1
done
echo "== pytest"
python -m pytest "$@" || rc=1
exit $rc
