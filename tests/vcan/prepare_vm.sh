#!/usr/bin/env bash
# Prepare everything tests/vcan/with_vcan.sh needs to run a command inside a small
# qemu VM that has vcan0/vcan1 (for hosts whose kernel has no CAN).
#
#   tests/vcan/prepare_vm.sh            # idempotent; needs root (apt-get)
#
# Steps (each skipped when already done):
#   1. apt-get install qemu-system-x86 busybox-static can-utils python3-can (+ iproute2,
#      kmod; busybox does the cpio), running `apt-get update` first when the
#      package lists are missing or stale.
#   2. apt-get download of exactly the kernel package that linux-image-amd64 depends on
#      (never a wildcard), dpkg-deb -x into a scratch dir; keep only vmlinuz, the
#      uncompressed vmlinux (booted directly via its PVH entry: saves the kernel's
#      self-decompression, seconds under TCG) and the needed modules, in
#      $VCAN_VM_CACHE/kernel (default /var/cache/rov-vcan-vm). Redone when the package
#      that linux-image-amd64 names changes.
#   3. Build $VCAN_VM_CACHE/initrd.gz: busybox-static as /init's shell, the modules in
#      dependency order (from that kernel's modules.dep; built-ins are skipped).
#      Redone when the /init below, busybox or the kernel part changes.
# Environment: VCAN_VM_CACHE, VCAN_PREPARE_FORCE=1 (rebuild the cache).
set -euo pipefail

CACHE=${VCAN_VM_CACHE:-/var/cache/rov-vcan-vm}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# Bump when the layout of the kernel part of the cache changes.
KFORMAT=2

log() { printf 'prepare_vm: %s\n' "$*" >&2; }
die() { printf 'prepare_vm: ERROR: %s\n' "$*" >&2; exit 1; }

export DEBIAN_FRONTEND=noninteractive

# overlay: the systemd boot (with_vcan.sh --systemd) runs on a tmpfs overlay over the host root.
# Modules from tests/vcan/VM.md ("Kernel modules"), in load order. Their dependency closure is
# recomputed from modules.dep, so a kernel that needs more (or fewer) still works.
# i2c-dev + i2c-stub: an SMBus adapter with a register-file chip at the Bar30's address 0x76,
# so the firmware's unchanged MS5837 driver can talk to `rov_sim hil --depth-i2c` (the stub
# adapter appears as /dev/i2c-N, its /sys/bus/i2c/devices/i2c-N/name "SMBus stub driver";
# the kernel's Documentation/i2c/i2c-stub.rst).
WANT_MODULES=(virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci
              9pnet 9pnet_virtio netfs fscache 9p
              can can-raw can-dev vcan
              i2c-dev i2c-stub
              overlay)
# insmod parameters per module (normalised name: '-' -> '_'); /init reads "name param=value ..."
# lines from /modules.list. Part of the initramfs stamp.
declare -A MODULE_PARAMS=([i2c_stub]="chip_addr=0x76")

# ---------------------------------------------------------------------------- 1. packages
PKGS=(qemu-system-x86 busybox-static can-utils python3-can iproute2 kmod)
APT_UPDATED=0
apt_update() {
  if [[ $APT_UPDATED == 0 ]]; then
    log "apt-get update"
    apt-get update -qq || die "apt-get update failed"
    APT_UPDATED=1
  fi
}
lists_present() { compgen -G '/var/lib/apt/lists/*_Packages*' >/dev/null; }

missing=()
for p in "${PKGS[@]}"; do
  st=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ $st == installed ]] || missing+=("$p")
done
if ((${#missing[@]})); then
  [[ $(id -u) == 0 ]] || die "need root to install: ${missing[*]}"
  lists_present || apt_update
  log "apt-get install ${missing[*]}"
  if ! apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; then
    apt_update   # stale lists: versions gone from the archive
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null \
      || die "apt-get install ${missing[*]} failed"
  fi
fi
command -v qemu-system-x86_64 >/dev/null || die "qemu-system-x86_64 missing after install"
BUSYBOX=/bin/busybox
[[ -x $BUSYBOX ]] || die "$BUSYBOX missing (busybox-static)"
# busybox-static, not the dynamic busybox: /init runs before any library exists.
! ldd "$BUSYBOX" >/dev/null 2>&1 || die "$BUSYBOX is not static (install busybox-static)"

# ----------------------------------------------------------------------- 2. kernel package
kernel_pkg() {
  apt-cache depends linux-image-amd64 2>/dev/null \
    | sed -n 's/^ *|\{0,1\}Depends: *\(linux-image-[^ <>]*\).*/\1/p' | head -n1
}
pkg_version() { apt-cache policy "$1" 2>/dev/null | sed -n 's/^ *Candidate: *//p'; }
lists_present || apt_update
KPKG=$(kernel_pkg)
if [[ -z $KPKG ]]; then apt_update; KPKG=$(kernel_pkg); fi
[[ -n $KPKG ]] || die "apt-cache depends linux-image-amd64 names no linux-image-* package"
kstamp() { echo "kformat=$KFORMAT pkg=$KPKG version=$(pkg_version "$KPKG") modules=${WANT_MODULES[*]}"; }
KSTAMP_WANT=$(kstamp)
KDIR=$CACHE/kernel
mkdir -p "$CACHE"
WORK=$(mktemp -d "$CACHE/.work.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
chmod 755 "$WORK"   # apt-get download as root drops privileges to _apt where it can

if [[ ${VCAN_PREPARE_FORCE:-0} != 1 && -f $KDIR/stamp && "$(cat "$KDIR/stamp")" == "$KSTAMP_WANT" \
      && -s $KDIR/vmlinuz && -s $KDIR/modules.order ]]; then
  log "kernel $KPKG already in $KDIR"
else
  download() {
    (cd "$WORK" && apt-get download -qq "$KPKG" >"$WORK/download.log" 2>&1) && return 0
    grep -v unsandboxed "$WORK/download.log" >&2 || true
    return 1
  }
  log "apt-get download $KPKG ($(pkg_version "$KPKG"))"
  if ! download; then
    apt_update   # stale lists: that version has left the archive
    KPKG=$(kernel_pkg); KSTAMP_WANT=$(kstamp)
    download || die "apt-get download $KPKG failed"
  fi
  DEB=$(ls "$WORK"/linux-image-*.deb 2>/dev/null | head -n1)
  [[ -n $DEB ]] || die "no .deb after apt-get download $KPKG"
  log "extracting $(basename "$DEB")"
  dpkg-deb -x "$DEB" "$WORK/root"
  rm -f "$DEB"

  VMLINUZ=$(ls "$WORK"/root/boot/vmlinuz-* 2>/dev/null | head -n1)
  [[ -n $VMLINUZ ]] || die "no /boot/vmlinuz-* in $KPKG"
  KVER=${VMLINUZ##*/vmlinuz-}
  MODDIR=$WORK/root/lib/modules/$KVER
  [[ -d $MODDIR ]] || die "no lib/modules/$KVER in $KPKG"
  if [[ ! -s $MODDIR/modules.dep ]]; then
    command -v depmod >/dev/null || die "modules.dep missing and no depmod"
    depmod -b "$WORK/root" "$KVER"
  fi

  # Modules: dependency closure of WANT_MODULES from modules.dep, dependencies first.
  declare -A MODPATH=() MODDEPS=() BUILTIN=() SEEN=()
  norm() { local n=${1##*/}; n=${n%%.ko*}; printf '%s' "${n//-/_}"; }
  while IFS= read -r line; do
    path=${line%%:*}; deps=${line#*:}
    n=$(norm "$path"); MODPATH[$n]=$path; MODDEPS[$n]=$deps
  done < "$MODDIR/modules.dep"
  if [[ -f $MODDIR/modules.builtin ]]; then
    while IFS= read -r path; do BUILTIN[$(norm "$path")]=1; done < "$MODDIR/modules.builtin"
  fi
  ORDER=()
  visit() {
    local n; n=$(norm "$1")
    [[ -n ${SEEN[$n]:-} ]] && return 0
    SEEN[$n]=1
    if [[ -n ${MODPATH[$n]:-} ]]; then
      local d
      for d in ${MODDEPS[$n]}; do visit "$d"; done
      ORDER+=("$n")
    elif [[ -n ${BUILTIN[$n]:-} ]]; then
      log "module $n is built into $KVER: nothing to load"
    else
      die "module $n is neither a module nor built into $KVER"
    fi
  }
  for m in "${WANT_MODULES[@]}"; do visit "$m"; done
  # Cross-check with modinfo -F depends (kmod).
  if command -v modinfo >/dev/null; then
    for n in "${ORDER[@]}"; do
      for d in $(modinfo -F depends "$MODDIR/${MODPATH[$n]}" 2>/dev/null | tr ',' ' '); do
        [[ -n ${SEEN[$(norm "$d")]:-} ]] || die "modinfo: $n depends on $d, not in the closure"
      done
    done
  fi
  log "modules (load order): ${ORDER[*]}"

  K=$WORK/kernel
  mkdir -p "$K/modules"
  cp "$VMLINUZ" "$K/vmlinuz"
  for n in "${ORDER[@]}"; do
    src=$MODDIR/${MODPATH[$n]}
    case $src in
      *.ko)     cp "$src" "$K/modules/$n.ko" ;;
      *.ko.xz)  xz -dc "$src" > "$K/modules/$n.ko" ;;
      *.ko.zst) zstd -qdc "$src" > "$K/modules/$n.ko" ;;
      *.ko.gz)  gzip -dc "$src" > "$K/modules/$n.ko" ;;
      *) die "unknown module format: $src" ;;
    esac
  done
  printf '%s\n' "${ORDER[@]}" > "$K/modules.order"
  printf '%s\n' "$KVER" > "$K/version"

  # The uncompressed vmlinux, when it has a PVH entry note (Xen note type 18): qemu
  # boots it directly, skipping the kernel's slow self-decompression under TCG.
  /usr/bin/python3 - "$K/vmlinuz" "$K/vmlinux" <<'PY' || { rm -f "$K/vmlinux"; log "no PVH vmlinux: will boot the compressed vmlinuz"; }
import lzma, struct, sys, zlib
src, dst = sys.argv[1], sys.argv[2]
img = open(src, "rb").read()
decs = [(b"\xfd7zXZ\x00", lambda b: lzma.LZMADecompressor().decompress(b)),
        (b"\x1f\x8b\x08", lambda b: zlib.decompressobj(31).decompress(b))]
try:
    import zstandard
    decs.append((b"\x28\xb5\x2f\xfd", lambda b: zstandard.ZstdDecompressor().decompressobj().decompress(b)))
except ImportError:
    pass
def has_pvh(elf):
    if elf[:4] != b"\x7fELF" or elf[4] != 2:
        return False
    phoff, = struct.unpack_from("<Q", elf, 0x20)
    phentsize, phnum = struct.unpack_from("<HH", elf, 0x36)
    for i in range(phnum):
        p_type, _, p_offset, _, _, p_filesz = struct.unpack_from("<IIQQQQ", elf, phoff + i * phentsize)
        if p_type != 4:   # PT_NOTE
            continue
        off, end = p_offset, p_offset + p_filesz
        while off + 12 <= end:
            namesz, descsz, ntype = struct.unpack_from("<III", elf, off)
            if elf[off + 12: off + 12 + namesz].rstrip(b"\0") == b"Xen" and ntype == 18:
                return True
            off += 12 + ((namesz + 3) & ~3) + ((descsz + 3) & ~3)
    return False
for magic, dec in decs:
    pos = img.find(magic)
    while pos >= 0:
        try:
            out = dec(img[pos:])
            if has_pvh(out):
                open(dst, "wb").write(out)
                sys.exit(0)
        except Exception:
            pass
        pos = img.find(magic, pos + 1)
sys.exit(1)
PY
  printf '%s\n' "$KSTAMP_WANT" > "$K/stamp"
  rm -rf "$KDIR.old"
  if [[ -d $KDIR ]]; then mv "$KDIR" "$KDIR.old"; fi
  mv "$K" "$KDIR"
  rm -rf "$KDIR.old" "$WORK/root"
fi

# ---------------------------------------------------------------------------- 3. initramfs
# /init is generic: everything about one run comes from the 'vcanctl' 9p share written
# by with_vcan.sh ("mounts": "<tag> <absolute path>" per line, "run.sh"); it writes
# rc, stdout, stderr and, on a harness failure, harness_error back there.
INIT=$(cat <<'INITEOF'
#!/bin/busybox sh
export PATH=/bin:/sbin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
exec 0</dev/console 1>/dev/console 2>&1
CTL_OK=0
fail() {
  echo "vcan-vm: HARNESS FAILURE: $*"
  [ "$CTL_OK" = 1 ] && { echo "$*" > /ctl/harness_error; sync; }
  poweroff -f; sleep 5; echo o > /proc/sysrq-trigger
}
while read -r m params; do
  insmod "/lib/modules/$m.ko" $params || fail "insmod $m $params failed"
done < /modules.list
O="trans=virtio,version=9p2000.L,msize=262144"
mount -t 9p -o "$O" vcanctl /ctl || fail "cannot mount the control share"
CTL_OK=1
mount -t 9p -o "$O,ro,cache=loose" hostroot /host || fail "cannot mount the host root"
ip link set lo up || fail "lo up failed"
for i in 0 1; do
  ip link add dev vcan$i type vcan && ip link set up vcan$i || fail "cannot create vcan$i"
done
if [ -f /ctl/systemd ]; then
  # with_vcan.sh --systemd: systemd as PID 1 on a writable root, the read-only host root under
  # a tmpfs overlay (what the command writes, e.g. a dpkg -i, stays in the VM's memory).
  mkdir -p /ovl /newroot
  mount -t tmpfs -o mode=755 tmpfs /ovl || fail "tmpfs for the overlay"
  mkdir -p /ovl/upper /ovl/work
  mount -t overlay -o lowerdir=/host,upperdir=/ovl/upper,workdir=/ovl/work overlay /newroot \
    || fail "cannot mount the overlay root"
  R=/newroot
  if [ -f /ctl/mounts ]; then
    while read -r tag dir; do
      mkdir -p "$R$dir" 2>/dev/null
      mount -t 9p -o "$O" "$tag" "$R$dir" || fail "cannot mount writable share $dir"
    done < /ctl/mounts
  fi
  mkdir -p $R/vcan-ctl
  mount -o bind /ctl $R/vcan-ctl || fail "bind control share"
  # No file systems of the host's to wait for; no timers (apt, man-db, ...) competing for
  # the emulated CPU; the boot's own units from the control share.
  echo "# with_vcan.sh --systemd: the root is mounted by /init" > $R/etc/fstab
  for t in $R/etc/systemd/system/timers.target.wants/*.timer; do
    [ -e "$t" ] && ln -sf /dev/null "$R/etc/systemd/system/${t##*/}"
  done
  ln -sf /dev/null $R/etc/systemd/system/systemd-timesyncd.service
  cp /ctl/units/* $R/etc/systemd/system/ || fail "no units in the control share"
  for f in dev proc sys; do mount -o move /$f $R/$f || fail "move /$f"; done
  echo "vcan-vm: ready, booting systemd"
  exec switch_root $R /lib/systemd/systemd --unit=vcan-vm.target --show-status=0
  fail "switch_root failed"
fi
mount -t tmpfs -o mode=1777 tmpfs /host/tmp || fail "tmpfs /tmp"
mount -t tmpfs -o mode=755 tmpfs /host/run || fail "tmpfs /run"
if [ -f /ctl/mounts ]; then
  while read -r tag dir; do
    mkdir -p "/host$dir" 2>/dev/null
    mount -t 9p -o "$O" "$tag" "/host$dir" || fail "cannot mount writable share $dir"
  done < /ctl/mounts
fi
mount -t proc proc /host/proc || fail "proc in chroot"
mount -t sysfs sysfs /host/sys || fail "sys in chroot"
mount -t devtmpfs devtmpfs /host/dev || fail "dev in chroot"
mkdir -p /host/dev/pts /host/dev/shm
ln -sf /proc/self/fd /host/dev/fd
ln -sf /proc/self/fd/0 /host/dev/stdin
ln -sf /proc/self/fd/1 /host/dev/stdout
ln -sf /proc/self/fd/2 /host/dev/stderr
mount -t devpts -o newinstance,ptmxmode=0666 devpts /host/dev/pts
mount -t tmpfs -o mode=1777 tmpfs /host/dev/shm
mkdir -p /host/run/vcan-ctl
mount -o bind /ctl /host/run/vcan-ctl || fail "bind control share"
[ -f /ctl/run.sh ] || fail "no run.sh in control share"
echo "vcan-vm: ready, running command"
chroot /host /bin/bash /run/vcan-ctl/run.sh </dev/null >/ctl/stdout 2>/ctl/stderr
rc=$?
echo "$rc" > /ctl/rc.tmp && mv /ctl/rc.tmp /ctl/rc
echo "vcan-vm: VCAN_RC=$rc"
sync
poweroff -f
INITEOF
)
# /modules.list: the load order, each line "name [param=value ...]" (MODULE_PARAMS).
for m in "${!MODULE_PARAMS[@]}"; do
  grep -qx -- "$m" "$KDIR/modules.order" || die "MODULE_PARAMS names $m, which is not in the module list"
done
MODLIST=$(while IFS= read -r m; do printf '%s\n' "$m${MODULE_PARAMS[$m]:+ ${MODULE_PARAMS[$m]}}"; done < "$KDIR/modules.order")
ISTAMP_WANT=$( { printf '%s\n' "$INIT" "$MODLIST"; cat "$KDIR/stamp" "$KDIR/modules.order" "$BUSYBOX"; } | sha256sum | cut -c1-32)
if [[ ${VCAN_PREPARE_FORCE:-0} != 1 && -s $CACHE/initrd.gz && -f $CACHE/initrd.stamp \
      && "$(cat "$CACHE/initrd.stamp")" == "$ISTAMP_WANT" ]]; then
  log "initramfs up to date"
else
  IR=$WORK/initramfs
  mkdir -p "$IR"/{bin,sbin,proc,sys,dev,ctl,host,tmp,lib/modules}
  cp "$BUSYBOX" "$IR/bin/busybox"
  for applet in $("$BUSYBOX" --list); do
    [[ $applet == busybox ]] || ln -s busybox "$IR/bin/$applet"
  done
  cp "$KDIR"/modules/*.ko "$IR/lib/modules/"
  printf '%s\n' "$MODLIST" > "$IR/modules.list"
  printf '%s\n' "$INIT" > "$IR/init"
  chmod 755 "$IR/init"
  (cd "$IR" && find . | LC_ALL=C sort | "$BUSYBOX" cpio -o -H newc 2>/dev/null | gzip -6n) > "$WORK/initrd.gz"
  [[ -s $WORK/initrd.gz ]] || die "initramfs build failed"
  rm -f "$CACHE/initrd.stamp"
  mv "$WORK/initrd.gz" "$CACHE/initrd.gz"
  printf '%s\n' "$ISTAMP_WANT" > "$CACHE/initrd.stamp"
  log "built $CACHE/initrd.gz ($(du -h "$CACHE/initrd.gz" | cut -f1))"
fi
# Files of the first, flat cache layout.
rm -f "$CACHE/vmlinuz" "$CACHE/stamp" "$CACHE/kernel-version" "$CACHE/modules.list"
if [[ -s $KDIR/vmlinux ]]; then how="PVH vmlinux"; else how="bzImage"; fi
log "ready: $CACHE (kernel $(cat "$KDIR/version"), boots $how)"
