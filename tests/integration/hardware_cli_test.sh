#!/usr/bin/env bash
# End-to-end checks of `weaver servo` against `weaver emulate` (no hardware needed).
# Usage: hardware_cli_test.sh CASE WEAVER
set -uo pipefail
case_name=$1
weaver=$2
data="$(cd "$(dirname "$0")/.." && pwd)/data"
tmp=$(mktemp -d)
emu_pid=""
cleanup() {
  [ -n "$emu_pid" ] && kill "$emu_pid" 2>/dev/null && wait "$emu_pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

fail() { echo "FAIL: $*"; exit 1; }
expect_exit() {
  local want=$1; shift
  "$@" > "$tmp/out" 2> "$tmp/err"
  local got=$?
  [ "$got" -eq "$want" ] || { cat "$tmp/out" "$tmp/err"; fail "exit code $got, expected $want: $*"; }
}
expect_out() { grep -qF -- "$1" "$tmp/out" || { cat "$tmp/out"; fail "stdout lacks: $1"; }; }
expect_err() { grep -qF -- "$1" "$tmp/err" || { cat "$tmp/err"; fail "stderr lacks: $1"; }; }
count_out() { grep -oF -- "$1" "$tmp/out" | wc -l; }

# start_emulator ARGS...: runs `weaver emulate ARGS` in the background, sets $bus0 (and $bus1).
start_emulator() {
  # Remove the previous emulator's device list first: the background shell truncates the file
  # only when it gets the CPU, so a stale list could otherwise be read as this one's.
  rm -f "$tmp/emu.json"
  "$weaver" emulate --seconds 120 "$@" > "$tmp/emu.json" 2> "$tmp/emu.err" &
  emu_pid=$!
  # Wait for the whole line (loading a course into MuJoCo takes seconds on a loaded host).
  lines() { wc -l < "$tmp/emu.json" 2>/dev/null || echo 0; }
  for _ in $(seq 300); do [ "$(lines)" -ge 1 ] && break; sleep 0.1; done
  [ "$(lines)" -ge 1 ] || { cat "$tmp/emu.err"; fail "emulator printed no devices"; }
  bus0=$(sed -n 's/.*"buses":\["\([^"]*\)".*/\1/p' "$tmp/emu.json")
  bus1=$(sed -n 's/.*"buses":\["[^"]*","\([^"]*\)".*/\1/p' "$tmp/emu.json")
  [ -n "$bus0" ] || fail "no bus device in $(cat "$tmp/emu.json")"
}
stop_emulator() { kill "$emu_pid"; wait "$emu_pid" 2>/dev/null; emu_pid=""; }

# A pty answers when the emulator gets the CPU: allow 200 ms per reply on a loaded host.
to="--timeout-ms 200"

case "$case_name" in
  scan_finds_emulated_servos_on_both_protocols)
    for p in 1 2; do
      start_emulator --servos 30 --buses 2 --protocol "$p"
      for dev in "$bus0" "$bus1"; do
        expect_exit 0 "$weaver" servo scan --port "$dev" --protocol "$p" --max-id 35 $to --json
        [ "$(count_out '"id":')" -eq 15 ] || fail "protocol $p $dev: expected 15 servos: $(cat "$tmp/out")"
        # Table 1: MX-106 on coxa_t and femur (6 per bus), MX-64 on the other 9.
        [ "$(count_out '"model":"MX-106"')" -eq 6 ] || fail "protocol $p: MX-106 count: $(cat "$tmp/out")"
        [ "$(count_out '"model":"MX-64"')" -eq 9 ] || fail "protocol $p: MX-64 count"
      done
      expect_exit 0 "$weaver" servo scan --port "$bus0" --protocol "$p" --max-id 35 $to --json
      if [ "$p" -eq 1 ]; then expect_out '"model_number":320'; else expect_out '"model_number":321'; fi
      expect_out '{"firmware":41,"id":1,'
      expect_exit 0 "$weaver" servo scan --port "$bus1" --protocol "$p" --max-id 35 $to --json
      expect_out '"id":16,'
      expect_out '"id":30,'
      stop_emulator
    done
    ;;
  read_write_set_id_reboot)
    start_emulator --servos 15 --buses 1 --protocol 2
    expect_exit 0 "$weaver" servo write --port "$bus0" --id 3 --register goal_position --value 0.5 $to --json
    expect_out '"register":"goal_position"'
    expect_out '"raw":2374'
    expect_exit 0 "$weaver" servo read --port "$bus0" --id 3 --register present_input_voltage $to
    expect_out "present_input_voltage (address 144): raw 120 = 12 V"
    expect_exit 0 "$weaver" servo set-id --port "$bus0" --id 15 --new-id 40 $to
    expect_exit 1 "$weaver" servo ping --port "$bus0" --id 15 $to
    expect_err "ID 15: timeout"
    expect_exit 0 "$weaver" servo ping --port "$bus0" --id 40 $to --json
    expect_out '"model":"MX-64"'
    expect_exit 0 "$weaver" servo reboot --port "$bus0" --id 40 $to
    ;;
  faults_are_reported)
    start_emulator --servos 15 --buses 1 --protocol 1 --drop 4 --corrupt 5 --overload 6
    expect_exit 1 "$weaver" servo ping --port "$bus0" --protocol 1 --id 4 $to
    expect_err "ID 4: timeout"
    expect_exit 1 "$weaver" servo ping --port "$bus0" --protocol 1 --id 5 $to
    expect_err "ID 5: corrupt reply"
    expect_exit 0 "$weaver" servo scan --port "$bus0" --protocol 1 --max-id 20 $to --json
    [ "$(count_out '"id":')" -eq 13 ] || fail "scan should skip the dropped and corrupt servos"
    ;;
  bad_input_names_option_and_value)
    start_emulator --servos 3 --buses 1
    expect_exit 2 "$weaver" servo read --port "$bus0" --id 1 --register nonsense $to
    expect_err "--register: 'nonsense' is not a register of MX-64 (protocol 2)"
    expect_exit 2 "$weaver" servo ping --port "$bus0" --id 300
    expect_err "--id: value '300' is not a servo ID"
    expect_exit 2 "$weaver" servo scan --port "$bus0" --protocol 3
    expect_err "--protocol: value '3' is not 1 or 2"
    expect_exit 2 "$weaver" servo scan --port /dev/nonexistent-weaver-bus
    expect_err "--port: serial port '/dev/nonexistent-weaver-bus': cannot open"
    expect_exit 2 "$weaver" servo write --port "$bus0" --id 1 --register model_number --value 3 $to
    expect_err "'model_number' is read-only"
    ;;
  hardware_config_roundtrip_and_errors)
    expect_exit 0 "$weaver" hardware-config
    cp "$tmp/out" "$tmp/hw.yaml"
    expect_exit 0 "$weaver" hardware-config --hardware "$tmp/hw.yaml"
    cmp -s "$tmp/out" "$tmp/hw.yaml" || fail "printed hardware config does not load back to itself"
    sed 's/^  id_femur: 8 /  id_femur: 3 /' "$tmp/hw.yaml" > "$tmp/dup.yaml"
    expect_exit 2 "$weaver" hardware-config --hardware "$tmp/dup.yaml"
    expect_err "$tmp/dup.yaml: wiring_LM.id_femur: ID 3 is used twice on bus 0"
    sed 's/^  protocol: 2 /  protocol: 3 /' "$tmp/hw.yaml" > "$tmp/proto.yaml"
    expect_exit 2 "$weaver" hardware-config --hardware "$tmp/proto.yaml"
    expect_err "bus.protocol: value 3"
    ;;
  robot_on_the_emulator)
    # `weaver robot`: the closed loop on the servo chains and IMU of `weaver emulate`.
    start_emulator --servos 30 --buses 2 --imu
    imu=$(sed -n 's/.*"imu":"\([^"]*\)".*/\1/p' "$tmp/emu.json")
    [ -n "$imu" ] || fail "no IMU device in $(cat "$tmp/emu.json")"
    # The watchdog relaxed as in robot_walks_the_simulator_behind_the_emulator: the suite's load
    # can leave a 0.1 s scheduling gap, which would test the machine, not the robot.
    "$weaver" hardware-config > "$tmp/hw.yaml" || fail "hardware-config"
    sed -i 's/^  stale_timeout: 0.1 /  stale_timeout: 1.0 /; s/^  imu_timeout: 0.1 /  imu_timeout: 1.0 /' "$tmp/hw.yaml"
    grep -q "stale_timeout: 1.0" "$tmp/hw.yaml" || fail "could not relax the watchdog"
    devs=(--bus0 "$bus0" --bus1 "$bus1" --imu "$imu" --hardware "$tmp/hw.yaml")
    expect_exit 2 "$weaver" robot "${devs[@]}" --mode turbo --out "$tmp/r0"
    expect_err "--mode: value 'turbo'"
    expect_exit 2 "$weaver" robot "${devs[@]}" --mode exteroceptive --out "$tmp/r0"
    expect_err "needs --left-camera and --right-camera"
    expect_exit 2 "$weaver" robot "${devs[@]}" --set controller.odometry=ground-truth --out "$tmp/r0"
    expect_err "controller.odometry: value 'ground-truth' is not available on a robot"
    # Dry run: everything is read and checked, torque stays off.
    expect_exit 0 "$weaver" robot "${devs[@]}" --dry-run --max-time 2 --out "$tmp/dry"
    grep -q '"outcome": "timeout"' "$tmp/dry/robot.json" || fail "dry run: $(cat "$tmp/dry/robot.json")"
    grep -q '"dry_run": true' "$tmp/dry/robot.json" || fail "dry run not recorded"
    # Walking: stands up, walks on leg-inertial odometry, sits down and turns torque off.
    expect_exit 0 "$weaver" robot "${devs[@]}" --scenario "$data/flat_1m.yaml" \
      --mode non-adaptive --max-time 7 --out "$tmp/walk"
    # The orderly stop at the end is the only stop: no stale data, IMU loss or servo error.
    grep -q '"watchdog": "stop_requested"' "$tmp/walk/robot.json" ||
      fail "watchdog: $(cat "$tmp/walk/robot.json")"
    # 3 s torque ramp, 1 s standing, then the gait: the legs' odometry has moved.
    moved=$(sed -n 's/.*"distance_estimate_m": \([0-9.e-]*\).*/\1/p' "$tmp/walk/robot.json")
    awk -v d="$moved" 'BEGIN { exit !(d > 0.05) }' || fail "walked only ${moved} m"
    grep -q '"torque_off_confirmed": true' "$tmp/walk/robot.json" || fail "torque not off"
    # The default odometry is vio; without cameras the robot says so and walks on its legs.
    grep -q '"odometry": "leg-inertial"' "$tmp/walk/robot.json" || fail "odometry not recorded"
    grep -q '"odometry_note": "leg-inertial: the vio needs --left-camera and --right-camera"' \
      "$tmp/walk/robot.json" || fail "no note on the odometry: $(cat "$tmp/walk/robot.json")"
    # SIGINT mid-walk: sit down, torque off, exit 1, outcome interrupted.
    "$weaver" robot "${devs[@]}" --scenario "$data/flat_1m.yaml" --mode non-adaptive \
      --out "$tmp/int" > "$tmp/out" 2> "$tmp/err" &
    pid=$!
    # Signal once the loop runs (its first status line), not after a fixed sleep: a background
    # job starts with SIGINT ignored until the robot installs its handler, and under load the
    # start-up can take longer than any fixed wait.
    for _ in $(seq 300); do
      grep -q "watchdog" "$tmp/err" 2>/dev/null && break
      sleep 0.1
    done
    grep -q "watchdog" "$tmp/err" || { kill "$pid"; fail "SIGINT: the loop never started"; }
    kill -INT "$pid"
    wait "$pid"
    got=$?
    [ "$got" -eq 1 ] || { cat "$tmp/err"; fail "SIGINT: exit $got, expected 1"; }
    grep -q '"outcome": "interrupted"' "$tmp/int/robot.json" || fail "SIGINT: $(cat "$tmp/int/robot.json")"
    grep -q '"torque_off_confirmed": true' "$tmp/int/robot.json" || fail "SIGINT: torque not off"
    ;;
  robot_walks_the_simulator_behind_the_emulator)
    # Done-when of issue 13: `weaver robot` walks the MuJoCo robot that stands behind the
    # emulated buses and IMU, with the outputs of `weaver run`.
    expect_exit 2 "$weaver" emulate --servos 30 --buses 2 --scenario "$tmp/none.yaml"
    expect_err "$tmp/none.yaml"
    expect_exit 2 "$weaver" emulate --servos 12 --buses 2 --scenario "$data/flat_1m.yaml"
    expect_err "--scenario: value '$data/flat_1m.yaml' needs the wiring's 30 servos on 2 buses"
    expect_exit 2 "$weaver" emulate --servos 30 --buses 2 --scenario "$data/flat_1m.yaml" \
      --set sim.physics.timestep=7
    expect_err "sim.physics.timestep"
    # The checks share two cores with the rest of the suite: a watchdog that trips on a 0.1 s
    # scheduling gap would test the machine's load, not the robot (the real-robot defaults are
    # exercised by the unit tests). Generous margins, as in dynamixel_robot_test.cc.
    "$weaver" hardware-config > "$tmp/hw.yaml" || fail "hardware-config"
    sed -i 's/^  stale_timeout: 0.1 /  stale_timeout: 1.0 /; s/^  imu_timeout: 0.1 /  imu_timeout: 1.0 /; s/^  reply_latency: 0.004 /  reply_latency: 0.05 /' "$tmp/hw.yaml"
    grep -q "stale_timeout: 1.0" "$tmp/hw.yaml" || fail "could not relax the watchdog"
    start_emulator --servos 30 --buses 2 --scenario "$data/flat_1m.yaml" --seed 4 --out "$tmp/emu"
    grep -qF "MuJoCo simulation of the robot on 'flat_1m'" "$tmp/emu.json" || fail "no simulator"
    imu=$(sed -n 's/.*"imu":"\([^"]*\)".*/\1/p' "$tmp/emu.json")
    "$weaver" robot --bus0 "$bus0" --bus1 "$bus1" --imu "$imu" --hardware "$tmp/hw.yaml" \
      --scenario "$data/flat_1m.yaml" --mode proprioceptive --max-time 40 --out "$tmp/walk" \
      > "$tmp/out" 2> "$tmp/err"
    got=$?
    # On a failure, say why the robot stopped (the summary's outcome, message and safe stop).
    [ "$got" -eq 0 ] || { cat "$tmp/out" "$tmp/err"
      grep -E '"(outcome|message|reason|detection)"' "$tmp/walk/summary.json" 2>/dev/null
      fail "robot: exit code $got, expected 0"; }
    grep -q '"outcome": "finished"' "$tmp/walk/summary.json" ||
      fail "robot did not finish: $(cat "$tmp/walk/summary.json")"
    kill -INT "$emu_pid"; wait "$emu_pid"; emu_pid=""
    truth="$tmp/emu/emulator.json"
    [ -s "$truth" ] || fail "the emulator wrote no ground truth"
    # The simulated robot really walked (1 m path from x = 0.5 m), stayed upright, kept up with
    # the wall clock, and was left with every servo's torque off.
    num() { sed -n "s/.*\"$1\": \([0-9.e+-]*\).*/\1/p" "$2" | head -1; }
    d=$(num distance_m "$truth"); tilt=$(num tilt_rad "$truth"); rtf=$(num real_time_factor "$truth")
    awk -v d="$d" 'BEGIN { exit !(d > 0.6) }' || fail "the simulated robot walked ${d} m"
    awk -v t="$tilt" 'BEGIN { exit !(t < 0.3) }' || fail "tilted ${tilt} rad"
    awk -v r="$rtf" 'BEGIN { exit !(r > 0.5) }' || fail "real-time factor ${rtf}"
    grep -q '"outcome": "upright"' "$truth" || fail "truth outcome: $(grep outcome "$truth")"
    grep -q '"torque_on_servos": 0' "$truth" || fail "torque left on: $(grep torque "$truth")"
    # Same outputs as a simulated run: the timeseries columns and the summary keys.
    expect_exit 0 "$weaver" run --scenario "$data/flat_1m.yaml" --mode proprioceptive \
      --max-time 0.5 --no-progress --out "$tmp/sim"
    [ "$(head -1 "$tmp/walk/timeseries.csv")" = "$(head -1 "$tmp/sim/timeseries.csv")" ] ||
      fail "timeseries.csv columns differ from weaver run's"
    rows=$(wc -l < "$tmp/walk/timeseries.csv")
    [ "$rows" -gt 100 ] || fail "only $rows timeseries rows"
    # (less "physics": the simulator's own diagnostics, which a robot does not have)
    keys() { grep -o '^  "[a-z_]*"' "$1" | grep -v '"physics"' | sort; }
    [ "$(keys "$tmp/walk/summary.json")" = "$(keys "$tmp/sim/summary.json")" ] ||
      fail "summary.json keys differ: $(diff <(keys "$tmp/walk/summary.json") <(keys "$tmp/sim/summary.json"))"
    grep -q "robot's own navigation estimate (leg-inertial odometry)" "$tmp/walk/summary.json" ||
      fail "the estimate is not labelled"
    grep -q '"cot_mean": null' "$tmp/walk/summary.json" || fail "CoT without a power sensor"
    # A servo overloads mid-walk: the watchdog sits the robot down on its belly, torque off.
    start_emulator --servos 30 --buses 2 --scenario "$data/flat_1m.yaml" --out "$tmp/emu2" \
      --overload 8 --faults-after 6
    imu=$(sed -n 's/.*"imu":"\([^"]*\)".*/\1/p' "$tmp/emu.json")
    expect_exit 1 "$weaver" robot --bus0 "$bus0" --bus1 "$bus1" --imu "$imu" --hardware "$tmp/hw.yaml" \
      --scenario "$data/flat_1m.yaml" --mode proprioceptive --max-time 40 --out "$tmp/fault"
    grep -q '"outcome": "stopped"' "$tmp/fault/summary.json" ||
      fail "overload: $(cat "$tmp/fault/summary.json")"
    grep -qF 'servo_error (ID 8 (LM femur): overload)' "$tmp/fault/summary.json" ||
      fail "overload not named: $(grep message "$tmp/fault/summary.json")"
    grep -q '"torque_off_confirmed": true' "$tmp/fault/robot.json" || fail "overload: torque on"
    kill -INT "$emu_pid"; wait "$emu_pid"; emu_pid=""
    h=$(num body_height_m "$tmp/emu2/emulator.json"); tilt=$(num tilt_rad "$tmp/emu2/emulator.json")
    awk -v h="$h" 'BEGIN { exit !(h < 0.05) }' || fail "not sat down: body at ${h} m"
    awk -v t="$tilt" 'BEGIN { exit !(t < 0.3) }' || fail "sat down tilted ${tilt} rad"
    ;;
  *)
    fail "unknown case $case_name"
    ;;
esac
echo "PASS: $case_name"
