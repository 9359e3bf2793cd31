#!/usr/bin/env bash
# ecosystem_test.sh SOURCE BUILD TMP CASE [ARGS...]: runs ecosystem_test.py CASE with the
# project's .venv python (scripts/install_deps.sh) and the build's Python types on PYTHONPATH.
src="$1" build="$2"
py="$src/.venv/bin/python"
[ -x "$py" ] || { echo "ecosystem_test: FAIL: $py missing; run scripts/install_deps.sh" >&2; exit 1; }
export PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}"
exec "$py" "$(dirname "${BASH_SOURCE[0]}")/ecosystem_test.py" "$@"
