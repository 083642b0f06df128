#!/usr/bin/env bash
# Regenerate the fully pinned profiles requirements/{runtime,experiments,development}.txt from their .in files with
# pip-compile, on Debian 12's Python (so markers are resolved as in the workspace's venv) and under debian.txt (the
# Debian-provided distributions at Debian's versions). pip-tools runs from its own venv in $TMPDIR, never the
# workspace's. Then run ./setup.sh and: python -m pytest -q tests/test_requirement_profiles.py
#   requirements/compile.sh [--upgrade]      (without --upgrade, versions already pinned are kept)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
tools=${TMPDIR:-/tmp}/uav4pe-pip-tools
if [ ! -x "$tools/bin/pip-compile" ]; then
  /usr/bin/python3 -m venv "$tools"
  "$tools/bin/pip" install -q --disable-pip-version-check pip-tools==7.7.0
fi
for profile in runtime experiments development; do
  echo "compile: $profile.in -> $profile.txt"
  "$tools/bin/pip-compile" -q "$@" --strip-extras --allow-unsafe --no-emit-index-url --no-emit-find-links \
    --output-file "$profile.txt" "$profile.in"
done
