#!/bin/sh
# The host-side loop on vcan, run by run_vm_test.sh inside the VM (BusyBox sh) or natively:
# cmpc-plant and the firmware loop (cmpc-fw-lockstep) as two processes on $CMPC_VCAN_IF, candump
# recording the bus. $CMPC_EMULATED is 1 in the VM. Inputs in $CMPC_HOOK_DIR: cmpc-fw-lockstep,
# cmpc-plant, the simulator's config (config.toml) and host_loop.args (one --set per line, the
# plant's), the firmware's config (fw.toml), host_loop.duration (the firmware's upper limit, s).
# Outputs in $CMPC_OUT: plant/ (simulator CSVs), bus.log (candump -L), fw.txt, plant.txt. Exit status 0 only when both processes exit 0 and the
# log holds frames.
# With CMPC_CAN_CONTROLLERS >= 2 (the VM's kvaser_pci cards on one QEMU can-bus) the loop runs as
# on a board: each link configured with iproute2 (bit rate 1 Mbit/s, restart-ms 100, txqueuelen
# 10), cmpc-fw-lockstep on can0 and cmpc-plant on can1, so every frame crosses two SJA1000s and their
# driver; candump records can0 (the firmware's side: its own frames are echoed by the driver once
# sent). Outputs then also links.txt (ip -details -statistics before and after, the driver bound to
# each link) and the drivers' frame counters are checked against the log.
d=$CMPC_HOOK_DIR
out=$CMPC_OUT
ifc=$CMPC_VCAN_IF
fw_if=$ifc
plant_if=$ifc
ip=${CMPC_IP:-ip}  # iproute2's (BusyBox's cannot configure a CAN link)
if [ "${CMPC_CAN_CONTROLLERS:-0}" -ge 2 ]; then
  fw_if=can0
  plant_if=can1
  for l in can0 can1; do
    $ip link set "$l" type can bitrate 1000000 restart-ms 100 || { echo "host-loop: ip link set $l type can failed"; exit 1; }
    $ip link set "$l" txqueuelen 10 && $ip link set "$l" up || { echo "host-loop: cannot bring $l up"; exit 1; }
    echo "$l: driver $(basename "$(readlink /sys/class/net/$l/device/driver)")" >>"$out/links.txt"
  done
  $ip -details -statistics link show can0 >>"$out/links.txt" 2>&1
  $ip -details -statistics link show can1 >>"$out/links.txt" 2>&1
fi
echo "host-loop: firmware on $fw_if, plant on $plant_if"
ifc=$fw_if
duration=$(cat "$d/host_loop.duration")
sets=""
while IFS= read -r kv; do [ -n "$kv" ] && sets="$sets --set $kv"; done <"$d/host_loop.args"
mkdir -p "$out/plant"
if [ "${CMPC_EMULATED:-0}" = 1 ]; then
  echo "host-loop: under emulation (QEMU TCG, one vCPU): the timing figures below are not performance figures"
else
  echo "host-loop: native run: timing figures of this machine as loaded now, without --rt"
fi

candump -L -r 4194304 "$ifc" >"$out/bus.log" 2>"$out/candump.err" &
cpid=$!
sleep 1
# Lock-step over the real bus (cmpc-plant --lockstep, cmpc-fw-lockstep): the plant starts tick 0
# once the firmware's first status frame is on the bus, publishes each period at 100 Hz and steps
# on the firmware's status for it; the firmware releases each tick on the plant's burst. Both count
# the same ticks however long a tick takes under emulation. The plant first, so that it is
# listening when the firmware's first status comes; the firmware is stopped (SIGINT) once the
# plant has run its scenario, and prints its summary.
# shellcheck disable=SC2086
"$d/cmpc-plant" --can "$plant_if" --config "$d/config.toml" $sets --out "$out/plant" --lockstep >"$out/plant.txt" 2>&1 &
ppid=$!
sleep 0.5
# shellcheck disable=SC2086
"$d/cmpc-fw-lockstep" --can "$fw_if" --config "$d/fw.toml" --duration "$duration" >"$out/fw.txt" 2>&1 &
fpid=$!
wait $ppid
prc=$?
kill -INT $fpid 2>/dev/null
wait $fpid
frc=$?
sleep 0.2
kill -INT $cpid
wait $cpid
sed 's/^/host-loop: cmpc-plant| /' "$out/plant.txt"
sed 's/^/host-loop: cmpc-fw-lockstep| /' "$out/fw.txt"
frames=$(wc -l <"$out/bus.log")
echo "host-loop: cmpc-plant exit $prc, cmpc-fw-lockstep exit $frc, candump recorded $frames frames"
links_ok=0
if [ "${CMPC_CAN_CONTROLLERS:-0}" -ge 2 ]; then
  echo "---- after the run" >>"$out/links.txt"
  $ip -details -statistics link show can0 >>"$out/links.txt" 2>&1
  $ip -details -statistics link show can1 >>"$out/links.txt" 2>&1
  sed 's/^/host-loop: links| /' "$out/links.txt"
  # Every frame of the log crossed the controllers: can0 sent the firmware's and received the
  # plant's, can1 the other way round (the drivers' own counters).
  tx0=$(cat /sys/class/net/can0/statistics/tx_packets) rx0=$(cat /sys/class/net/can0/statistics/rx_packets)
  tx1=$(cat /sys/class/net/can1/statistics/tx_packets) rx1=$(cat /sys/class/net/can1/statistics/rx_packets)
  echo "host-loop: drivers: can0 tx $tx0 rx $rx0, can1 tx $tx1 rx $rx1; log $frames frames"
  [ "$tx0" -eq "$rx1" ] && [ "$tx1" -eq "$rx0" ] && [ $((tx0 + rx0)) -eq "$frames" ] && [ "$tx0" -gt 0 ] && [ "$tx1" -gt 0 ] || links_ok=1
  [ $links_ok -eq 0 ] || echo "host-loop: the drivers' frame counters do not match the log"
fi
[ "$prc" -eq 0 ] && [ "$frc" -eq 0 ] && [ "$frames" -gt 0 ] && [ $links_ok -eq 0 ]
