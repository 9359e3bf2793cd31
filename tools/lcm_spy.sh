#!/usr/bin/env bash
# Starts lcm-spy with the project's types jar so that it decodes every uvms message.
# Debian's /usr/bin/lcm-spy passes -Xincgc, which Java 17 refuses; this launches
# lcm.spy.Spy with java directly.
#
# Usage: tools/lcm_spy.sh [--lcm-url URL] [--build-dir DIR] [--check]
#   --check   only find java, lcm.jar and uvms_types.jar, print them, exit 0 (or 1 naming
#             what is missing)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build_dir="${here}/../build"
url="${UVMS_LCM_URL:-udpm://239.255.76.67:7667?ttl=0}"
check=0
while [ $# -gt 0 ]; do
  case "$1" in
    --lcm-url) url="$2"; shift 2 ;;
    --lcm-url=*) url="${1#*=}"; shift ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --check) check=1; shift ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "lcm_spy.sh: error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

lcm_jar=/usr/share/java/lcm.jar
types_jar="${build_dir}/lcmtypes/uvms_types.jar"
java_bin="$(command -v java || true)"
missing=0
[ -n "$java_bin" ] || { echo "lcm_spy.sh: error: java not found; run scripts/install_deps.sh" >&2; missing=1; }
[ -f "$lcm_jar" ] || { echo "lcm_spy.sh: error: $lcm_jar not found (package liblcm-java); run scripts/install_deps.sh" >&2; missing=1; }
[ -f "$types_jar" ] || { echo "lcm_spy.sh: error: $types_jar not found; build first (./run_tests.sh or cmake --build build)" >&2; missing=1; }
[ $missing -eq 0 ] || exit 1

if [ $check -eq 1 ]; then
  # The jar must hold a class for every .lcm type.
  for f in "${here}/../lcmtypes/"*.lcm; do
    t="$(basename "$f" .lcm)"
    if ! jar tf "$types_jar" 2>/dev/null | grep -qx "uvms/${t}.class"; then
      echo "lcm_spy.sh: error: $types_jar has no class uvms/${t}.class; rebuild" >&2; exit 1
    fi
  done
  echo "java:      $java_bin"
  echo "lcm.jar:   $lcm_jar"
  echo "types jar: $(cd "$(dirname "$types_jar")" && pwd)/$(basename "$types_jar")"
  exit 0
fi
exec "$java_bin" -cp "${lcm_jar}:${types_jar}" lcm.spy.Spy --lcm-url="$url"
