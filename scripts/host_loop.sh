#!/usr/bin/env bash
# The host-side loop on a Linux machine with (virtual) CAN: cmpc-plant and the firmware (cmpc-fw,
# or with --lockstep cmpc-fw-lockstep) as two processes on one interface, candump recording the
# bus, then the run's figures.
#
# Usage: scripts/host_loop.sh [--can IFACE] [--build DIR] [--out DIR] [--config FILE]
#                             [--fw-config FILE] [--duration S] [--lockstep]
#                             [--set section.key=value ...] [--fw-set key=value ...]
# --config: the simulator's file for the plant (default config/paper.toml); --fw-config: the
#   firmware's (default config/robot-nao.toml), with --fw-set keys over it (default
#   safety.start_enabled=true: the plant node is no supervisor; never on a robot).
# --duration caps the firmware's run (default 60 s); it normally stops when the plant is done.
# --lockstep: the plant steps on the firmware's status frames and the firmware ticks on the plant's
#   frames (both count the same ticks on a slow or loaded machine; the run then matches cmpc-sil's
#   and cmpc-replay --lockstep reproduces it). Without it both run free on their own clocks.
# Defaults: --can vcan0, --build build/host-release, --out results/host_loop,
#           scenario.kind=sine, controller.kind=c1 (override with --set, e.g. --set
#           scenario.kind=random; a C2 run needs --fw-set controller.kind=c2 too). A planner
#           scenario (--set planner.scenario=turn: cmpc-plant's planner node sends the footsteps)
#           needs --fw-set gait.source=planner too (with --lockstep its plans and answers are
#           cmpc-sil's; tests/vm's vm_vcan_host_loop_planner runs that rig in a VM).
# Set up vcan once (root):  modprobe vcan; ip link add dev vcan0 type vcan; ip link set up vcan0
# Watch it meanwhile:       candump -t d vcan0    or    cansniffer -c vcan0
# Decode the log:          tests/vm/decode_log_canmatrix.py --dbc hal/protocol/cmpc.dbc --log OUT/bus.log --csv OUT/bus.csv
# Exit status: 0 run done; 1 a process failed; 2 bad usage or missing binary; 3 no CAN here.
set -uo pipefail
cd "$(dirname "$0")/.."
can=vcan0 build=build/host-release out=results/host_loop config=config/paper.toml fw_config=config/robot-nao.toml
duration=60 lockstep=()
sets=(scenario.kind=sine controller.kind=c1)
fw_sets=(safety.start_enabled=true)
while [ $# -gt 0 ]; do
  case "$1" in
    --can) can=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --fw-config) fw_config=$2; shift 2 ;;
    --fw-set) fw_sets+=("$2"); shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --set) sets+=("$2"); shift 2 ;;
    --lockstep) lockstep=(--lockstep); shift ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "host_loop: unknown argument '$1' (see --help)"; exit 2 ;;
  esac
done

if ! /usr/bin/python3 -c 'import socket; socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)' 2>/dev/null; then
  echo "host_loop: this kernel has no CAN support (socket(AF_CAN) fails), so there is no vcan here."
  echo "host_loop: run the same loop in the test VM instead: ctest --preset host-release -R vm_vcan_host_loop"
  echo "host_loop: (tests/vm/run_host_loop_test.sh boots Debian's kernel under QEMU; artifacts in build/host-release/artifacts/host_loop)"
  exit 3
fi
if ! ip link show "$can" >/dev/null 2>&1; then
  echo "host_loop: no interface '$can'. Create it (root): modprobe vcan; ip link add dev $can type vcan; ip link set up $can"
  exit 3
fi
ip link show "$can" | head -n 1 | grep -q '[<,]UP[,>]' || { echo "host_loop: '$can' is down: ip link set up $can"; exit 3; }
command -v candump >/dev/null || { echo "host_loop: candump not found (Debian package can-utils)"; exit 2; }
[ -f "$config" ] || { echo "host_loop: no config file '$config'"; exit 2; }
[ -f "$fw_config" ] || { echo "host_loop: no firmware config file '$fw_config'"; exit 2; }
find_bin() { find "$build" -type f -name "$1" -perm -u+x 2>/dev/null | head -n 1; }
fw=$(find_bin cmpc-fw) fw_lockstep=$(find_bin cmpc-fw-lockstep) plant=$(find_bin cmpc-plant)
[ -n "$fw" ] && [ -n "$fw_lockstep" ] && [ -n "$plant" ] || {
  echo "host_loop: cmpc-fw/cmpc-fw-lockstep/cmpc-plant not found under '$build' (build: cmake --preset host-release && cmake --build --preset host-release)"
  exit 2
}

set_args=()
for kv in "${sets[@]}"; do set_args+=(--set "$kv"); done
fw_set_args=()
for kv in "${fw_sets[@]}"; do fw_set_args+=(--set "$kv"); done
rm -rf "$out" && mkdir -p "$out/plant" || { echo "host_loop: cannot create '$out'"; exit 2; }
# The firmware's configuration as it will run (every key, units): both firmware runners read it.
"$fw" --config "$fw_config" "${fw_set_args[@]}" --print-config >"$out/fw.toml" ||
  { echo "host_loop: the firmware refused $fw_config (above)"; exit 2; }
candump -L "$can" >"$out/bus.log" &
cpid=$!
sleep 0.5
# The plant first (its first period starts the scenario; in lock-step it waits for the firmware's
# first status frame), the firmware right after; the firmware stops (SIGINT, then its summary
# line) once the plant has run the scenario.
"$plant" --can "$can" --config "$config" "${set_args[@]}" --out "$out/plant" "${lockstep[@]+"${lockstep[@]}"}" >"$out/plant.txt" 2>&1 &
ppid=$!
[ ${#lockstep[@]} -eq 0 ] || sleep 0.5
runner=$fw
[ ${#lockstep[@]} -eq 0 ] || runner=$fw_lockstep
"$runner" --can "$can" --config "$out/fw.toml" --duration "$duration" >"$out/fw.txt" 2>&1 &
fpid=$!
wait "$ppid"
prc=$?
kill -INT "$fpid" 2>/dev/null
wait "$fpid"
frc=$?
sleep 0.2
kill -INT "$cpid" 2>/dev/null
wait "$cpid" 2>/dev/null
echo "host_loop: firmware: $(tail -n 1 "$out/fw.txt")"
echo "host_loop: plant: $(tail -n 1 "$out/plant.txt")"
echo "host_loop: bus log $out/bus.log ($(wc -l <"$out/bus.log") frames; onto the bus again: canplayer -I $out/bus.log;"\
     "through the controller offline: cmpc-replay $out/bus.log ${lockstep[*]+${lockstep[*]}} --config $config ${set_args[*]} --fw-config $out/fw.toml --out $out/replay)"
[ "$prc" -eq 0 ] || { echo "host_loop: cmpc-plant failed (exit $prc): $(tail -n 1 "$out/plant.txt")"; exit 1; }
[ "$frc" -eq 0 ] || { echo "host_loop: $(basename "$runner") failed (exit $frc): $(tail -n 1 "$out/fw.txt")"; exit 1; }
if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  /usr/bin/python3 scripts/plots/make_figures.py --runs "$out/plant" --out "$out/figures" >"$out/figures.txt" 2>&1 &&
    echo "host_loop: figures in $out/figures" || echo "host_loop: figures failed: $(tail -n 1 "$out/figures.txt")"
fi
echo "host_loop: CSVs in $out/plant"
