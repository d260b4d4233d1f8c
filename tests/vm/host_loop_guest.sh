#!/bin/sh
# The host-side loop on vcan, run by run_vm_test.sh inside the VM (BusyBox sh) or natively:
# cmpc-plant and the firmware loop (cmpc-fw-lockstep) as two processes on $CMPC_VCAN_IF, candump
# recording the bus. $CMPC_EMULATED is 1 in the VM. Inputs in $CMPC_HOOK_DIR: cmpc-fw-lockstep,
# cmpc-plant, the simulator's config (config.toml) and host_loop.args (one --set per line, the
# plant's), the firmware's config (fw.toml), host_loop.duration (the firmware's upper limit, s).
# Outputs in $CMPC_OUT: plant/ (simulator CSVs), bus.log (candump -L), fw.txt, plant.txt. Exit status 0 only when both processes exit 0 and the
# log holds frames.
d=$CMPC_HOOK_DIR
out=$CMPC_OUT
ifc=$CMPC_VCAN_IF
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
"$d/cmpc-plant" --can "$ifc" --config "$d/config.toml" $sets --out "$out/plant" --lockstep >"$out/plant.txt" 2>&1 &
ppid=$!
sleep 0.5
# shellcheck disable=SC2086
"$d/cmpc-fw-lockstep" --can "$ifc" --config "$d/fw.toml" --duration "$duration" >"$out/fw.txt" 2>&1 &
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
[ "$prc" -eq 0 ] && [ "$frc" -eq 0 ] && [ "$frames" -gt 0 ]
