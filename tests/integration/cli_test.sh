#!/usr/bin/env bash
# End-to-end checks of the weaver CLI. Usage: cli_test.sh CASE WEAVER SOURCE_DIR
set -uo pipefail
case_name=$1
weaver=$2
src=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*"; exit 1; }
# expect_exit CODE CMD...: runs CMD, stderr to $tmp/err, checks the exit code.
expect_exit() {
  local want=$1; shift
  "$@" > "$tmp/out" 2> "$tmp/err"
  local got=$?
  [ "$got" -eq "$want" ] || { cat "$tmp/err"; fail "exit code $got, expected $want: $*"; }
}
expect_err() { grep -qF -- "$1" "$tmp/err" || { cat "$tmp/err"; fail "stderr lacks: $1"; }; }

# A config file with one line replaced (sed expression).
bad_config() { "$weaver" config > "$tmp/good.yaml" && sed "$1" "$tmp/good.yaml" > "$tmp/bad.yaml"; }

case "$case_name" in
  config_roundtrip)
    expect_exit 0 "$weaver" config
    cp "$tmp/out" "$tmp/a.yaml"
    expect_exit 0 "$weaver" config --config "$tmp/a.yaml"
    cmp -s "$tmp/out" "$tmp/a.yaml" || fail "printed config does not load back to itself"
    ;;
  shipped_config_is_current)
    expect_exit 0 "$weaver" config
    diff -u "$src/config/weaver.yaml" "$tmp/out" > "$tmp/diff" ||
      { head -40 "$tmp/diff"; fail "config/weaver.yaml differs from the defaults: regenerate with scripts/regenerate-config"; }
    ;;
  bad_config_unknown_key)
    bad_config 's/^  omega0: /  omega_0: /'
    expect_exit 2 "$weaver" config --config "$tmp/bad.yaml"
    expect_err "$tmp/bad.yaml: impedance.omega_0: unknown key (value '5.592')"
    expect_err "impedance.omega0: missing key"
    ;;
  bad_config_missing_key)
    bad_config '/^  sigma_r: /d'
    expect_exit 2 "$weaver" config --config "$tmp/bad.yaml"
    expect_err "adaptation.sigma_r: missing key"
    ;;
  bad_config_wrong_type)
    bad_config 's/^  k_p1: .*/  k_p1: high/'
    expect_exit 2 "$weaver" config --config "$tmp/bad.yaml"
    expect_err "inclination.k_p1: expected a number [-], got 'high'"
    ;;
  bad_config_out_of_range)
    bad_config 's/^  sigma_r: .*/  sigma_r: -3/'
    expect_exit 2 "$weaver" run --scenario testbed --mode combined --config "$tmp/bad.yaml" --out "$tmp/r"
    expect_err "adaptation.sigma_r: value -3.0 is out of range"
    ;;
  bad_mode)
    expect_exit 2 "$weaver" run --scenario testbed --mode turbo --out "$tmp/r"
    expect_err "--mode: value 'turbo' is not one of"
    expect_exit 2 "$weaver" experiment --scenario testbed --modes combined,turbo --out "$tmp/e"
    expect_err "--modes: value 'turbo'"
    ;;
  malformed_scenario)
    expect_exit 2 "$weaver" run --scenario "$src/tests/data/bad_scenario.yaml" --mode non-adaptive --out "$tmp/r"
    expect_err "bad_scenario.yaml"
    expect_err "segments[1].max_height"
    expect_err "0.9"
    expect_exit 2 "$weaver" run --scenario /nonexistent/course.yaml --mode non-adaptive --out "$tmp/r"
    ;;
  run_short_course)
    expect_exit 0 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode combined --seed 4 --out "$tmp/r" --no-progress
    for f in summary.json timeseries.csv config.yaml; do [ -s "$tmp/r/$f" ] || fail "missing $f"; done
    python3 - "$tmp/r/summary.json" <<'PY' || fail "summary.json contract"
import json, sys
s = json.load(open(sys.argv[1]))
for k in ["scenario", "mode", "seed", "finished", "fell", "time_s", "distance_m", "cot_mean",
          "velocity_mean", "odometry", "segments"]:
    assert k in s, k
assert s["finished"] is True and s["fell"] is False, s["message"]
o = s["odometry"]  # the default: the robot navigates on its visual-inertial odometry
assert o["source"] == "vio" and o["evaluated"] is True, o
assert 0.0 <= o["drift_pct"] < 10.0 and o["distance_m"] > 1.0, o
assert o["front_end"]["frames"] > 10 and o["front_end"]["leg_factor_share"] > 0.8, o["front_end"]
assert not any("ground truth" in a for a in s["approximations"]), s["approximations"]
assert [g["name"] for g in s["segments"]] == ["A", "B"]
for g in s["segments"]:
    for k in ["cot_mean", "var_roll", "var_pitch", "r_e_mean", "h_e_mean", "r_p_mean", "h_p_mean",
              "c_virt_mean", "f_stride_mean", "h_stride_mean"]:
        assert k in g, k
assert 2.0 < s["cot_mean"] < 200.0, s["cot_mean"]
PY
    head -1 "$tmp/r/timeseries.csv" | grep -q "r_e,h_e" || fail "timeseries header"
    head -1 "$tmp/r/timeseries.csv" | grep -q "est_x,est_y,est_z,est_yaw,est_valid" ||
      fail "timeseries estimate columns"
    "$weaver" config --config "$tmp/r/config.yaml" > /dev/null || fail "written config.yaml does not load"
    ;;
  run_leg_inertial_odometry)
    bad_config 's/^  odometry: vio/  odometry: leg-inertial/'
    expect_exit 0 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive --config "$tmp/bad.yaml" --out "$tmp/r" --no-progress
    python3 - "$tmp/r/summary.json" <<'PY' || fail "leg-inertial odometry summary"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["odometry"]["source"] == "leg-inertial", s["odometry"]
o = s["odometry"]
assert 0.0 < o["drift_pct"] < 30.0, o
assert o["evaluated"] is True and o["alignment"] == "posyaw", o
# The fitted figures never exceed what they fit away; RPE over 1 m needs a course over 1 m.
assert 0.0 <= o["drift_aligned_pct"] and 0.0 <= o["ate_m"] <= o["ate_start_m"] + 1e-9, o
assert o["distance_m"] > 0.5 and o["samples"] > 10, o
for k in ["ate_yaw_deg", "yaw_drift_deg", "yaw_drift_deg_per_m", "final_error_m"]:
    assert o[k] is not None, k
for k in ["mean", "median", "max", "pairs", "length_m"]:
    assert k in o["rpe_per_m"], k
assert any("leg-inertial" in a for a in s["approximations"])
PY
    ;;
  vio_replay_of_a_run)
    # A run records its odometry's inputs; the replay with the run's config is the run's window
    # to the last bit, a variant differs, and bad input exits 2 naming what is wrong.
    expect_exit 0 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive \
      --max-time 6 --set runner.vio_log=true --set vio.stand_time=1 --out "$tmp/r" --no-progress
    [ -s "$tmp/r/vio_log/log.csv" ] || fail "no vio_log/log.csv"
    ls "$tmp/r/vio_log/frames/" | grep -q '_l.png' || fail "no frame images"
    expect_exit 0 "$weaver" vio-replay "$tmp/r/vio_log" --json --out "$tmp/p"
    python3 - "$tmp/out" "$tmp/p" <<'PY' || fail "replay with the run's config"
import json, os, sys
j = json.load(open(sys.argv[1]))
assert j["config"].endswith("config.yaml"), j["config"]
a = j["agreement"]
assert a["frames_compared"] >= 20 and a["identical_states"] == a["frames_compared"], a
assert j["frames_with_truth"] == j["frames"], j
assert j["replay"] == j["online"], j
assert 0.0 <= j["replay"]["drift_pct"] < 20.0, j["replay"]
import csv
rows = list(csv.DictReader(open(os.path.join(sys.argv[2], "frames.csv"))))
assert len(rows) == j["frames"], len(rows)
# The window's gyro bias: learned from zero, within the 3DM-GX3-25's turn-on range (0.25 deg/s
# 1-sigma per axis; 5 sigma is 0.022 rad/s).
assert all(abs(float(r["gyro_bias_" + k])) < 0.022 for r in rows for k in "xyz")
assert any(float(r["gyro_bias_z"]) != 0.0 for r in rows)
assert json.load(open(os.path.join(sys.argv[2], "replay.json")))["frames"] == j["frames"]
PY
    expect_exit 0 "$weaver" vio-replay "$tmp/r/vio_log" --json --set vio.estimator.pixel_sigma=2.0
    python3 - "$tmp/out" <<'PY' || fail "replay of a variant"
import json, sys
a = json.load(open(sys.argv[1]))["agreement"]
assert a["identical_states"] < a["frames_compared"], a
PY
    # A robot's log has no truth: the replay reports only its agreement with the run.
    mkdir -p "$tmp/robot" && cp -r "$tmp/r/vio_log" "$tmp/robot/" && cp "$tmp/r/config.yaml" "$tmp/robot/"
    grep -v '^truth,' "$tmp/r/vio_log/log.csv" > "$tmp/robot/vio_log/log.csv"
    expect_exit 0 "$weaver" vio-replay "$tmp/robot/vio_log"
    grep -q "none with the truth" "$tmp/out" || fail "replay of a log without truth"
    expect_exit 0 "$weaver" vio-replay "$tmp/robot/vio_log" --json
    python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert 'replay' not in j and j['agreement']['identical_states'] == j['frames'], j" "$tmp/out" || fail "json without truth"
    expect_exit 2 "$weaver" vio-replay "$tmp/r/vio_log" --set vio.estimator.pixel_sigmaa=2
    expect_err "vio.estimator.pixel_sigmaa: unknown key"
    expect_exit 2 "$weaver" vio-replay "$tmp/nowhere"
    expect_err "log.csv"
    sed -i '3s/.*/imu_mount,0,zero,0/' "$tmp/r/vio_log/log.csv"
    expect_exit 2 "$weaver" vio-replay "$tmp/r/vio_log"
    expect_err "line 3: value 'zero' is not a number"
    expect_exit 2 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive \
      --max-time 1 --set runner.vio_log=true --set controller.odometry=leg-inertial --out "$tmp/q"
    expect_err "runner.vio_log"
    ;;
  experiment_survives_crash)
    # Seed 2's run is made to crash (test hook); seed 1's results must survive and be reported.
    # Navigation on ground truth here: the report's section for it is checked below.
    WEAVER_TEST_CRASH_SEED=2 "$weaver" experiment --scenario "$src/tests/data/short_flat.yaml" \
      --modes non-adaptive --runs 2 --jobs 2 --set controller.odometry=ground-truth \
      --out "$tmp/e" > "$tmp/out" 2> "$tmp/err"
    [ -s "$tmp/e/experiment.json" ] || { cat "$tmp/err"; fail "no experiment.json"; }
    [ -s "$tmp/e/report.html" ] || fail "no report.html"
    python3 - "$tmp/e/experiment.json" <<'PY' || fail "experiment.json contract"
import json, sys
e = json.load(open(sys.argv[1]))
for k in ["scenario", "runs", "baseline", "sets", "reductions"]:
    assert k in e, k
s = e["sets"]["non-adaptive"]
assert s["finished"] == 1 and s["failed"] == 1, s
runs = {r["seed"]: r for r in e["run_list"]}
assert runs[1]["outcome"] == "finished", runs[1]
assert runs[2]["outcome"] == "failed" and "signal" in runs[2]["message"], runs[2]
assert s["cot_mean"] is not None
o = s["odometry"]  # navigation on ground truth: nothing evaluated
assert o["source"] == "ground-truth" and o["evaluated"] is False and o["runs"] == 0, o
PY
    grep -q "Navigation on ground truth: no odometry error to report" "$tmp/e/report.html" ||
      fail "report odometry section"
    ;;
  experiment_resume_after_kill)
    # A campaign killed with -9 mid-way loses nothing: --resume runs only what is missing.
    "$weaver" experiment --scenario "$src/tests/data/short_flat.yaml" --modes non-adaptive \
      --runs 3 --jobs 1 --max-time 3 --out "$tmp/e" > /dev/null 2> "$tmp/err1" &
    pid=$!
    for _ in $(seq 1 600); do [ -f "$tmp/e/runs/non-adaptive-seed1/exit_code" ] && break; sleep 0.1; done
    [ -f "$tmp/e/runs/non-adaptive-seed1/exit_code" ] || fail "first run never finished"
    kill -9 $pid; wait $pid 2> /dev/null
    [ -s "$tmp/e/manifest.json" ] || fail "no manifest"
    first=$(stat -c %Y "$tmp/e/runs/non-adaptive-seed1/summary.json")
    expect_exit 0 "$weaver" experiment --resume "$tmp/e" --jobs 2
    expect_err "runs to do"
    grep -qE "resuming .*: [12] of 3 runs to do" "$tmp/err" || { cat "$tmp/err"; fail "resume reran finished runs"; }
    [ "$(stat -c %Y "$tmp/e/runs/non-adaptive-seed1/summary.json")" = "$first" ] || fail "a finished run was rerun"
    expect_err "3 of 3 runs have results"
    python3 -c "import json,sys; e=json.load(open(sys.argv[1])); assert e['sets']['non-adaptive']['attempted']==3, e['sets']" "$tmp/e/experiment.json" || fail "aggregate"
    # ... and the resumed campaign's figures are those of one that was never killed.
    expect_exit 0 "$weaver" experiment --scenario "$src/tests/data/short_flat.yaml" --modes non-adaptive \
      --runs 3 --jobs 2 --max-time 3 --out "$tmp/f"
    python3 - "$tmp/e/experiment.json" "$tmp/f/experiment.json" <<'PY' || fail "resumed figures differ from an uninterrupted campaign"
import json, sys
def figures(path):
    runs = json.load(open(path))["run_list"]
    return sorted((r["seed"], r["outcome"], r["distance_m"], r["cot_mean"]) for r in runs)
a, b = figures(sys.argv[1]), figures(sys.argv[2])
assert a == b, (a, b)
PY
    ;;
  bad_set_override)
    expect_exit 2 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive \
      --set adaptation.c_virt_cnst=1000 --out "$tmp/r"
    expect_err "adaptation.c_virt_cnst: unknown key (value '1000')"
    expect_exit 2 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive \
      --set adaptation.c_virt_const=-5 --out "$tmp/r"
    expect_err "adaptation.c_virt_const"
    expect_err "-5"
    expect_exit 2 "$weaver" bench --json --seconds 0.01 --set sim.physics.stone_sleep.sped=0.1
    expect_err "sim.physics.stone_sleep.sped: unknown key (value '0.1')"
    expect_exit 2 "$weaver" bench --json --seconds 0.01 --set sim.physics.stone_sleep.time=-1
    expect_err "sim.physics.stone_sleep.time"
    expect_exit 2 "$weaver" experiment --collect "$tmp/nowhere"
    expect_err "manifest.json"
    expect_exit 2 "$weaver" experiment --scenario "$src/tests/data/short_flat.yaml" --backend cloud --out "$tmp/e"
    expect_err "--backend: value 'cloud'"
    ;;
  run_interrupted_by_signal)
    # Issue 14: SIGINT / SIGTERM end a run cleanly with what it has, exit 130 / 143.
    for sig in INT TERM; do
      "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive \
        --out "$tmp/$sig" > "$tmp/out" 2> "$tmp/err" &
      pid=$!
      # Wait until the robot has walked a second of simulated time (the progress line), however
      # loaded the machine is.
      for _ in $(seq 600); do
        tr '\r' '\n' < "$tmp/err" | grep -Eq 't = +([1-9][0-9]*)\.[0-9] s' && break
        sleep 0.1
      done
      kill -$sig "$pid"
      wait "$pid"
      got=$?
      want=$([ $sig = INT ] && echo 130 || echo 143)
      [ "$got" -eq "$want" ] || { cat "$tmp/err"; fail "SIG$sig: exit $got, expected $want"; }
      grep -q '"outcome": "interrupted"' "$tmp/$sig/summary.json" ||
        fail "SIG$sig: $(head -c 400 "$tmp/$sig/summary.json")"
      rows=$(wc -l < "$tmp/$sig/timeseries.csv")
      [ "$rows" -gt 10 ] || fail "SIG$sig: timeseries has $rows lines"
      [ -s "$tmp/$sig/recording.json" ] || fail "SIG$sig: no recording"
      ls "$tmp/$sig" | grep -q '\.tmp$' && fail "SIG$sig: a temporary file was left"
      # timeseries.csv is streamed to a hidden partial file while the run logs (issue 14 item 7).
      ls -a "$tmp/$sig" | grep -q '\.partial$' && fail "SIG$sig: a partial file was left"
    done
    # An output directory that cannot be made: exit 1 naming the path, before any simulation.
    touch "$tmp/file"
    expect_exit 1 "$weaver" run --scenario "$src/tests/data/short_flat.yaml" --mode non-adaptive \
      --out "$tmp/file/run"
    expect_err "$tmp/file/run"
    ;;
  experiment_variants)
    # Issue 12: sets made of config overrides (--variant), validated like --set.
    flat="$src/tests/data/flat_1m.yaml"
    expect_exit 2 "$weaver" experiment --scenario "$flat" --variant novalue --out "$tmp/e"
    expect_err "--variant: value 'novalue' is not NAME:key=value"
    expect_exit 2 "$weaver" experiment --scenario "$flat" --variant "v:inclination.foot_orientation=sideways" --out "$tmp/e"
    expect_err "--variant v: inclination.foot_orientation: value 'sideways'"
    expect_exit 2 "$weaver" experiment --scenario "$flat" --variant "a:mode=turbo" --out "$tmp/e"
    expect_err "mode 'turbo'"
    expect_exit 2 "$weaver" experiment --scenario "$flat" --variant "a:runner.log_rate=5" \
      --variant "a:runner.log_rate=10" --out "$tmp/e"
    expect_err "name 'a' is used twice"
    expect_exit 2 "$weaver" experiment --scenario "$flat" --variant "combined:runner.log_rate=5" --out "$tmp/e"
    expect_err "has the name of an adaptation mode"
    expect_exit 0 "$weaver" experiment --scenario "$flat" --runs 1 --jobs 2 --max-time 2 \
      --variant "aligned:inclination.foot_orientation=aligned" \
      --variant "vertical:inclination.foot_orientation=vertical,mode=proprioceptive,sim.physics.start_xy=[0.5,0.0]" \
      --out "$tmp/v"
    grep -q '"baseline": "aligned"' "$tmp/v/experiment.json" || fail "baseline: $(head -c 300 "$tmp/v/experiment.json")"
    grep -q '"foot_orientation": "vertical"' "$tmp/v/runs/vertical-seed1/summary.json" ||
      fail "variant override not applied"
    grep -q '"foot_orientation": "aligned"' "$tmp/v/runs/aligned-seed1/summary.json" ||
      fail "aligned run: $(grep -A3 alignment "$tmp/v/runs/aligned-seed1/summary.json")"
    grep -q '"mode": "proprioceptive"' "$tmp/v/runs/vertical-seed1/summary.json" || fail "variant mode"
    grep -q '"mode": "non-adaptive"' "$tmp/v/runs/aligned-seed1/summary.json" || fail "default mode"
    grep -q 'start_xy=\[0.5,0.0\]' "$tmp/v/manifest.json" || fail "list value split at its comma"
    grep -q "Segments crossed" "$tmp/v/report.html" || fail "no crossed-segments table"
    # Contact timing per segment, and the traverse analysis over the experiment's runs.
    python3 - "$tmp/v/runs/aligned-seed1/summary.json" <<'PY' || fail "contact_timing contract"
import json, sys
s = json.load(open(sys.argv[1]))
for seg in s["physics"]["segments"] + [s["physics"]["total"]]:
    c = seg["contact_timing"]
    for k in ["late_liftoff", "early_touchdown", "late_touchdown", "early_liftoff"]:
        assert 0.0 <= c[k] <= 1.0, (seg["name"], k, c[k])
PY
    python3 "$src/scripts/traverse-analysis" "$tmp/v" --json "$tmp/traverse.json" > "$tmp/traverse.md" ||
      fail "traverse-analysis: $(cat "$tmp/traverse.md")"
    grep -q "^### aligned" "$tmp/traverse.md" || fail "traverse-analysis: no aligned table"
    grep -q "^### vertical" "$tmp/traverse.md" || fail "traverse-analysis: no vertical table"
    python3 - "$tmp/traverse.json" <<'PY' || fail "traverse-analysis JSON"
import json, math, sys
t = json.load(open(sys.argv[1]))
assert set(t) == {"aligned", "vertical"}, list(t)
for name, segs in t.items():
    assert segs, name
    for seg, row in segs.items():
        assert row["runs"] == 1, (name, seg, row)
        assert all(math.isfinite(x) for x in row["contact_timing_pct"]), (name, seg, row)
PY
    mkdir -p "$tmp/empty/runs"
    expect_exit 2 python3 "$src/scripts/traverse-analysis" "$tmp/empty"
    expect_err "no runs with summary.json"
    ;;
  calibrate_fits_shipped_tuples)
    expect_exit 0 "$weaver" calibrate --data "$src/config/calibration_tuples.csv" --out "$tmp/coeffs.yaml"
    grep -q "^adaptation:" "$tmp/coeffs.yaml" || fail "no adaptation section"
    # The shipped coefficients are the fit of the shipped tuples, to the 12 significant digits
    # they are written with in the code (the fit prints every digit of its doubles).
    for k in b c d; do
      fitted=$(grep "^  $k: " "$tmp/coeffs.yaml" | sed 's/ *#.*//')
      shipped=$(sed -n '/^adaptation:/,/^[a-z]/p' "$src/config/weaver.yaml" | grep "^  $k: " | sed 's/ *#.*//')
      python3 - "$fitted" "$shipped" <<'PY' || fail "adaptation.$k: fitted '$fitted' vs shipped '$shipped'"
import sys
def values(line):
    return [float(x) for x in line.split(":", 1)[1].strip().strip("[]").split(",")]
fitted, shipped = values(sys.argv[1]), values(sys.argv[2])
assert len(fitted) == len(shipped) > 0, (fitted, shipped)
assert all(abs(f - s) <= 1e-11 * abs(s) for f, s in zip(fitted, shipped)), (fitted, shipped)
PY
    done
    ;;
  bad_calibration_data)
    printf 'r_ep,h_e,c_virt,f_stride,h_stride\n0.1,0,oops,1,0.05\n' > "$tmp/bad.csv"
    expect_exit 2 "$weaver" calibrate --data "$tmp/bad.csv" --out "$tmp/c.yaml"
    expect_err "bad.csv"
    expect_err "oops"
    ;;
  run_with_faults)
    # Issue 14: faults from the scenario's faults section, each detected, named and timed in
    # summary.json, with the response the fault calls for.
    course() {  # course FAULT-ENTRY > file
      sed '/^segments:/,$d' "$src/tests/data/flat_1m.yaml"
      printf 'segments:\n  - {name: A, type: flat, length: 2.0, surface: wood}\nfaults:\n  - %s\n' "$1"
    }
    field() { sed -n "s/.*\"$1\": \([^,}]*\).*/\1/p" "$2" | head -1; }
    # A lost IMU: safe stop, the robot sits down upright with torque off.
    course "{kind: imu_dropout, at: 3.0}" > "$tmp/imu.yaml"
    expect_exit 0 "$weaver" run --scenario "$tmp/imu.yaml" --mode proprioceptive --no-progress --out "$tmp/imu"
    grep -q '"outcome": "stopped"' "$tmp/imu/summary.json" || fail "imu: $(grep -A1 outcome "$tmp/imu/summary.json")"
    grep -qF 'safe stop: imu_lost at t = 3.1' "$tmp/imu/summary.json" || fail "imu: message"
    grep -q '"detected": true' "$tmp/imu/summary.json" || fail "imu: not detected"
    grep -q '"response": "safe_stop"' "$tmp/imu/summary.json" || fail "imu: response"
    r=$(field reaction_s "$tmp/imu/summary.json")
    awk -v r="$r" 'BEGIN { exit !(r > 0.09 && r < 0.12) }' || fail "imu: reaction ${r} s"
    # Sat down (body low), level: the last logged row's z [m] and roll, pitch [rad].
    tail -1 "$tmp/imu/timeseries.csv" | awk -F, '{ exit !($4 < 0.05 && $5 < 0.1 && $5 > -0.1 && $6 < 0.1 && $6 > -0.1) }' ||
      fail "imu: not sat down level: $(tail -1 "$tmp/imu/timeseries.csv" | cut -d, -f1-6)"
    # A bus glitch shorter than the stale timeout: ridden through, the course finished.
    course "{kind: bus_timeout, at: 3.0, duration: 0.05, target: 0}" > "$tmp/bus.yaml"
    expect_exit 0 "$weaver" run --scenario "$tmp/bus.yaml" --mode proprioceptive --no-progress --out "$tmp/bus"
    grep -q '"outcome": "finished"' "$tmp/bus/summary.json" || fail "bus glitch: $(grep -A1 outcome "$tmp/bus/summary.json")"
    grep -q '"detected_as": "bus_no_reply"' "$tmp/bus/summary.json" || fail "bus glitch: detection"
    grep -q '"response": "ride_through"' "$tmp/bus/summary.json" || fail "bus glitch: response"
    # A dead leg: stopped, the leg named by its paper number.
    course "{kind: dead_leg, at: 3.0, target: 2}" > "$tmp/leg.yaml"
    expect_exit 0 "$weaver" run --scenario "$tmp/leg.yaml" --mode proprioceptive --no-progress --out "$tmp/leg"
    grep -qF 'safe stop: leg_dead' "$tmp/leg/summary.json" || fail "dead leg: $(grep message "$tmp/leg/summary.json")"
    grep -q '"fell": false' "$tmp/leg/summary.json" || fail "dead leg: fell"
    # Bad fault entries: exit 2 naming the file, key and value.
    course "{kind: dead_leg, at: 3.0, target: 9}" > "$tmp/bad.yaml"
    expect_exit 2 "$weaver" run --scenario "$tmp/bad.yaml" --mode proprioceptive --out "$tmp/bad"
    expect_err "$tmp/bad.yaml: faults[0].target: value '9' is not a leg (paper number) in [1, 6]"
    course "{kind: gremlins, at: 3.0}" > "$tmp/bad2.yaml"
    expect_exit 2 "$weaver" run --scenario "$tmp/bad2.yaml" --mode proprioceptive --out "$tmp/bad"
    expect_err "faults[0].kind: value 'gremlins' is not one of"
    ;;
  run_disk_full)
    # A full disk ends the run with exit 1 naming the file and the reason, and leaves no
    # half-written file. Needs a small tmpfs (root); skipped (77) where it cannot be mounted.
    mkdir -p "$tmp/full"
    mount -t tmpfs -o size=200k tmpfs "$tmp/full" 2> /dev/null || { echo "SKIP: cannot mount a tmpfs"; exit 77; }
    trap 'umount "$tmp/full" 2> /dev/null; rm -rf "$tmp"' EXIT
    expect_exit 1 "$weaver" run --scenario "$src/tests/data/flat_1m.yaml" --mode proprioceptive \
      --no-progress --out "$tmp/full/r"
    expect_err "cannot write $tmp/full/r/"
    expect_err "No space left on device"
    ! ls -A "$tmp/full/r" | grep -qE '\.(tmp|partial)$' || fail "a half-written file was left: $(ls "$tmp/full/r")"
    ;;
  experiment_faults_campaign)
    # `weaver experiment --faults FILE`: the campaign table, in JSON and Markdown.
    printf 'scenario: %s\nmode: proprioceptive\ncases:\n  - {name: power, faults: [{kind: power_loss, at: 2.0}]}\n  - {name: imu, faults: [{kind: imu_dropout, at: 2.0}]}\n' \
      "$src/tests/data/flat_1m.yaml" > "$tmp/faults.yaml"
    expect_exit 0 "$weaver" experiment --faults "$tmp/faults.yaml" --runs 1 --jobs 2 --out "$tmp/fc"
    grep -q '^| power | 1/1 | 1/1 | 1/1 | 1/1 | 0/1 | 0 | 0 |' "$tmp/fc/faults.md" || { cat "$tmp/fc/faults.md"; fail "power row"; }
    grep -q '^| imu (stop) | 1/1 | 1/1 | 1/1 | 0/1 | 1/1 | 0 | 0 | 0.10 / 0.10 | safe_stop | 0.10 / 0.10 | yes |' "$tmp/fc/faults.md" ||
      { cat "$tmp/fc/faults.md"; fail "imu row"; }
    grep -q '"as_expected": true' "$tmp/fc/faults.json" || fail "faults.json"
    [ -s "$tmp/fc/report.html" ] || fail "no report"
    grep -qF '| power |' "$tmp/out" || fail "table not printed"
    # A bad campaign file: exit 2 naming the file and the case.
    printf 'scenario: %s\nmode: proprioceptive\ncases:\n  - {name: x, faults: [{kind: dead_leg, at: 2}]}\n' \
      "$src/tests/data/flat_1m.yaml" > "$tmp/bad.yaml"
    expect_exit 2 "$weaver" experiment --faults "$tmp/bad.yaml" --out "$tmp/fb"
    expect_err "$tmp/bad.yaml: cases[0] (x): faults[0].target: missing key"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
