#!/usr/bin/env bash
# cmpc-fw's configuration file as a careless user meets it: every required key left out of the file
# is named with the file (exit 2, one line); a value of the wrong type, out of range or unknown is
# named; a TOML syntax error gives its line; --print-config prints every key and reads back to the
# same text; cmpc-sil --fw-config runs the printed file and refuses one that disagrees with the
# simulator's horizon; --help-config lists every key the printed file has.
# Usage: fw_config_cli_test.sh <cmpc-fw> <robot-nao.toml> <cmpc-sil> <paper.toml>
set -u
fw=$1 robot=$2 sil=$3 paper=$4
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
. "$(dirname "$0")/cli_expect.sh"

# Each bound left out of a copy of the file: no defaults.
for axis in x y; do
  for key in a_min a_max j_min j_max; do
    awk -v sec="[bounds.$axis]" -v key="$key" '
      /^\[/ { in_sec = ($0 == sec) }
      !(in_sec && $1 == key) { print }' "$robot" > "$dir/cut.toml"
    expect 2 "$fw" --config "$dir/cut.toml" --print-config
    names "$dir/cut.toml: bounds.$axis.$key: missing"
  done
done

# Wrong values, each named (in the file and with --set).
sed 's/^heartbeat_timeout_ms = 100.0/heartbeat_timeout_ms = -5/' "$robot" > "$dir/bad.toml"
expect 2 "$fw" --config "$dir/bad.toml" --print-config
names "$dir/bad.toml: safety.heartbeat_timeout_ms"
printf '[safety]\nheartbeat_timeout_ms = 100\nfrobnicate = 1\n' > "$dir/unknown.toml"
expect 2 "$fw" --config "$dir/unknown.toml" --print-config
names "safety.frobnicate: unknown key"
printf '[bounds.x]\na_min = -0.1\na_max = \n' > "$dir/syntax.toml"
expect 2 "$fw" --config "$dir/syntax.toml" --print-config
names "line 3"
for kv in "bounds.x.a_max=-0.2:bounds.x.a_max" "robot.com_height=0:robot.com_height" "horizon.tail=\"loose\":horizon.tail" \
          "accelerometers.count=5:accelerometers.count" "bus.bitrate=2000000:bus.bitrate" "safety.zmp_slew=inf:safety.zmp_slew" \
          "realtime.cpu=-3:realtime.cpu" "horizon.T_c=true:horizon.T_c" "bounds.z.a_min=1:bounds.z.a_min"; do
  expect 2 "$fw" --config "$robot" --set "${kv%%:*}" --print-config
  names "${kv##*:}"
done

# --print-config: every key, and the printed file reads back to the same text.
expect 0 "$fw" --config "$robot" --print-config
cp "$dir/out.txt" "$dir/a.toml"
expect 0 "$fw" --config "$dir/a.toml" --print-config
cmp -s "$dir/a.toml" "$dir/out.txt" || fail "--print-config of the printed file differs: $(diff "$dir/a.toml" "$dir/out.txt" | head -5)"
expect 0 "$fw" --help-config
keys=$(wc -l < "$dir/out.txt")
printed=$(grep -c '^[a-z_A-Z]* = ' "$dir/a.toml")
[ "$keys" -eq "$printed" ] || fail "--help-config lists $keys keys, --print-config prints $printed"
grep -q '^# period T_c / N = 10 ms' "$dir/a.toml" || fail "the printed file does not state the period"
grep -q '^start_enabled = false' "$dir/a.toml" || fail "the example robot must start disabled"

# The tools translate into it or read it: cmpc-sil with the printed file (the rig enables itself).
expect 0 "$fw" --config "$robot" --set safety.start_enabled=true --print-config
cp "$dir/out.txt" "$dir/rig.toml"
expect 0 "$sil" --config "$paper" --set scenario.kind=sine --fw-config "$dir/rig.toml" --out "$dir/sil" --no-timing
grep -q "c1 x: feasible at every tick" "$dir/out.txt" || fail "cmpc-sil with the robot's bounds: $(cat "$dir/out.txt")"
expect 2 "$sil" --config "$paper" --set horizon.N=20 --fw-config "$dir/rig.toml" --out "$dir/sil2"
names "horizon.N"
expect 2 "$sil" --config "$paper" --fw-config "$dir/rig.toml" --set firmware.overrun_limit=1 --out "$dir/sil3"
names "firmware.overrun_limit"
echo ok
