#!/bin/sh
# The aarch64 loop tick in instructions (run_vm_test.sh's hook in the arm64 VM under -icount
# shift=0, from cross_check.sh): the calibration loop, then cmpc-sil (aarch64: the firmware loop and
# the plant in lock-step over the in-memory bus) on the paper's sine and random runs with C1; its
# tick compute figures are the thread's CPU time, here instructions (1 ns each, 1 us bins).
# Inputs in $CMPC_HOOK_DIR: icount_calibration, cmpc-sil, config.toml. Output: $CMPC_OUT/icount.txt.
d=$CMPC_HOOK_DIR
out=$CMPC_OUT
rc=0
"$d/icount_calibration" >"$out/icount.txt" 2>&1 || rc=1
for s in sine random; do
  "$d/cmpc-sil" --config "$d/config.toml" --set scenario.kind=$s --set controller.kind=c1 --out "/tmp/sil-$s" \
    >"/tmp/sil-$s.txt" 2>&1 || rc=1
  sed "s/^/$s: /" "/tmp/sil-$s.txt" >>"$out/icount.txt"
done
sed 's/^/icount| /' "$out/icount.txt"
exit $rc
