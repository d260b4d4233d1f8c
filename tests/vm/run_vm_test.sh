#!/usr/bin/env bash
# Runs test binaries on a real Linux CAN stack with a vcan0 interface, and exits 0 only when they
# all pass. Native when this machine's kernel has CAN and vcan0 exists or can be created (and we may
# change its flags: root); otherwise in a QEMU VM booting Debian's own kernel with an initramfs of
# static BusyBox, the CAN modules, candump, iproute2's ip and the test binaries.
#
# Usage: run_vm_test.sh --cache DIR --work DIR [--timeout SECONDS] --test BIN [--test BIN ...]
#                       [--hook SCRIPT [--hook-file FILE ...]] [--artifacts DIR]
#                       [--arch amd64|arm64] [--can-controllers N] [--test-args 'ARGS'] [--icount]
#   --cache      kernel + modules cache, one subdirectory per resolved kernel package name
#   --work       scratch directory (initramfs tree, console log)
#   --timeout    hard limit on the VM's run (default 150 s)
#   --hook       a shell script run inside the guest (or natively) after the tests, with /out as
#                its output directory (native: $CMPC_OUT); its exit status joins the result
#   --hook-file  files the hook needs, copied next to it (/hook/ in the guest, $CMPC_HOOK_DIR)
#   --artifacts  where the hook's /out comes back to (tar over the VM's second serial port)
#   --memory     guest RAM in MiB (default 256; sanitised host-loop binaries need more)
#   --arch       the guest: amd64 (qemu-system-x86_64, the default) or arm64 (qemu-system-aarch64
#                -M virt -cpu cortex-a53, Debian's arm64 kernel, BusyBox, can-utils and iproute2
#                of Debian's arm64 packages: the emulated controller board). Binaries must be of
#                the guest's architecture; arm64 ones may be dynamic (their libraries come along).
#   --can-controllers N  N Kvaser PCI cards (SJA1000 behind a PLX bridge, QEMU's kvaser_pci) on one
#                QEMU can-bus; the guest loads sja1000 and kvaser_pci and waits for can0..canN-1
#                (left down: the tests configure bit rate, restart-ms and txqueuelen with ip). Always
#                in the VM: no machine's own controllers are touched.
#   --test-args  arguments for every test binary after -v (e.g. "-g CanQueueFull": one CppUTest group)
#   --icount     QEMU's -icount shift=0: the guest's clocks advance 1 ns per instruction executed, so
#                its time and CPU-time readings count instructions (how cross_check.sh measures the
#                aarch64 tick; slower to run)
# Environment: CMPC_VM_PATH=vm forces the VM even on a machine with CAN.
# In the guest the tests and the hook see CMPC_VCAN_IF=vcan0, CMPC_VM_GUEST=1, CMPC_VM_ARCH and
# CMPC_CAN_CONTROLLERS (the hook also CMPC_EMULATED=1).
# Every failure (missing tool or package, boot, module load, timeout) is one line "vm-test: FAIL:
# ..." and exit status 1; success prints "vm-test: PASS". When Debian's kernel (or, for arm64, its
# user-land packages) cannot be fetched and is not cached, one line "vm-test: SKIP: ..." and exit
# status 77 (CTest's SKIP_RETURN_CODE: a skip, never a pass).
set -uo pipefail

t_start=${EPOCHREALTIME}
cache="" work="" timeout_s=150 artifacts="" hook="" memory_mb=256 arch=amd64 controllers=0 test_args="" icount=0
tests=() hook_files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --cache) cache=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --test) tests+=("$2"); shift 2 ;;
    --hook) hook=$2; shift 2 ;;
    --hook-file) hook_files+=("$2"); shift 2 ;;
    --artifacts) artifacts=$2; shift 2 ;;
    --memory) memory_mb=$2; shift 2 ;;
    --arch) arch=$2; shift 2 ;;
    --can-controllers) controllers=$2; shift 2 ;;
    --test-args) test_args=$2; shift 2 ;;
    --icount) icount=1; shift ;;
    *) echo "vm-test: FAIL: unknown argument '$1'"; exit 1 ;;
  esac
done

fail() { echo "vm-test: FAIL: $*"; exit 1; }
skip() { echo "vm-test: SKIP: $*"; exit 77; }
elapsed() { awk -v a="$1" -v b="${EPOCHREALTIME}" 'BEGIN { printf "%.1f", b - a }'; }
# No `grep -q` after a pipe: under pipefail its early exit would fail the writer with SIGPIPE.
is_static() { ! readelf -l "$1" 2>/dev/null | grep 'Requesting program interpreter' >/dev/null; }

[ -n "$cache" ] && [ -n "$work" ] || fail "--cache and --work are required"
[ ${#tests[@]} -gt 0 ] || [ -n "$hook" ] || fail "nothing to run: no --test binary and no --hook"
for t in "${tests[@]+"${tests[@]}"}"; do [ -x "$t" ] || fail "test binary '$t' missing or not executable (build it first)"; done
[ -z "$hook" ] || [ -r "$hook" ] || fail "hook script '$hook' not readable"
for f in "${hook_files[@]+"${hook_files[@]}"}"; do [ -e "$f" ] || fail "hook file '$f' missing (build it first)"; done
# Absolute: the initramfs is packed from inside its tree.
work=$(realpath -m "$work") cache=$(realpath -m "$cache")
[ -z "$artifacts" ] || artifacts=$(realpath -m "$artifacts")
case "$arch" in amd64|arm64) ;; *) fail "--arch '$arch': amd64 or arm64" ;; esac
case "$controllers" in ''|*[!0-9]*) fail "--can-controllers '$controllers': a number" ;; esac
[ "$controllers" -le 4 ] || fail "--can-controllers $controllers: at most 4"
mkdir -p "$work" || fail "cannot create work directory '$work'"
[ -n "$artifacts" ] && { rm -rf "$artifacts"; mkdir -p "$artifacts" || fail "cannot create '$artifacts'"; }

# ---------------------------------------------------------------- native path
native_reason() {
  if ! /usr/bin/python3 -c 'import socket; socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)' 2>/dev/null; then
    echo "this kernel has no CAN (socket(AF_CAN) fails)"; return 1
  fi
  [ "$(id -u)" -eq 0 ] || { echo "not root: the tests must take vcan0 down and up"; return 1; }
  if ! ip link show vcan0 >/dev/null 2>&1; then
    modprobe vcan 2>/dev/null
    ip link add dev vcan0 type vcan 2>/dev/null || { echo "vcan0 absent and cannot be created"; return 1; }
  fi
  ip link set vcan0 up 2>/dev/null || { echo "cannot bring vcan0 up"; return 1; }
  return 0
}

# The guest's architecture and controllers are the VM's: only an amd64 vcan run may go native.
if [ "$arch" = amd64 ] && [ "$controllers" -eq 0 ] && [ "$icount" -eq 0 ] && [ "${CMPC_VM_PATH:-}" != "vm" ] &&
   reason=$(native_reason); then
  echo "vm-test: path: native (this kernel has CAN; using vcan0)"
  rc=0
  for t in "${tests[@]+"${tests[@]}"}"; do
    # shellcheck disable=SC2086
    CMPC_VCAN_IF=vcan0 "$t" -v $test_args || rc=1
  done
  if [ -n "$hook" ]; then
    out=${artifacts:-$work/out}; mkdir -p "$out"
    hd=$work/hook
    rm -rf "$hd" && mkdir -p "$hd" && cp "$hook" "$hd/hook.sh" || fail "cannot stage the hook in '$hd'"
    for f in "${hook_files[@]+"${hook_files[@]}"}"; do cp -r "$f" "$hd/"; done
    CMPC_VCAN_IF=vcan0 CMPC_OUT="$out" CMPC_HOOK_DIR="$hd" sh "$hd/hook.sh" || rc=1
  fi
  echo "vm-test: wall time $(elapsed "$t_start") s (native)"
  [ $rc -eq 0 ] && { echo "vm-test: PASS"; exit 0; }
  fail "a test failed natively (exit status above)"
fi
reason=${reason:-}
[ "${CMPC_VM_PATH:-}" = "vm" ] && reason="CMPC_VM_PATH=vm"
[ "$arch" = amd64 ] || reason="the $arch board"
[ "$controllers" -eq 0 ] || reason="${reason:+$reason; }$controllers emulated CAN controllers"
echo "vm-test: path: QEMU VM, $arch ($reason)"

# ---------------------------------------------------------------- tools
need() { command -v "$1" >/dev/null 2>&1 || fail "'$1' not found (Debian package $2; scripts/setup.sh installs it)"; }
if [ "$arch" = amd64 ]; then
  qemu=qemu-system-x86_64 console=ttyS0 triplet=x86_64-linux-gnu
  need qemu-system-x86_64 qemu-system-x86
else
  qemu=qemu-system-aarch64 console=ttyAMA0 triplet=aarch64-linux-gnu
  need qemu-system-aarch64 qemu-system-arm
fi
need cpio cpio
need xz xz-utils
need gzip gzip
need dpkg-deb dpkg
need apt-cache apt
need readelf binutils
need timeout coreutils
# ---------------------------------------------------------------- kernel package
# The CAN modules, in load order; sja1000 and kvaser_pci only with controllers, and the token
# bucket qdisc with them (tests give a link the transmit time QEMU's controllers do not take).
modules=(can can-raw can-dev vcan)
[ "$controllers" -gt 0 ] && modules+=(sja1000 kvaser_pci sch_tbf)
module_path() {
  case "$1" in
    can|can-raw) echo "kernel/net/can/$1.ko" ;;
    can-dev) echo "kernel/drivers/net/can/dev/can-dev.ko" ;;
    vcan) echo "kernel/drivers/net/can/vcan.ko" ;;
    sja1000|kvaser_pci) echo "kernel/drivers/net/can/sja1000/$1.ko" ;;
    sch_tbf) echo "kernel/net/sched/sch_tbf.ko" ;;
  esac
}
pkg=$(apt-cache depends "linux-image-$arch" 2>/dev/null | awk '/Depends: linux-image-[0-9]/ { print $2; exit }')
pkg=${pkg%:*}
[ -n "$pkg" ] || skip "cannot resolve linux-image-$arch's kernel package with apt-cache (run apt-get update)"
# v3: every CAN module of the package and sch_tbf are kept (v1 held only the vcan ones).
kdir=$cache/$pkg.can-v3
mkdir -p "$cache" || fail "cannot create cache directory '$cache'"
# One filler at a time: two builds sharing a cache must not download into the same place.
exec 9>"$cache/.lock" && flock -w 300 9 || fail "cannot lock '$cache/.lock'"
if [ -f "$kdir/complete" ]; then
  echo "vm-test: kernel $pkg from cache ($kdir)"
else
  echo "vm-test: fetching $pkg (not in $cache)"
  rm -rf "$kdir.partial" && mkdir -p "$kdir.partial/modules" || fail "cannot create '$kdir.partial'"
  t_dl=${EPOCHREALTIME}
  dl_pkg=$pkg
  [ "$arch" = "$(dpkg --print-architecture)" ] || dl_pkg=$pkg:$arch
  (cd "$kdir.partial" && apt-get download "$dl_pkg" >download.log 2>&1) ||
    skip "apt-get download $dl_pkg failed: $(tail -n 1 "$kdir.partial/download.log")"
  deb=$(ls "$kdir.partial"/*.deb 2>/dev/null | head -n 1)
  [ -n "$deb" ] || skip "apt-get download $dl_pkg left no .deb"
  echo "vm-test: downloaded $(du -m "$deb" | cut -f1) MB in $(elapsed "$t_dl") s"
  t_x=${EPOCHREALTIME}
  x="$kdir.partial/x"
  mkdir -p "$x"
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$x" --wildcards './boot/vmlinuz-*' \
    '*/kernel/net/can/*' '*/kernel/drivers/net/can/*' '*/kernel/net/sched/sch_tbf.ko*' 2>"$kdir.partial/tar.log" ||
    fail "extracting kernel and CAN modules from $deb failed: $(head -n 1 "$kdir.partial/tar.log")"
  vmlinuz=$(ls "$x"/boot/vmlinuz-* 2>/dev/null | head -n 1)
  [ -n "$vmlinuz" ] || fail "no /boot/vmlinuz-* in $pkg"
  cp "$vmlinuz" "$kdir.partial/vmlinuz"
  for m in can can-raw can-dev vcan sja1000 kvaser_pci sch_tbf; do
    f=$(ls "$x"/lib/modules/*/"$(module_path "$m")"* 2>/dev/null | head -n 1)
    [ -n "$f" ] || fail "module $m ($(module_path "$m")) not found in $pkg"
    case "$f" in
      *.ko) cp "$f" "$kdir.partial/modules/$m.ko" ;;
      *.ko.xz) xz -dc "$f" >"$kdir.partial/modules/$m.ko" || fail "cannot decompress $f" ;;
      *.ko.zst) need zstd zstd; zstd -qdc "$f" >"$kdir.partial/modules/$m.ko" || fail "cannot decompress $f" ;;
      *.ko.gz) gzip -dc "$f" >"$kdir.partial/modules/$m.ko" || fail "cannot decompress $f" ;;
      *) fail "module $f has an unknown compression" ;;
    esac
  done
  rm -rf "$x" "$deb"
  touch "$kdir.partial/complete"
  rm -rf "$kdir" && mv "$kdir.partial" "$kdir" || fail "cannot move the cache into '$kdir'"
  echo "vm-test: extracted in $(elapsed "$t_x") s; cache $(du -sm "$kdir" | cut -f1) MB"
fi

# ---------------------------------------------------------------- user land
# amd64: this machine's static BusyBox, candump and ip with their libraries. arm64: Debian's arm64
# packages, fetched once with apt-get download into the cache (the libraries they need, besides
# glibc and libstdc++, which come from this machine's arm64 multiarch directory).
arm64_packages=(busybox-static can-utils iproute2 libbpf1 libelf1 libmnl0 libbsd0 libcap2 zlib1g libmd0 libxtables12)
if [ "$arch" = amd64 ]; then
  busybox_bin=/bin/busybox
  [ -x "$busybox_bin" ] || fail "$busybox_bin not found (Debian package busybox-static)"
  is_static "$busybox_bin" || fail "$busybox_bin is dynamically linked (install busybox-static, not busybox)"
  candump_bin=$(command -v candump) || fail "candump not found (Debian package can-utils)"
  cansend_bin=$(command -v cansend) || fail "cansend not found (Debian package can-utils)"
  ip_bin=/bin/ip tc_bin=/sbin/tc
  [ -x "$ip_bin" ] && [ -x "$tc_bin" ] || fail "$ip_bin or $tc_bin not found (Debian package iproute2)"
  for t in "${tests[@]+"${tests[@]}"}"; do is_static "$t" || fail "test binary '$t' is not statically linked"; done
else
  udir=$cache/userland-arm64.v2
  if [ -f "$udir/complete" ]; then
    echo "vm-test: arm64 user land from cache ($udir)"
  else
    t_dl=${EPOCHREALTIME}
    rm -rf "$udir.partial" && mkdir -p "$udir.partial/debs" "$udir.partial/root" || fail "cannot create '$udir.partial'"
    (cd "$udir.partial/debs" && apt-get download "${arm64_packages[@]/%/:arm64}" >../download.log 2>&1) ||
      skip "apt-get download of the arm64 user land failed: $(tail -n 1 "$udir.partial/download.log")"
    for deb in "$udir.partial"/debs/*.deb; do
      dpkg-deb -x "$deb" "$udir.partial/root" || fail "cannot extract $deb"
    done
    rm -rf "$udir.partial/debs"
    touch "$udir.partial/complete"
    rm -rf "$udir" && mv "$udir.partial" "$udir" || fail "cannot move the cache into '$udir'"
    echo "vm-test: arm64 user land (${arm64_packages[*]}) fetched in $(elapsed "$t_dl") s"
  fi
  busybox_bin=$udir/root/bin/busybox
  candump_bin=$udir/root/usr/bin/candump cansend_bin=$udir/root/usr/bin/cansend
  ip_bin=$udir/root/bin/ip tc_bin=$udir/root/sbin/tc
  for f in "$busybox_bin" "$candump_bin" "$cansend_bin" "$ip_bin" "$tc_bin"; do [ -x "$f" ] || fail "'$f' missing from the arm64 user land"; done
  lib_dirs=("$udir/root/lib/$triplet" "$udir/root/usr/lib/$triplet" "/usr/lib/$triplet" "/lib/$triplet" "/usr/$triplet/lib")
  [ -e "/usr/lib/$triplet/libc.so.6" ] || fail "/usr/lib/$triplet/libc.so.6 missing (libc6:arm64; scripts/setup.sh installs it)"
fi
for t in "${tests[@]+"${tests[@]}"}"; do
  machine=$(readelf -h "$t" 2>/dev/null | sed -n 's/^ *Machine: *//p')
  case "$arch:$machine" in amd64:*X86-64*|arm64:*AArch64*) ;; *) fail "test binary '$t' is not an $arch executable ($machine)" ;; esac
done

# The bzImage's payload is an XZ stream: the ELF inside boots through PVH, skipping the in-guest
# decompression that takes most of the boot time under emulation. Done once per cached kernel.
# (xz stops at the stream's end: fed by process substitution, tail's SIGPIPE fails no pipeline.)
if [ "$arch" = amd64 ] && [ ! -f "$kdir/vmlinux" ] && [ ! -f "$kdir/no-pvh" ]; then
  off=$(LC_ALL=C grep -obUaP '\xFD7zXZ\x00' "$kdir/vmlinuz" | head -n 1 | cut -d: -f1)
  if [ -n "$off" ] && xz -dc --single-stream < <(tail -c +$((off + 1)) "$kdir/vmlinuz") >"$kdir/vmlinux.tmp" 2>/dev/null &&
     [ "$(head -c 4 "$kdir/vmlinux.tmp" | od -An -tx1 | tr -d ' ')" = "7f454c46" ] &&
     readelf -n "$kdir/vmlinux.tmp" 2>/dev/null | grep 'Xen' >/dev/null; then
    mv "$kdir/vmlinux.tmp" "$kdir/vmlinux"
    echo "vm-test: extracted the uncompressed kernel from the bzImage (PVH boot)"
  else
    rm -f "$kdir/vmlinux.tmp"
    touch "$kdir/no-pvh"
    echo "vm-test: no PVH-bootable ELF inside the bzImage; booting the bzImage"
  fi
fi
kernel=$kdir/vmlinuz
[ -f "$kdir/vmlinux" ] && kernel=$kdir/vmlinux

# ---------------------------------------------------------------- initramfs
root=$work/initramfs
rm -rf "$root" && mkdir -p "$root"/{bin,dev,proc,sys,tmp,out,tests,hook,lib/modules,opt/bin,etc} || fail "cannot create '$root'"
cp "$busybox_bin" "$root/bin/busybox"
ln -s busybox "$root/bin/sh"
for m in "${modules[@]}"; do cp "$kdir/modules/$m.ko" "$root/lib/modules/" || fail "module $m missing from $kdir"; done
printf '%s\n' "${modules[@]}" >"$root/lib/modules/order"
# Dynamic binaries bring their libraries and loader at their own paths: amd64 through ldd, arm64
# (which this machine cannot run) by following readelf's NEEDED entries through lib_dirs.
find_lib() { for d in "${lib_dirs[@]}"; do [ -e "$d/$1" ] && { echo "$d/$1"; return 0; }; done; return 1; }
copy_needed() {
  local n p
  for n in $(readelf -d "$1" 2>/dev/null | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p'); do
    [ -e "$root/lib/$triplet/$n" ] && continue
    p=$(find_lib "$n") || fail "library $n of $(basename "$1") not found in ${lib_dirs[*]}"
    mkdir -p "$root/lib/$triplet" && cp -L "$p" "$root/lib/$triplet/$n" || fail "cannot copy $p"
    copy_needed "$p"
  done
}
copy_libs() {
  is_static "$1" && return 0
  if [ "$arch" = amd64 ]; then
    for lib in $(ldd "$1" | awk '/=> \// { print $3 } /^[ \t]*\// { print $1 }'); do
      mkdir -p "$root$(dirname "$lib")" && cp -L "$lib" "$root$lib" || fail "cannot copy $lib for $1"
    done
  else
    local interp
    interp=$(readelf -l "$1" | sed -n 's/.*Requesting program interpreter: \(.*\)\]/\1/p')
    if [ -n "$interp" ] && [ ! -e "$root$interp" ]; then
      mkdir -p "$root$(dirname "$interp")" && cp -L "$(find_lib "$(basename "$interp")")" "$root$interp" ||
        fail "cannot copy the loader $interp"
    fi
    copy_needed "$1"
  fi
}
copy_with_libs() { cp "$1" "$root/$2/" && copy_libs "$1"; }
copy_with_libs "$candump_bin" bin
copy_with_libs "$cansend_bin" bin
copy_with_libs "$ip_bin" opt/bin   # iproute2's ip (BusyBox's cannot set a CAN bit rate) and tc
copy_with_libs "$tc_bin" opt/bin
i=0
for t in "${tests[@]+"${tests[@]}"}"; do i=$((i + 1)); cp "$t" "$root/tests/$(printf %02d $i)-$(basename "$t")"; copy_libs "$t"; done
if [ -n "$hook" ]; then
  cp "$hook" "$root/hook/hook.sh"
  for f in "${hook_files[@]+"${hook_files[@]}"}"; do
    cp -r "$f" "$root/hook/"
    if [ -f "$f" ] && [ -x "$f" ] && readelf -h "$f" >/dev/null 2>&1; then
      # Debug info only fills the guest's RAM-backed root file system.
      strip --strip-debug "$root/hook/$(basename "$f")" 2>/dev/null ||
        "$triplet-strip" --strip-debug "$root/hook/$(basename "$f")" 2>/dev/null
      copy_libs "$f"
    fi
  done
fi
artifacts_to=ttyS1
[ "$arch" = amd64 ] || artifacts_to=console   # the virt machine has one serial port
case "$test_args" in *"'"*) fail "--test-args must not hold a single quote" ;; esac
printf "CMPC_VM_ARCH=%s\nCMPC_CAN_CONTROLLERS=%s\nCMPC_ARTIFACTS_TO=%s\nCMPC_TEST_ARGS='%s'\n" "$arch" "$controllers" \
  "$artifacts_to" "$test_args" >"$root/etc/cmpc-vm.conf"
cat >"$root/init" <<'INIT'
#!/bin/sh
/bin/busybox --install -s /bin
export PATH=/opt/bin:/bin
. /etc/cmpc-vm.conf
# BusyBox's sh runs its own applets before PATH: iproute2's ip by its path, in $CMPC_IP.
export CMPC_VM_ARCH CMPC_CAN_CONTROLLERS CMPC_VM_GUEST=1 CMPC_IP=/opt/bin/ip CMPC_TC=/opt/bin/tc
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
echo "CMPC-VM: init started"
setup_failed() { echo "CMPC-VM-SETUP-FAILED: $*"; poweroff -f; sleep 5; }
while read -r m; do
  insmod /lib/modules/$m.ko || setup_failed "module $m does not load"
done </lib/modules/order
ip link add dev vcan0 type vcan || setup_failed "ip link add dev vcan0 type vcan failed"
ip link set vcan0 up || setup_failed "ip link set vcan0 up failed"
n=0
while [ "$n" -lt "$CMPC_CAN_CONTROLLERS" ]; do
  w=0
  until [ -e /sys/class/net/can$n ]; do
    w=$((w + 1)); [ $w -le 50 ] || setup_failed "can$n did not appear (kvaser_pci: $(dmesg | grep -i -m1 kvaser))"
    sleep 0.1
  done
  n=$((n + 1))
done
echo "CMPC-VM: modules loaded, vcan0 up, $CMPC_CAN_CONTROLLERS CAN controllers"
rc=0
for t in /tests/*; do
  [ -e "$t" ] || continue
  echo "CMPC-VM: running ${t#/tests/??-}"
  CMPC_VCAN_IF=vcan0 "$t" -v $CMPC_TEST_ARGS
  r=$?
  echo "CMPC-VM: ${t#/tests/??-} exit status $r"
  [ $r -eq 0 ] || rc=1
done
if [ -f /hook/hook.sh ]; then
  echo "CMPC-VM: running the hook"
  CMPC_EMULATED=1 CMPC_VCAN_IF=vcan0 CMPC_OUT=/out CMPC_HOOK_DIR=/hook sh /hook/hook.sh
  r=$?
  echo "CMPC-VM: hook exit status $r"
  [ $r -eq 0 ] || rc=1
  if [ "$CMPC_ARTIFACTS_TO" = ttyS1 ]; then
    (cd /out && tar -cf - . | gzip -1 | base64) >/dev/ttyS1
  else
    echo "CMPC-VM-ARTIFACTS-BEGIN"
    (cd /out && tar -cf - . | gzip -1 | base64)
    echo "CMPC-VM-ARTIFACTS-END"
  fi
  echo "CMPC-VM: artifacts sent"
fi
echo "CMPC-VM-RESULT: $rc"
poweroff -f
sleep 5
INIT
chmod +x "$root/init"
initrd=$work/initramfs.cpio.gz
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1 >"$initrd") || fail "cannot build the initramfs"
echo "vm-test: initramfs $(du -k "$initrd" | cut -f1) KiB; kernel $(basename "$kernel") of $pkg"

# ---------------------------------------------------------------- boot
log=$work/console.log
ttys1=$work/ttyS1.b64
rm -f "$log" "$ttys1"
t_boot=${EPOCHREALTIME}
boot_s="" result="" in_artifacts=0
qemu_args=(-m "$memory_mb" -smp 1 -nographic -no-reboot -kernel "$kernel" -initrd "$initrd"
           -append "console=$console panic=-1 quiet loglevel=3")
if [ "$arch" = amd64 ]; then
  qemu_args+=(-serial mon:stdio -serial "file:$ttys1")
else
  qemu_args+=(-M virt -cpu cortex-a53 -serial mon:stdio)
fi
[ "$icount" -eq 1 ] && qemu_args+=(-icount shift=0)
if [ "$controllers" -gt 0 ]; then
  qemu_args+=(-object can-bus,id=canbus0)
  for _ in $(seq "$controllers"); do qemu_args+=(-device kvaser_pci,canbus=canbus0); done
fi
while IFS= read -r line; do
  line=${line%$'\r'}
  if [ $in_artifacts -eq 1 ]; then
    case "$line" in *CMPC-VM-ARTIFACTS-END*) in_artifacts=0 ;; *) printf '%s\n' "$line" >>"$ttys1" ;; esac
    continue
  fi
  printf '%s\n' "$line" >>"$log"
  # The console's terminal resets can precede a marker on its line.
  case "$line" in *CMPC-VM*) line=CMPC-VM${line#*CMPC-VM} ;; esac
  case "$line" in
    CMPC-VM-ARTIFACTS-BEGIN) in_artifacts=1; continue ;;
    "CMPC-VM: init started") boot_s=$(elapsed "$t_boot"); echo "vm-test: guest up after $boot_s s" ;;
    CMPC-VM-RESULT:*) result=${line#CMPC-VM-RESULT: } ;;
    CMPC-VM-SETUP-FAILED:*) echo "$line" ;;
  esac
  # Everything the guest's userland prints, not the firmware's boot chatter or kernel messages.
  if [ -n "$boot_s" ] && [[ "$line" != CMPC-HOST:* ]] && [[ ! "$line" =~ ^\[\ *[0-9]+\.[0-9]+\] ]]; then echo "  guest| $line"; fi
done < <(timeout -k 5 "$timeout_s" "$qemu" "${qemu_args[@]}" </dev/null 2>&1; echo "CMPC-HOST: qemu exit status $?")
run_s=$(elapsed "$t_boot")
qemu_status=$(sed -n 's/^CMPC-HOST: qemu exit status //p' "$log" | tail -n 1)

if [ -n "$artifacts" ] && [ -s "$ttys1" ]; then
  # The guest's tty turns each newline into CR LF.
  tr -d '\r' <"$ttys1" | base64 -d | tar -xzf - -C "$artifacts" 2>/dev/null ||
    echo "vm-test: the guest's artifacts did not decode"
fi
echo "vm-test: boot ${boot_s:-(none)} s, VM run $run_s s, wall time $(elapsed "$t_start") s (console log: $log)"

setup=$(grep -m1 '^CMPC-VM-SETUP-FAILED:' "$log")
[ -z "$setup" ] || fail "${setup#CMPC-VM-SETUP-FAILED: } in the VM"
[ -n "$boot_s" ] || { [ "$qemu_status" = "124" ] && fail "the VM did not boot within $timeout_s s"; fail "the VM did not boot (qemu exit status $qemu_status; last line: $(grep -v '^CMPC-HOST' "$log" | tail -n 1))"; }
[ -n "$result" ] || { [ "$qemu_status" = "124" ] && fail "timeout: no result within $timeout_s s"; fail "the guest ended without a result line (qemu exit status $qemu_status)"; }
[ "$result" = "0" ] || fail "tests failed in the VM (guest result $result; see $log)"
echo "vm-test: PASS"
