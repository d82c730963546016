#!/usr/bin/env bash
# with_vcan.sh — run a command with real SocketCAN interfaces vcan0 and vcan1 up.
#
#   tests/vcan/with_vcan.sh [--auto|--direct|--vm|--systemd] -- CMD ARGS...
#
#   --auto   (default) --direct when this host's kernel has vcan (vcan0/vcan1 already up,
#            or they can be created: modprobe vcan + ip link add ... type vcan),
#            otherwise --vm.
#   --direct run CMD here; create vcan0/vcan1 if missing (needs root; created
#            interfaces are left in place so parallel users are not disturbed).
#   --vm     boot a qemu VM (TCG, no KVM) from the cache made by prepare_vm.sh, with the
#            host root shared read-only (9p), vcan0/vcan1 created inside, and CMD run as
#            `chroot /host`, in the same absolute working directory.
#   --systemd the same VM, but booted with systemd (Debian's, from the host root) as PID 1 on
#            a WRITABLE root: a tmpfs overlay over the read-only host root (writes stay in
#            the VM's memory and are gone at power-off, so CMD may `dpkg -i`, create users,
#            enable services). CMD runs as the root service vcan-run.service of the target
#            vcan-vm.target (basic.target + that service: no getty, no timers, no fstab);
#            the VM powers off when it ends. vcan0/vcan1 are up; the writable shares below
#            are mounted over the overlay; /tmp is the overlay's. For tests of a packaged
#            service under a real systemd (tests/systemd/).
#
# Exit status: CMD's own exit status; 125 = the harness could not start/finish (a one-
# line "with_vcan: ..." reason is printed on stderr); 124 = the VM was killed after
# VCAN_VM_TIMEOUT seconds (the command hung or the VM did not boot).
#
# Inside the VM:
#   * /  is the host root, READ-ONLY; /tmp, /run, /dev/shm are fresh tmpfs.
#   * WRITABLE (shared back to the host, changes land on the host at once):
#       - VCAN_RESULTS_DIR (default: the current directory),
#       - the current directory (always, so `cd build && with_vcan.sh -- ctest` works),
#       - every dir of VCAN_RW_DIRS (colon-separated absolute paths).
#     Dirs inside another one are folded into it. HOME is read-only unless covered.
#   * the environment is passed through (all exported variables whose names are valid
#     identifiers, except PWD/OLDPWD/SHLVL/_); VCAN_IN_VM=1 is added.
#   * stdin is /dev/null; stdout/stderr are streamed live to the host's stdout/stderr
#     (via files in a control share; kernel messages stay out of them).
#   * no network except lo; guest clock comes from the host RTC.
#   * another with_vcan.sh inside runs --direct (vcan0 exists), no nested VM.
# Environment: VCAN_VM_TIMEOUT (s, default 300), VCAN_VM_CACHE (default
#   /var/cache/rov-vcan-vm), VCAN_VM_MEM (MiB, default 1024), VCAN_VM_SMP (default 2),
#   VCAN_RESULTS_DIR, VCAN_RW_DIRS, VCAN_AUTO_PREPARE=1 (run prepare_vm.sh if the cache
#   is missing), VCAN_KEEP_CTL=1 (keep the control dir with console.log for debugging),
#   VCAN_VERBOSE=1 (timing + console log on the host's stderr).
#
# ONE VM FOR MANY TESTS (how to structure ctest): a VM boot costs ~5 s plus slow first
# program starts (TCG + 9p), and the machine has 2 cores, so never wrap each test. Register
# the real CAN tests with the label `vcan_inner`, unwrapped (they expect vcan0 to exist),
# and ONE outer test labelled `vcan` that runs all of them inside a single VM:
#
#   # each CAN test, e.g. gtest_discover_tests(t PROPERTIES LABELS vcan_inner ...), and
#   # best also SKIP_RETURN_CODE 77 with the test exiting 77 when /sys/class/net/vcan0 is
#   # missing, so a plain `ctest` on a host without CAN skips rather than fails them.
#   add_test(NAME vcan_all
#            COMMAND ${CMAKE_SOURCE_DIR}/tests/vcan/with_vcan.sh --auto --
#                    ${CMAKE_CTEST_COMMAND} --test-dir ${CMAKE_BINARY_DIR}
#                    -L ^vcan_inner$ --output-on-failure)
#   set_tests_properties(vcan_all PROPERTIES LABELS vcan TIMEOUT 900
#                        ENVIRONMENT "VCAN_VM_TIMEOUT=840;VCAN_RW_DIRS=${CMAKE_BINARY_DIR}")
#
# CI then runs `ctest -L '^vcan$'` (ctest -L is a REGEX: a bare `-L vcan` also selects
# every vcan_inner test and runs it on the host) and other runs use `-LE vcan_inner`.
# The build dir must be writable in the VM (ctest writes Testing/ there): it is when the
# command runs from the build dir or a parent, or when it is in VCAN_RW_DIRS as above.
# Keep VCAN_VM_TIMEOUT below the outer TIMEOUT so the harness, not ctest, stops the VM
# and says why (if ctest SIGKILLs the harness, `timeout` still ends qemu at the deadline).
# Measured here (2 shared cores): `true` 5 s boot-to-result; smoke_test.sh 19 s; a
# 4-test vcan_inner run (3 x smoke_test + env check) 58 s in one VM.
set -uo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ME=with_vcan
die125() { printf '%s: %s\n' "$ME" "$*" >&2; exit 125; }
vlog() { [[ ${VCAN_VERBOSE:-0} == 1 ]] && printf '%s: %s\n' "$ME" "$*" >&2; return 0; }

MODE=auto
SYSTEMD=0
while (($#)); do
  case $1 in
    --auto) MODE=auto ;;
    --direct) MODE=direct ;;
    --vm) MODE=vm ;;
    --systemd) MODE=vm; SYSTEMD=1 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,/^set -uo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die125 "unknown option '$1' (usage: with_vcan.sh [--auto|--direct|--vm|--systemd] -- CMD ARGS...)" ;;
  esac
  shift
done
(($#)) || die125 "no command given (usage: with_vcan.sh [--auto|--direct|--vm|--systemd] -- CMD ARGS...)"

# ------------------------------------------------------------------------- host vcan
iface_up() { [[ -r /sys/class/net/$1/flags ]] && (( $(cat "/sys/class/net/$1/flags") & 1 )); }
host_has_vcan() {   # true when vcan0 and vcan1 are up here (creating them if possible)
  iface_up vcan0 && iface_up vcan1 && return 0
  command -v ip >/dev/null || return 1
  if [[ ! -e /sys/module/vcan ]]; then modprobe vcan >/dev/null 2>&1 || true; fi
  ip link add dev vcan-probe type vcan >/dev/null 2>&1 || return 1
  ip link del dev vcan-probe >/dev/null 2>&1
  local i
  for i in vcan0 vcan1; do
    [[ -e /sys/class/net/$i ]] || ip link add dev "$i" type vcan >/dev/null 2>&1 || return 1
    iface_up "$i" || ip link set up dev "$i" >/dev/null 2>&1 || return 1
  done
  iface_up vcan0 && iface_up vcan1
}

run_direct() {
  host_has_vcan || die125 "--direct: no vcan here (need vcan0+vcan1 up, or root and a kernel with CONFIG_CAN_VCAN)"
  vlog "direct mode"
  "$@"
  exit $?
}

if [[ $MODE == auto ]]; then
  if host_has_vcan; then MODE=direct; else MODE=vm; fi
fi
[[ $MODE == direct ]] && run_direct "$@"

# ------------------------------------------------------------------------------ VM mode
CACHE=${VCAN_VM_CACHE:-/var/cache/rov-vcan-vm}
TIMEOUT=${VCAN_VM_TIMEOUT:-300}
MEM=${VCAN_VM_MEM:-1024}
SMP=${VCAN_VM_SMP:-2}
[[ $TIMEOUT =~ ^[0-9]+$ ]] || die125 "VCAN_VM_TIMEOUT must be whole seconds, got '$TIMEOUT'"
if [[ ! -s $CACHE/kernel/vmlinuz || ! -s $CACHE/initrd.gz ]]; then
  if [[ ${VCAN_AUTO_PREPARE:-0} == 1 ]]; then
    VCAN_VM_CACHE=$CACHE "$HERE/prepare_vm.sh" >&2 || die125 "prepare_vm.sh failed"
  else
    die125 "VM cache $CACHE not prepared: run tests/vcan/prepare_vm.sh (as root) first"
  fi
fi
KERNEL=$CACHE/kernel/vmlinuz
[[ -s $CACHE/kernel/vmlinux ]] && KERNEL=$CACHE/kernel/vmlinux   # PVH: no self-decompression
QEMU=$(command -v qemu-system-x86_64) || die125 "qemu-system-x86_64 not installed: run tests/vcan/prepare_vm.sh"

CWD=$(pwd -P) || die125 "cannot resolve the current directory"

# Writable shares: results dir, cwd, VCAN_RW_DIRS; fold nested ones.
cands=("$(cd "${VCAN_RESULTS_DIR:-.}" 2>/dev/null && pwd -P)" "$CWD")
[[ -n ${cands[0]} ]] || die125 "VCAN_RESULTS_DIR '${VCAN_RESULTS_DIR:-}' is not a directory"
if [[ -n ${VCAN_RW_DIRS:-} ]]; then
  IFS=: read -r -a extra <<<"$VCAN_RW_DIRS"
  for d in "${extra[@]}"; do
    [[ -z $d ]] && continue
    r=$(cd "$d" 2>/dev/null && pwd -P) || die125 "VCAN_RW_DIRS entry '$d' is not a directory"
    cands+=("$r")
  done
fi
RW=()
for d in "${cands[@]}"; do
  keep=1
  for o in "${cands[@]}"; do
    [[ $o == "$d" ]] && continue
    if [[ $o == / || $d == "$o"/* ]]; then keep=0; break; fi
  done
  if ((keep)); then
    dup=0; for r in "${RW[@]}"; do [[ $r == "$d" ]] && dup=1; done
    ((dup)) || RW+=("$d")
  fi
done

CTL=$(mktemp -d "${TMPDIR:-/tmp}/with_vcan.XXXXXX") || die125 "mktemp failed"
QPID= ; TPIDS=()
cleanup() {
  [[ -n $QPID ]] && kill "$QPID" 2>/dev/null
  local p; for p in "${TPIDS[@]}"; do kill "$p" 2>/dev/null; done
  if [[ ${VCAN_KEEP_CTL:-0} == 1 ]]; then printf '%s: control dir kept: %s\n' "$ME" "$CTL" >&2
  else rm -rf "$CTL"; fi
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# Environment (bash-quoted, sourced by the host's bash inside the chroot).
{
  while IFS= read -r name; do
    case $name in PWD|OLDPWD|SHLVL|_|BASH_*) continue ;; esac
    if [[ $name == TMPDIR ]]; then   # keep it only if it is writable in the VM
      ok=0; for r in "${RW[@]}"; do [[ ${!name} == "$r" || ${!name} == "$r"/* || ${!name} == /tmp* ]] && ok=1; done
      ((ok)) || continue
    fi
    [[ $name =~ ^[A-Za-z_][A-Za-z0-9_]*$ ]] || continue
    printf 'export %s=%q\n' "$name" "${!name}"
  done < <(compgen -e)
  echo 'export VCAN_IN_VM=1'
  printf 'VCAN_CWD=%q\n' "$CWD"
  printf 'VCAN_CMD=('; printf ' %q' "$@"; printf ' )\n'
} > "$CTL/env.sh"
cat > "$CTL/run.sh" <<'EOF'
. /run/vcan-ctl/env.sh
if ! cd -- "$VCAN_CWD"; then
  echo "cannot cd to $VCAN_CWD inside the VM" > /run/vcan-ctl/harness_error; exit 125
fi
exec "${VCAN_CMD[@]}"
EOF
if ((SYSTEMD)); then
  # /init (prepare_vm.sh) switches to the overlay root and execs systemd --unit=vcan-vm.target;
  # the control share is at /vcan-ctl there.
  : > "$CTL/systemd"
  mkdir -p "$CTL/units"
  cat > "$CTL/units/vcan-vm.target" <<'EOF'
[Unit]
Description=with_vcan.sh --systemd: one command, then power-off
Requires=basic.target
After=basic.target
Wants=vcan-run.service
AllowIsolate=yes
EOF
  cat > "$CTL/units/vcan-run.service" <<'EOF'
[Unit]
Description=with_vcan.sh --systemd: the command
After=basic.target
[Service]
Type=exec
ExecStart=/bin/bash /vcan-ctl/run-systemd.sh
StandardInput=null
StandardOutput=append:/vcan-ctl/stdout
StandardError=append:/vcan-ctl/stderr
TimeoutStartSec=infinity
EOF
  cat > "$CTL/run-systemd.sh" <<'EOF'
. /vcan-ctl/env.sh
if cd -- "$VCAN_CWD"; then
  "${VCAN_CMD[@]}"
  rc=$?
  echo "$rc" > /vcan-ctl/rc.tmp && mv /vcan-ctl/rc.tmp /vcan-ctl/rc
else
  echo "cannot cd to $VCAN_CWD inside the VM" > /vcan-ctl/harness_error
fi
sync
systemctl --force --force poweroff >/dev/null 2>&1
EOF
fi
: > "$CTL/mounts"
VIRTFS=(-virtfs "local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap"
        -virtfs "local,path=$CTL,mount_tag=vcanctl,security_model=none")
i=0
for d in "${RW[@]}"; do
  [[ $d == *,* ]] && die125 "cannot share a path containing ',' with qemu: $d"
  printf 'rw%d %s\n' "$i" "$d" >> "$CTL/mounts"
  VIRTFS+=(-virtfs "local,path=$d,mount_tag=rw$i,security_model=none")
  i=$((i+1))
done
: > "$CTL/stdout"; : > "$CTL/stderr"

vlog "VM mode: rw=${RW[*]} timeout=${TIMEOUT}s"
T0=$(date +%s.%N)
# TCG, -cpu max so host binaries built for newer x86-64 levels still run.
timeout --kill-after=10 "$TIMEOUT" "$QEMU" \
  -machine q35,accel=tcg -cpu max -m "$MEM" -smp "$SMP" \
  -nodefaults -no-user-config -display none -no-reboot -monitor none \
  -serial "file:$CTL/console.log" -nic none \
  -kernel "$KERNEL" -initrd "$CACHE/initrd.gz" \
  -append "console=ttyS0 quiet loglevel=0 panic=-1 rdinit=/init tsc=reliable mitigations=off ${VCAN_VM_APPEND:-}" \
  "${VIRTFS[@]}" </dev/null >"$CTL/qemu.log" 2>&1 &
QPID=$!
# Live output; tail --pid stops after a final read once qemu (timeout) is gone.
tail -q -n +1 -s 0.2 --pid="$QPID" -f "$CTL/stdout" & TPIDS+=($!)
tail -q -n +1 -s 0.2 --pid="$QPID" -f "$CTL/stderr" >&2 & TPIDS+=($!)
wait "$QPID"; QRC=$?
QPID=
wait "${TPIDS[@]}" 2>/dev/null; TPIDS=()
T1=$(date +%s.%N)
vlog "VM ran $(awk -v a="$T0" -v b="$T1" 'BEGIN{printf "%.1f", b-a}') s (qemu status $QRC)"
[[ ${VCAN_VERBOSE:-0} == 1 && -f $CTL/console.log ]] && sed 's/^/  console| /' "$CTL/console.log" >&2

if [[ -s $CTL/harness_error ]]; then
  die125 "inside the VM: $(head -n1 "$CTL/harness_error")"
fi
if [[ -f $CTL/rc ]]; then
  rc=$(head -n1 "$CTL/rc")
  [[ $rc =~ ^[0-9]+$ ]] || die125 "bad exit status file from the VM: '$rc'"
  exit "$rc"
fi
if [[ $QRC == 124 || $QRC == 137 ]]; then
  printf '%s: VM killed after VCAN_VM_TIMEOUT=%ss (command hung or VM did not boot)\n' "$ME" "$TIMEOUT" >&2
  exit 124
fi
reason=$(grep -v '^\s*$' "$CTL/qemu.log" 2>/dev/null | head -n1)
[[ -z $reason ]] && reason=$(grep -iE 'panic|error|fail' "$CTL/console.log" 2>/dev/null | head -n1)
die125 "VM ended without an exit status (qemu status $QRC${reason:+: $reason})"
