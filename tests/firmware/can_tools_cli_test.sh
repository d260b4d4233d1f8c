#!/usr/bin/env bash
# The CAN-side tools (cmpc-sil, cmpc-replay, cmpc-can, cmpc-plant, cmpc-fw, cmpc-fw-lockstep) under
# careless and hostile input, one class of misuse per CTest test (issue 22):
#   unbounded   small inputs asking for unbounded work are refused up front or bounded
#   verdict     nothing compared, or nothing comparable, is never a pass
#   failed_run  a run whose plant leaves the protocol's range is reported as not valid
#   output      --out / -o: claimed, complete or absent, FIFOs written as streams, SIGINT clean
#   big_numbers every number range-checked before conversion, the key named
#   exit_codes  the documented exit codes (README's table)
# Usage: can_tools_cli_test.sh CLASS <cmpc-sil> <cmpc-replay> <cmpc-can> <cmpc-plant> <cmpc-fw>
#        <cmpc-fw-lockstep> <paper.toml> <robot-nao.toml>
set -u
class=$1 sil=$2 replay=$3 can=$4 plant=$5 fw=$6 lockstep=$7 cfg=$8 nao=$9
dir=$(mktemp -d)
trap 'chmod -R u+w "$dir" 2>/dev/null; rm -rf "$dir"' EXIT
. "$(dirname "$0")/cli_expect.sh"
c1=(--config "$cfg" --set controller.kind=c1 --set scenario.kind=sine)

# A SIL run's bus log, the input of the replay cases.
base_log() {
  [ -f "$dir/base/bus.log" ] && return
  "$sil" "${c1[@]}" --out "$dir/base" --no-timing > /dev/null || fail "cmpc-sil base run exit $?"
}
# expect_within SECONDS WANT CMD...: as expect, and the command ends within SECONDS.
expect_within() {
  secs=$1; shift
  want=$1; shift
  timeout -k 2 "$secs" "$@" > "$dir/out.txt" 2> "$dir/err.txt"
  rc=$?
  [ $rc -ne 124 ] && [ $rc -ne 137 ] || fail "did not end within $secs s: $*"
  [ $rc -eq "$want" ] || fail "exit $rc (want $want) for: $* -> $(cat "$dir/err.txt")"
  [ "$want" -eq 0 ] || [ "$(wc -l < "$dir/err.txt")" -eq 1 ] || fail "not one line on stderr for: $* -> $(cat "$dir/err.txt")"
}
# The base log with one more frame (a copy of its last) stamped SECONDS after the last one.
log_with_gap() {
  last=$(tail -n 1 "$dir/base/bus.log")
  t=$(echo "$last" | sed -E 's/^\(([0-9]+)\.([0-9]+)\).*/\1/')
  rest=$(echo "$last" | sed -E 's/^\([0-9]+\.[0-9]+\)//')
  { cat "$dir/base/bus.log"; printf '(%010d.000000)%s\n' $((10#$t + $1)) "$rest"; } > "$2"
}

case $class in
unbounded)
  base_log
  # A silent gap far beyond a replay's bound: a bad log, at once (it used to step every period).
  for gap in 100000 8999999000; do
    log_with_gap "$gap" "$dir/gap.log"
    expect_within 20 2 "$replay" "$dir/gap.log" "${c1[@]}" --out "$dir/rep_gap"; names "after the one before it"
  done
  # A gap within the bound is replayed (the bound is not "any gap").
  log_with_gap 5 "$dir/gap5.log"
  timeout -k 2 60 "$replay" "$dir/gap5.log" "${c1[@]}" --out "$dir/rep_gap5" > /dev/null 2>&1
  rc=$?
  [ $rc -eq 0 ] || [ $rc -eq 1 ] || fail "a 5 s gap: exit $rc (a replayable log)"
  # Input with no newline: the line cap bounds what is read.
  expect_within 10 2 "$replay" /dev/zero "${c1[@]}" --out "$dir/rep_zero"; names "longer than 256"
  expect_within 10 2 "$can" decode /dev/zero; names "longer than 256"
  expect_within 10 2 "$can" monitor /dev/zero; names "longer than 256"
  head -c 100000 /dev/urandom | tr -d '\n' > "$dir/binary.log"
  expect_within 10 2 "$replay" "$dir/binary.log" "${c1[@]}" --out "$dir/rep_bin"
  # A run beyond cmpc-sim's limits is refused before anything is reserved, naming the key.
  expect_within 10 2 "$sil" --config "$cfg" --set run.duration=1e6 --out "$dir/sil_big"; names "run.duration"
  [ ! -e "$dir/sil_big" ] || fail "a refused run created its --out"
  expect_within 10 2 "$sil" --config "$cfg" --set gait.steps=1000000 --out "$dir/sil_steps"; names "gait.steps"
  expect_within 10 2 "$plant" --can vcan-none --config "$cfg" --duration 1e9 --out "$dir/plant_big"; names "duration"
  ;;
verdict)
  base_log
  r=("$replay" "$dir/base/bus.log" "${c1[@]}")
  expect 0 "${r[@]}" --out "$dir/rep_ok"
  for tol in nan -nan inf -1 -1e-9; do
    expect 2 "${r[@]}" --out "$dir/rep_tol" --tolerance "$tol"; names "tolerance"
  done
  # No frame at the firmware's base id: nothing of the log can be judged.
  expect 2 "${r[@]}" --out "$dir/rep_base" --set firmware.base_id=0x200; names "base id"
  # No setpoint of the controller in the log: nothing compared is not a pass.
  grep -v ' 120#' "$dir/base/bus.log" > "$dir/nosp.log"
  expect 1 "$replay" "$dir/nosp.log" "${c1[@]}" --out "$dir/rep_nosp"; names "nothing compared"
  # Timestamps running backwards: a bad log, named with its line.
  # (line 20 moved after line 60: the new line 60 is 0.04 s older than line 59)
  awk 'NR==20{held=$0; next} NR==60{print; print held; next} {print}' "$dir/base/bus.log" > "$dir/back.log"
  expect 2 "$replay" "$dir/back.log" "${c1[@]}" --out "$dir/rep_back"; names "backwards"; names ":60:"
  # A setpoint frame of the firmware's own that does not decode (its CRC byte changed; cut to 7
  # bytes) cannot be compared: a damaged log, counted and named (it used to be left out: exit 0).
  awk '/ 120#/ && ++n == 10 { i = index($0, "#"); c = substr($0, i + 1, 2);
       $0 = substr($0, 1, i) (c == "00" ? "01" : "00") substr($0, i + 3) } { print }' "$dir/base/bus.log" > "$dir/crc.log"
  expect 2 "$replay" "$dir/crc.log" "${c1[@]}" --out "$dir/rep_crc"; names "1 of the log's 130 setpoint frames"
  names "could not be decoded"; names "crc_mismatch"
  [ ! -e "$dir/rep_crc" ] || fail "a damaged log's replay wrote its --out"
  awk '/ 120#/ && ++n == 10 { $0 = substr($0, 1, length($0) - 2) } { print }' "$dir/base/bus.log" > "$dir/dlc.log"
  expect 2 "$replay" "$dir/dlc.log" "${c1[@]}" --out "$dir/rep_dlc"; names "could not be decoded"; names "wrong_dlc"
  # A remote frame at the setpoint's identifier carries no setpoint: not counted.
  awk 'NR == 30 { print; sub(/ vcan0 .*/, " vcan0 120#R") } { print }' "$dir/base/bus.log" > "$dir/rtr.log"
  expect 0 "$replay" "$dir/rtr.log" "${c1[@]}" --out "$dir/rep_rtr"
  ;;
failed_run)
  # 700 steps: the COM leaves RobotState's range (today +-32 m, velocity +-20 m/s; the ZMP's is
  # +-16 m), the state frames stop, the loop goes to its safe stop: not a success.
  expect_within 120 4 "$sil" --config "$cfg" --set gait.steps=700 --out "$dir/s700" --no-timing
  names "left what RobotState carries"; names "ComPosition +-32 m"
  grep -q "feasible at every tick" "$dir/out.txt" && fail "a run that left the protocol's range says feasible"
  grep -q "states entered: running > .*safe_stop" "$dir/out.txt" || fail "summary without the states: $(cat "$dir/out.txt")"
  grep -Eq "safe stops [1-9]" "$dir/out.txt" || fail "no safe stop in the summary"
  grep -Eq "frames the plant could not encode [1-9][0-9]* \(robot state [1-9]" "$dir/out.txt" || fail "no encode failures"
  # A normal run says what the loop did and is still feasible.
  expect 0 "$sil" "${c1[@]}" --out "$dir/ok" --no-timing
  grep -q "states entered: running; ticks waiting_for_state 0, standby 0, running 130" "$dir/out.txt" \
    || fail "normal run's states: $(cat "$dir/out.txt")"
  grep -q "c1 x: feasible at every tick" "$dir/out.txt" || fail "normal run's verdict"
  ;;
output)
  # A run of a few seconds (the long horizon, fine plant steps) to be interrupted or raced.
  slow=(--config "$cfg" --set controller.kind=c1 --set horizon.N=100 --set gait.steps=100 --set run.substeps=10000)
  # A non-empty --out is refused without --force; --force leaves no stale file of the last run.
  mkdir -p "$dir/o1" && echo note > "$dir/o1/notes.txt"
  expect 2 "$sil" "${c1[@]}" --out "$dir/o1" --no-timing; names "not empty"
  [ "$(ls "$dir/o1")" = notes.txt ] || fail "a refused run wrote into --out"
  expect 0 "$sil" "${c1[@]}" --out "$dir/o2" --no-timing
  [ -f "$dir/o2/sine_c1_x.csv" ] && [ -f "$dir/o2/bus.log" ] && [ -f "$dir/o2/.cmpc-files" ] || fail "files of a run"
  expect 0 "$sil" --config "$cfg" --set controller.kind=c1 --set scenario.kind=random --out "$dir/o2" --no-timing --force
  [ ! -e "$dir/o2/sine_c1_x.csv" ] || fail "stale sine_c1_x.csv left beside the new run's files"
  [ -f "$dir/o2/random_c1_x.csv" ] || fail "the new run's CSV"
  # Two runs at once into one directory: the second is refused (exit 3), the first completes.
  "$sil" "${slow[@]}" --out "$dir/o3" --no-timing > /dev/null 2>&1 &
  first=$!
  for _ in $(seq 100); do [ -e "$dir/o3/.cmpc-lock" ] && break; sleep 0.02; done
  expect 3 "$sil" "${c1[@]}" --out "$dir/o3" --no-timing --force; names "in use"
  wait $first; rc=$?
  [ $rc -eq 0 ] || [ $rc -eq 4 ] || fail "the first run exit $rc"
  # SIGINT: the run stops, exit 130, nothing of it written (no CSV, no bus.log, no temporary).
  "$sil" "${slow[@]}" --out "$dir/o4" --no-timing > /dev/null 2> "$dir/int.txt" &
  pid=$!
  for _ in $(seq 200); do ls "$dir/o4" 2>/dev/null | grep -q 'bus.log.tmp' && break; sleep 0.01; done
  sleep 0.2
  kill -INT $pid; wait $pid; rc=$?
  [ $rc -eq 130 ] || fail "SIGINT: exit $rc ($(cat "$dir/int.txt"))"
  left=$(ls -A "$dir/o4" | grep -v '^\.cmpc-lock$' || true)
  [ -z "$left" ] || fail "SIGINT left: $left"
  # cmpc-plant --out is claimed as cmpc-sil's, before the bus is opened (so testable without one):
  # a non-empty directory refused without --force, one in use refused (exit 3), and --force removes
  # the previous run's CSVs before the run (here the bus then fails: nothing stale is left).
  mkdir -p "$dir/p1" && echo note > "$dir/p1/notes.txt"
  expect 2 "$plant" --can vcan-none --config "$cfg" --out "$dir/p1"; names "not empty"
  [ "$(ls "$dir/p1")" = notes.txt ] || fail "a refused cmpc-plant wrote into --out"
  mkdir -p "$dir/p2"
  exec 9> "$dir/p2/.cmpc-lock" && flock -n 9 || fail "cannot lock $dir/p2 for the test"
  expect 3 "$plant" --can vcan-none --config "$cfg" --out "$dir/p2" --force; names "in use"
  exec 9>&-
  echo stale > "$dir/p1/sine_c1_x.csv"
  printf 'old_run.csv\n' > "$dir/p1/.cmpc-files" && echo old > "$dir/p1/old_run.csv"
  expect 3 "$plant" --can vcan-none --config "$cfg" --out "$dir/p1" --force; names "vcan-none"
  [ ! -e "$dir/p1/sine_c1_x.csv" ] && [ ! -e "$dir/p1/old_run.csv" ] || fail "cmpc-plant --force left a previous run's CSV"
  [ -f "$dir/p1/notes.txt" ] || fail "cmpc-plant --force removed a file no run wrote"
  # cmpc-can -o: a FIFO is written as a stream (still a FIFO after), a directory refused (3).
  mkfifo "$dir/fifo"
  cat "$dir/fifo" > "$dir/from_fifo.txt" &
  reader=$!
  expect 0 "$can" dbc -o "$dir/fifo"
  wait $reader
  [ -p "$dir/fifo" ] || fail "cmpc-can dbc -o FIFO replaced the FIFO"
  grep -q '^BO_ ' "$dir/from_fifo.txt" || fail "the DBC did not come through the FIFO"
  cat "$dir/fifo" > "$dir/from_fifo.log" &
  reader=$!
  expect 0 "$can" sample -o "$dir/fifo" --count 10
  wait $reader
  [ -p "$dir/fifo" ] || fail "cmpc-can sample -o FIFO replaced the FIFO"
  [ "$(wc -l < "$dir/from_fifo.log")" -gt 10 ] || fail "the sample log did not come through the FIFO"
  mkdir "$dir/adir"
  expect 3 "$can" sample -o "$dir/adir"; names "directory"
  expect 3 "$can" dbc -o "$dir/adir"; names "directory"
  [ -d "$dir/adir" ] || fail "cmpc-can -o DIR replaced it"
  expect 3 "$can" sample -o "$dir/missing/x.log"
  expect 0 "$can" sample -o /dev/null
  [ -c /dev/null ] || fail "/dev/null is no longer a device"
  ls "$dir" | grep -q '\.tmp' && fail "a temporary left: $(ls "$dir")"
  ;;
big_numbers)
  for kv in firmware.budget_us=1e300 firmware.budget_us=-1 firmware.budget_us=nan firmware.budget_us=inf \
            firmware.safe_after_stale_ms=1e300 firmware.safe_after_stale_ms=1e10 firmware.safe_after_stale_ms=-inf; do
    expect 2 "$sil" --config "$cfg" --set "$kv" --out "$dir/x"; names "${kv%%=*}"
    expect 2 "$replay" /dev/null --config "$cfg" --set "$kv" --out "$dir/x"; names "${kv%%=*}"
  done
  # Every firmware.* key of --set, refused by its parse or by the firmware's own check: the error
  # names the key as typed (fusion_band=1e308 and accel_limit=1e308 pass the parse and used to be
  # named by the firmware's accelerometers.fusion_band / accelerometers.limit).
  for kv in firmware.fusion_band=1e308 firmware.fusion_band=-1 firmware.accel_limit=1e308 firmware.accel_limit=0 \
            firmware.accel_sources=5 firmware.safe_after_stale_ms=-1 firmware.overrun_limit=2000000 \
            firmware.budget_us=4e9 firmware.base_id=0x7f0 firmware.start_enabled=maybe; do
    expect 2 "$sil" --config "$cfg" --set "$kv" --out "$dir/x"; names "${kv%%=*}:"
    expect 2 "$replay" /dev/null --config "$cfg" --set "$kv" --out "$dir/x"; names "${kv%%=*}:"
    expect 2 "$plant" --can vcan-none --config "$cfg" --set "$kv" --out "$dir/x"; names "${kv%%=*}:"
  done
  for v in 1e300 inf nan -1; do
    expect 2 "$fw" --can vcan-none --config "$nao" --duration "$v"; names "duration"
    expect 2 "$lockstep" --can vcan-none --config "$nao" --duration "$v"; names "duration"
    expect 2 "$plant" --can vcan-none --config "$cfg" --duration "$v" --out "$dir/x"; names "duration"
    expect 2 "$can" dbc --period-ms "$v"; names "period-ms"
    expect 2 "$can" monitor /dev/null --duration "$v"; names "duration"
  done
  ;;
exit_codes)
  # An unsupported horizon is a configuration error (2) in every tool, as in cmpc-fw.
  for kv in horizon.n=2 horizon.N=50; do
    expect 2 "$sil" --config "$cfg" --set controller.kind=c1 --set "$kv" --out "$dir/x"; names "${kv%%=*}"
    expect 2 "$replay" /dev/null --config "$cfg" --set controller.kind=c1 --set "$kv" --out "$dir/x"; names "${kv%%=*}"
    expect 2 "$plant" --can vcan-none --config "$cfg" --set controller.kind=c1 --set "$kv" --out "$dir/x"; names "${kv%%=*}"
  done
  mkdir -p "$dir/logdir"
  expect 2 "$can" decode "$dir/logdir"; names "directory"
  expect 2 "$can" monitor "$dir/logdir"; names "directory"
  expect 2 "$replay" "$dir/logdir" "${c1[@]}" --out "$dir/x"; names "directory"
  for seed in -1 1e30 18446744073709551616 1.5 0x " 1"; do
    expect 2 "$sil" "${c1[@]}" --fault-seed "$seed" --out "$dir/x"; names "fault-seed"
    expect 2 "$can" sample -o "$dir/s.log" --seed "$seed"; names "seed"
  done
  [ ! -e "$dir/s.log" ] || fail "a refused sample wrote its log"
  touch "$dir/afile"
  expect 2 "$replay" /dev/null "${c1[@]}" --out "$dir/afile"; names "not a directory"
  for kv in plant.noise=1e9 plant.noise=nan plant.noise=-1 plant.bias0=1e9 plant.bias3=-1e300 plant.bias1=inf; do
    expect 2 "$sil" "${c1[@]}" --set "$kv" --out "$dir/x"; names "${kv%%=*}"
  done
  [ ! -e "$dir/x" ] || fail "a refused run created its --out"
  # An interface name longer than the kernel allows (IFNAMSIZ - 1 = 15) says so.
  long=an_interface_name_too_long
  expect 3 "$fw" --can "$long" --config "$nao"; names "15 characters"
  expect 3 "$lockstep" --can "$long" --config "$nao"; names "15 characters"
  expect 3 "$plant" --can "$long" --config "$cfg" --out "$dir/p"; names "15 characters"
  expect 3 "$can" monitor --can "$long"; names "15 characters"
  ;;
*) fail "unknown class $class" ;;
esac
echo ok
