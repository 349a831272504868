#!/usr/bin/env bash
# End-to-end checks of the viewer-related commands (issue 15): weaver view, mjcf, scenarios,
# --version, run --video. Usage: viewer_cli_test.sh CASE WEAVER SOURCE_DIR
# Exit 77 (ctest: skipped) when a tool the case needs is missing.
set -uo pipefail
case_name=$1
weaver=$2
src=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*"; exit 1; }
skip() { echo "SKIPPED: $*"; exit 77; }
expect_exit() {
  local want=$1; shift
  "$@" > "$tmp/out" 2> "$tmp/err"
  local got=$?
  [ "$got" -eq "$want" ] || { cat "$tmp/err"; fail "exit code $got, expected $want: $*"; }
}
expect_err() { grep -qF -- "$1" "$tmp/err" || { cat "$tmp/err"; fail "stderr lacks: $1"; }; }
expect_out() { grep -qF -- "$1" "$tmp/out" || { cat "$tmp/out"; fail "stdout lacks: $1"; }; }
short_run() {
  expect_exit 0 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive \
    --seed 1 --max-time 3 --out "$tmp/run" --no-progress "$@"
}

case "$case_name" in
  version)
    expect_exit 0 "$weaver" --version
    expect_out "weaver 0.1.0"
    expect_out "build)"
    expect_out "MuJoCo 2.2"
    expect_out "OpenCV 4."
    ;;
  scenarios)
    expect_exit 0 "$weaver" scenarios
    [ "$(wc -l < "$tmp/out")" -eq 3 ] || fail "expected one line per built-in course"
    expect_out "testbed     8.60 m x 0.91 m, 7 segments: A:flat B:slope C:blocks"
    expect_out "grass "
    expect_out "slopes     15.90 m x 0.91 m, 18 segments: start:flat across10:slope"
    ;;
  view_writes_page)
    short_run
    [ -s "$tmp/run/recording.json" ] || fail "weaver run wrote no recording.json"
    expect_exit 0 "$weaver" view "$tmp/run"
    [ -s "$tmp/run/viewer.html" ] || fail "no viewer.html"
    grep -q '<script id="recording" type="application/json">{"camera"' "$tmp/run/viewer.html" ||
      fail "page does not embed the recording"
    grep -q 'WEAVER_RECORDING' "$tmp/run/viewer.html" && fail "placeholder left in the page"
    grep -qE 'https?://[a-z]' "$tmp/run/viewer.html" && grep -oE "(src|href)=\"https?://[^\"]*" "$tmp/run/viewer.html" && fail "page loads something from the network"
    expect_exit 0 "$weaver" view "$tmp/run" --out "$tmp/other.html"
    cmp -s "$tmp/run/viewer.html" "$tmp/other.html" || fail "--out wrote another page"
    ;;
  view_bad_input)
    expect_exit 2 "$weaver" view "$tmp/none"
    expect_err "$tmp/none/recording.json"
    expect_err "file not found"
    mkdir -p "$tmp/bad"
    echo '{"format": "weaver-recording", "version": 7}' > "$tmp/bad/recording.json"
    expect_exit 2 "$weaver" view "$tmp/bad"
    expect_err "$tmp/bad/recording.json"
    expect_err "'version' value 7"
    ;;
  mjcf_opens_in_mujoco)
    expect_exit 0 "$weaver" mjcf --scenario testbed --out "$tmp/m"
    [ -s "$tmp/m/weaver_testbed.xml" ] && [ -s "$tmp/m/terrain_hfield.bin" ] || fail "files missing"
    command -v mujoco-compile > /dev/null || skip "mujoco-compile (libmujoco-samples) not found"
    (cd "$tmp" && mujoco-compile "$tmp/m/weaver_testbed.xml" "$tmp/m/info.txt") > "$tmp/out" 2>&1 ||
      { cat "$tmp/out"; fail "MuJoCo rejects the written model"; }
    grep -q "nhfield *1" "$tmp/m/info.txt" || fail "compiled model has no hfield"
    ;;
  mjcf_bad_scenario)
    expect_exit 2 "$weaver" mjcf --scenario "$src/tests/data/bad_scenario.yaml" --out "$tmp/m"
    expect_err "bad_scenario.yaml"
    ;;
  run_video)
    command -v ffmpeg > /dev/null || skip "ffmpeg not found"
    command -v ffprobe > /dev/null || skip "ffprobe not found"
    "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive --seed 1 \
      --max-time 2 --out "$tmp/run" --no-progress --video "$tmp/v.mp4" > "$tmp/out" 2> "$tmp/err"
    rc=$?
    if [ $rc -ne 0 ] && grep -q "no headless OpenGL" "$tmp/err"; then skip "no headless GL"; fi
    [ $rc -eq 0 ] || { cat "$tmp/err"; fail "exit code $rc"; }
    frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width,height -of csv=p=0 "$tmp/v.mp4")
    IFS=, read -r w h n <<< "$frames"
    [ "$w" = 640 ] && [ "$h" = 360 ] || fail "video is ${w}x${h}"
    # 2 s of run at 30 frames per second.
    [ "$n" -ge 55 ] && [ "$n" -le 62 ] || fail "video has $n frames"
    ;;
  live_port_taken)
    # Another program holds the port: a clear message and exit 1, before anything runs.
    port=$((30000 + $$ % 20000))
    python3 -m http.server "$port" --bind 127.0.0.1 > /dev/null 2>&1 &
    holder=$!
    for _ in $(seq 50); do (echo > "/dev/tcp/127.0.0.1/$port") 2> /dev/null && break; sleep 0.1; done
    expect_exit 1 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive \
      --max-time 1 --out "$tmp/run" --no-progress --view "$port" --view-linger 0
    kill "$holder"
    expect_err "cannot listen on 127.0.0.1:$port"
    [ -e "$tmp/run/summary.json" ] && fail "the run started although the port was taken"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
