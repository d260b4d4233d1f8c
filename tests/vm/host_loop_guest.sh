#!/bin/sh
# The host-side loop on vcan, run by run_vm_test.sh inside the VM (BusyBox sh) or natively:
# cmpc-plant and cmpc-fw as two processes on $CMPC_VCAN_IF, candump recording the bus.
# Inputs in $CMPC_HOOK_DIR: cmpc-fw, cmpc-plant, the config (config.toml) and host_loop.args (one
# --set per line, shared by both processes). Outputs in $CMPC_OUT: plant/ (simulator CSVs),
# bus.log (candump -L), fw.txt, plant.txt. Exit status 0 only when both processes exit 0 and the
# log holds frames.
d=$CMPC_HOOK_DIR
out=$CMPC_OUT
ifc=$CMPC_VCAN_IF
duration=$(cat "$d/host_loop.duration")
sets=""
while IFS= read -r kv; do [ -n "$kv" ] && sets="$sets --set $kv"; done <"$d/host_loop.args"
mkdir -p "$out/plant"
echo "host-loop: timing figures under emulation (TCG) are not performance figures"

candump -L -r 4194304 "$ifc" >"$out/bus.log" 2>"$out/candump.err" &
cpid=$!
sleep 1
# The firmware first, so that it waits for the plant's first state; the plant drives the scenario.
# shellcheck disable=SC2086
"$d/cmpc-fw" --can "$ifc" --config "$d/config.toml" $sets --duration "$duration" >"$out/fw.txt" 2>&1 &
fpid=$!
sleep 0.5
# shellcheck disable=SC2086
"$d/cmpc-plant" --can "$ifc" --config "$d/config.toml" $sets --out "$out/plant" >"$out/plant.txt" 2>&1
prc=$?
wait $fpid
frc=$?
sleep 0.2
kill -INT $cpid
wait $cpid
sed 's/^/host-loop: cmpc-plant| /' "$out/plant.txt"
sed 's/^/host-loop: cmpc-fw| /' "$out/fw.txt"
frames=$(wc -l <"$out/bus.log")
echo "host-loop: cmpc-plant exit $prc, cmpc-fw exit $frc, candump recorded $frames frames"
[ "$prc" -eq 0 ] && [ "$frc" -eq 0 ] && [ "$frames" -gt 0 ]
