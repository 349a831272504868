#!/usr/bin/env bash
# The viewer end to end: a short run, `weaver view`, then the JS reader on the C++ writer's file
# and the page in headless chromium (web/test/browser.test.mjs). Exit 77 (ctest: skipped) with a
# message when chromium, node or the npm packages are missing.
# Usage: browser_test.sh WEAVER SOURCE_DIR
set -uo pipefail
weaver=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
skip() { echo "SKIPPED: $* (scripts/setup installs it)"; exit 77; }
command -v node > /dev/null || skip "node not found"
[ -x "${WEAVER_CHROMIUM:-/usr/bin/chromium}" ] || skip "chromium not found: browser tests not run"
[ -d "$src/web/node_modules/playwright-core" ] || skip "web/node_modules missing (npm ci in web/)"

# A 6 s recording of a walk: the odometry's 8 s stand cut to the 1 s startup.
"$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode exteroceptive --seed 2 \
  --max-time 6 --set vio.stand_time=1 --out "$tmp/run" --no-progress 2> "$tmp/run.log" || { cat "$tmp/run.log"; exit 1; }
"$weaver" view "$tmp/run" --out "$tmp/viewer.html" || exit 1
cd "$src/web" || exit 1
WEAVER_RECORDING="$tmp/run/recording.json" node --test test/recording.test.mjs || exit 1
WEAVER_VIEWER_HTML="$tmp/viewer.html" node --test test/browser.test.mjs
rc=$?
[ $rc -eq 0 ] || exit $rc
# Live: the page served by `weaver run --view` while the run simulates.
WEAVER_BIN="$weaver" WEAVER_SCENARIO="$src/tests/data/short_flat.yaml" node --test test/live.test.mjs
