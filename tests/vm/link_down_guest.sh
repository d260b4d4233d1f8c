#!/bin/sh
# The loop on a real controller whose link goes down and comes back (run_vm_test.sh's hook, in the
# VM with two kvaser_pci cards): cmpc-plant on can1 and cmpc-fw --rt on can0 run free on their clocks
# (not lock-step: a dead link must not stop the firmware's clock); 1.5 s in, `ip link set can0
# down` for 0.6 s, then up again. Inputs in $CMPC_HOOK_DIR: cmpc-fw, cmpc-plant, config.toml and
# host_loop.args (the plant's file and --set keys, one per line), fw.toml (the firmware's file). Outputs in $CMPC_OUT: fw.txt, plant.txt,
# can1.log (candump -L of the plant's side), events.txt (CLOCK_MONOTONIC-free: uptime stamps).
# Exit status 0 when both processes ended normally; the checks are the host's (CMakeLists.txt).
d=$CMPC_HOOK_DIR
out=$CMPC_OUT
ip=${CMPC_IP:-ip}
sets=""
while IFS= read -r kv; do [ -n "$kv" ] && sets="$sets --set $kv"; done <"$d/host_loop.args"
for l in can0 can1; do
  $ip link set "$l" type can bitrate 1000000 restart-ms 100 && $ip link set "$l" txqueuelen 10 &&
    $ip link set "$l" up || { echo "link-down: cannot configure $l"; exit 1; }
done
stamp() { echo "$(cut -d' ' -f1 /proc/uptime) $*" >>"$out/events.txt"; }
candump -L -r 4194304 can1 >"$out/can1.log" 2>"$out/candump.err" &
cpid=$!
sleep 0.5
# shellcheck disable=SC2086
"$d/cmpc-plant" --can can1 --config "$d/config.toml" $sets --out "$out/plant" >"$out/plant.txt" 2>&1 &
ppid=$!
# shellcheck disable=SC2086
# --rt: SCHED_FIFO at realtime.priority, memory locked, the stack prefaulted (as root: applied).
"$d/cmpc-fw" --can can0 --config "$d/fw.toml" --duration 4 --rt >"$out/fw.txt" 2>&1 &
fpid=$!
stamp start
sleep 1.5
stamp down
$ip link set can0 down || echo "link-down: ip link set can0 down failed"
sleep 0.6
$ip link set can0 up || echo "link-down: ip link set can0 up failed"
stamp up
wait $fpid
frc=$?
stamp fw-exit
kill -INT $ppid 2>/dev/null
wait $ppid
prc=$?
sleep 0.2
kill -INT $cpid
wait $cpid
sed 's/^/link-down: cmpc-fw| /' "$out/fw.txt"
sed 's/^/link-down: cmpc-plant| /' "$out/plant.txt"
sed 's/^/link-down: events| /' "$out/events.txt"
echo "link-down: cmpc-fw exit $frc, cmpc-plant exit $prc, can1 log $(wc -l <"$out/can1.log") frames"
[ "$frc" -eq 0 ]
