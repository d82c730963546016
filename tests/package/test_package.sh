#!/usr/bin/env bash
# Checks rov-firmware .deb packages (firmware/packaging/) without installing them on this
# machine: control fields and Depends against the binary, the file list and modes, the
# conffiles, the maintainer scripts, the systemd unit (content, `systemd-analyze verify`,
# `systemd-analyze security`), the logrotate snippet (`logrotate -d` when logrotate is
# installed), the sysusers user, a real `dpkg --root` install and purge
# into a scratch root, and the packaged binary run under qemu user-mode emulation with the
# scratch root as its file system (`--version` names the commit, `--check-config` passes on
# the shipped /etc configuration).
#   tests/package/test_package.sh DEB...
#     e.g. tests/package/test_package.sh build-cross-aarch64/packages/rov-firmware_*_arm64.deb
# Architectures: arm64, armhf (cross; qemu-aarch64-static / qemu-arm-static, in a chroot of
# the scratch root with the cross toolchain's runtime) and this machine's own (natively).
# Negative controls run alongside (a broken unit, a missing binary, a broken config, the
# config outside the scratch root) and must fail, so a check that cannot fail is caught.
# Prints one PASS/FAIL line per check; exits 1 on any FAIL, 2 on bad usage.
# Scratch roots: $ROV_PKG_TEST_DIR (default build-pkg-test/ in the repository), wiped first.
# Needs: dpkg, binutils (readelf), systemd (systemd-analyze, systemd-sysusers), qemu-user-static;
# logrotate optional (its check is skipped without it);
# root for the dpkg --root install and the chroot (else a user namespace, else qemu -L).
set -uo pipefail
cd "$(dirname "$0")/../.." || exit 2
repo=$PWD
if [ $# -eq 0 ]; then
  echo "usage: tests/package/test_package.sh DEB..." >&2
  exit 2
fi
work=${ROV_PKG_TEST_DIR:-$repo/build-pkg-test}
rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)

passes=0
fails=0
pkg=""
pass() {
  echo "PASS [$pkg] $*"
  passes=$((passes + 1))
}
fail() {
  echo "FAIL [$pkg] $*"
  fails=$((fails + 1))
}
check() {  # <description> <command...>: PASS when the command succeeds
  local what=$1
  shift
  if "$@"; then pass "$what"; else fail "$what"; fi
}
need() {
  if ! command -v "$1" > /dev/null 2>&1; then
    echo "FAIL [setup] $1 not found (tests/cross/install_cross_deps.sh installs it)"
    exit 1
  fi
}
for t in dpkg dpkg-deb readelf systemd-analyze systemd-sysusers git; do need "$t"; done

commit=$(git -C "$repo" rev-parse --short=12 HEAD) || commit=""
if ! grep -Eqx '[0-9a-f]{12}' <<< "$commit"; then
  echo "FAIL [setup] git rev-parse --short=12 HEAD in $repo gave '$commit'"
  exit 1
fi

# The file list of the package, directories included (dpkg-deb -c names, without "./").
expected_files="etc/
etc/logrotate.d/
etc/logrotate.d/rov-firmware
etc/rov-firmware/
etc/rov-firmware/rov_firmware.toml
lib/
lib/systemd/
lib/systemd/system/
lib/systemd/system/rov-firmware.service
usr/
usr/bin/
usr/bin/rov_firmware
usr/lib/
usr/lib/sysusers.d/
usr/lib/sysusers.d/rov-firmware.conf
usr/share/
usr/share/rov-firmware/
usr/share/rov-firmware/vehicles/
usr/share/rov-firmware/vehicles/bluerov2_heavy.toml"
cfg=/etc/rov-firmware/rov_firmware.toml
logrotate_conf=/etc/logrotate.d/rov-firmware
unit_path=lib/systemd/system/rov-firmware.service

# `systemd-analyze verify` of a unit file: passes only on exit 0 AND no output at all (it
# reports unknown keys and bad values as warnings and still exits 0).
verify_unit() {  # <unit file> <log>
  systemd-analyze verify --man=no "$1" > "$2" 2>&1 && ! [ -s "$2" ]
}

# `logrotate -d` (debug: parses the snippet and plans the rotation, changes nothing): passes
# only on exit 0 AND no "error:" line (an unknown directive is an error line, exit 0 still).
logrotate_parses() {  # <snippet> <log>
  local state
  state=$(dirname "$2")/logrotate.state
  logrotate -d -s "$state" "$1" > "$2" 2>&1 && ! grep -q '^error:' "$2"
}

# Value of a unit directive (last assignment wins, as in systemd), "" when absent.
unit_value() {  # <unit file> <key>
  sed -n "s/^$2=//p" "$1" | tail -n 1
}
same_words() {  # <a> <b>: the same set of space-separated words
  [ "$(tr ' ' '\n' <<< "$1" | sed '/^$/d' | sort -u)" = "$(tr ' ' '\n' <<< "$2" | sed '/^$/d' | sort -u)" ]
}
# A TOML string value of the shipped configuration (key = "value"; first occurrence).
cfg_value() {  # <file> <key>
  sed -n "s/^$2 = \"\\([^\"]*\\)\".*/\\1/p" "$1" | head -n 1
}
# Highest version of a symbol version prefix the binary needs (e.g. GLIBC_ -> 2.34).
max_symver() {  # <elf> <prefix>
  readelf -V -W "$1" | sed -n "s/.*Name: $2\\([0-9.]*\\).*/\\1/p" | sort -V | tail -n 1
}
# Lower bound of a package in a Depends field ("libc6 (>= 2.34)" -> 2.34).
dep_bound() {  # <depends> <package>
  tr ',' '\n' <<< "$1" | sed -n "s/^ *$2 *(>= *\\([^)]*\\)).*/\\1/p" | head -n 1
}
le() { dpkg --compare-versions "$1" le "$2"; }
not() { ! "$@"; }
depends_has() {  # <depends> <package>: the package is one of the Depends entries
  tr ',' '\n' <<< "$1" | sed 's/^ *//; s/[ (].*//' | grep -qxF "$2"
}
# dpkg-deb -I lists each member as "<n> bytes, <m> lines [*] <name> ...".
has_members() {  # <info.txt> <member...>
  local info=$1 m
  shift
  for m in "$@"; do grep -Eq "^ +[0-9]+ bytes, +[0-9]+ lines( +\*)? +$m( |\$)" "$info" || return 1; done
}
# dpkg-deb -c: root/root owners; 0755 for the binary and directories, 0644 for the rest.
modes_ok() {  # <contents.txt>
  awk '{ n = $6; sub(/^\.\//, "", n)
         want = (n ~ /\/$/) ? "drwxr-xr-x" : (n == "usr/bin/rov_firmware") ? "-rwxr-xr-x" : "-rw-r--r--"
         if ($1 != want || $2 != "root/root") { print "      " n ": " $1 " " $2 ", want " want " root/root"; bad = 1 } }
       END { exit bad }' "$1"
}
# The maintainer script's commands (comments and quoted strings removed) never start,
# restart or enable the service.
no_autostart() {  # <script>
  not grep -Eq 'systemctl +(--[a-z-]+ +)*(start|restart|enable|reload-or-restart|try-restart)\b' \
    <(sed -e 's/#.*//' -e 's/"[^"]*"//g' "$1")
}
# The shipped config is the documented example with another vehicle line, nothing else.
only_vehicle_differs() {  # <example> <shipped>
  local changed
  changed=$(diff "$1" "$2" | grep '^[<>]')
  [ "$(grep -c . <<< "$changed")" = 2 ] && not grep -qv '^[<>] vehicle = ' <<< "$changed"
}

test_deb() {
  local deb=$1
  pkg=$(basename "$deb")
  echo "=== $pkg"
  if ! [ -f "$deb" ]; then
    fail "package file exists"
    return
  fi
  local arch qemu triple machine class
  arch=$(dpkg-deb -f "$deb" Architecture)
  pkg=$arch
  case "$arch" in
    arm64) qemu=qemu-aarch64-static triple=aarch64-linux-gnu machine=AArch64 class=ELF64 ;;
    armhf) qemu=qemu-arm-static triple=arm-linux-gnueabihf machine=ARM class=ELF32 ;;
    amd64) qemu=qemu-x86_64-static triple=x86_64-linux-gnu machine=X86-64 class=ELF64 ;;
    *)
      fail "architecture '$arch' is one of arm64, armhf, amd64"
      return
      ;;
  esac
  local d=$work/$arch
  mkdir -p "$d"

  # --- control fields ---
  local file
  file=$(basename "$deb")
  check "file name ends in _$arch.deb (Architecture field)" test "${file%_"$arch".deb}" != "$file"
  check "Package: rov-firmware" test "$(dpkg-deb -f "$deb" Package)" = rov-firmware
  local version
  version=$(dpkg-deb -f "$deb" Version)
  check "Version '$version' names commit $commit" grep -q "\\.$commit\\(\\.dirty\\)\\?-[0-9]*\$" <<< "$version"
  dpkg-deb -I "$deb" > "$d/info.txt"
  check "dpkg-deb -I lists control, md5sums, conffiles, postinst, prerm, postrm" \
    has_members "$d/info.txt" control md5sums conffiles postinst prerm postrm
  local depends
  depends=$(dpkg-deb -f "$deb" Depends)
  echo "      Depends: $depends"

  # --- data: file list, owners, modes ---
  dpkg-deb -c "$deb" > "$d/contents.txt"
  check "file list is exactly the expected one (dpkg-deb -c)" \
    diff <(sed 's/.* \.\///' "$d/contents.txt" | sort) <(sort <<< "$expected_files")
  check "root/root; /usr/bin/rov_firmware -rwxr-xr-x, directories drwxr-xr-x, other files -rw-r--r--" \
    modes_ok "$d/contents.txt"

  # --- control members ---
  mkdir -p "$d/control"
  dpkg-deb -e "$deb" "$d/control"
  check "conffiles is exactly $cfg and $logrotate_conf" \
    test "$(sort "$d/control/conffiles")" = "$(printf '%s\n' "$cfg" "$logrotate_conf" | sort)"
  check "every file under /etc is a conffile" \
    diff <(grep -v '/$' <<< "$expected_files" | sed -n 's|^etc/|/etc/|p' | sort) <(sort "$d/control/conffiles")
  local s
  for s in postinst prerm postrm; do
    check "$s is mode 0755 and valid sh" bash -c "[ \"\$(stat -c %a '$d/control/$s')\" = 755 ] && sh -n '$d/control/$s'"
    if command -v shellcheck > /dev/null 2>&1; then
      check "$s passes shellcheck" shellcheck -s sh "$d/control/$s"
    fi
  done
  check "postinst neither starts, restarts nor enables the service" no_autostart "$d/control/postinst"
  check "md5sums match the data (dpkg-deb extract + md5sum -c)" \
    bash -c "mkdir -p '$d/md5' && dpkg-deb -x '$deb' '$d/md5' && cd '$d/md5' && md5sum --quiet -c '$d/control/md5sums'"

  # --- dpkg -x into a scratch root ---
  local root=$d/root
  dpkg -x "$deb" "$root"
  check "dpkg -x: /usr/bin/rov_firmware is an executable regular file" test -f "$root/usr/bin/rov_firmware" -a -x "$root/usr/bin/rov_firmware"
  check "dpkg -x: modes of the installed files" \
    test "$(stat -c '%a %n' "$root/usr/bin/rov_firmware" "$root$cfg" "$root/$unit_path" \
      "$root/usr/lib/sysusers.d/rov-firmware.conf" "$root$logrotate_conf" | sed "s| $root| |")" = "755 /usr/bin/rov_firmware
644 $cfg
644 /$unit_path
644 /usr/lib/sysusers.d/rov-firmware.conf
644 $logrotate_conf"

  # --- the binary ---
  local bin=$root/usr/bin/rov_firmware
  readelf -h "$bin" > "$d/elf.txt" 2>&1
  check "binary is $class $machine (matches Architecture $arch)" \
    bash -c "grep -q 'Class: *$class' '$d/elf.txt' && grep -q 'Machine: .*$machine' '$d/elf.txt'"
  if [ "$arch" = armhf ]; then
    check "binary uses the hard-float ABI" grep -q "hard-float ABI" "$d/elf.txt"
  fi
  check "binary is stripped (no .symtab)" bash -c "! readelf -S -W '$bin' | grep -q ' \\.symtab '"
  # Depends covers what the binary needs: every NEEDED library belongs to a listed package,
  # and the highest symbol versions are within the listed lower bounds.
  local needed lib owner ok=0
  needed=$(readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
  for lib in $needed; do
    case "$lib" in
      libc.so.6 | libm.so.6) owner=libc6 ;;
      libstdc++.so.6) owner=libstdc++6 ;;
      libgcc_s.so.1) owner=libgcc-s1 ;;
      *) owner="" ;;
    esac
    if [ -z "$owner" ] || ! depends_has "$depends" "$owner"; then
      echo "      NEEDED $lib: no package in Depends"
      ok=1
    fi
  done
  check "every NEEDED library ($(tr '\n' ' ' <<< "$needed" | sed 's/ $//')) is covered by Depends" test $ok -eq 0
  local glibc glibcxx cxxabi gcc
  glibc=$(max_symver "$bin" GLIBC_)
  glibcxx=$(max_symver "$bin" GLIBCXX_)
  cxxabi=$(max_symver "$bin" CXXABI_)
  gcc=$(max_symver "$bin" GCC_)
  check "GLIBC_$glibc <= libc6 (>= $(dep_bound "$depends" libc6))" le "$glibc" "$(dep_bound "$depends" libc6)"
  check "GCC_$gcc <= libgcc-s1 (>= $(dep_bound "$depends" libgcc-s1))" le "${gcc:-0}" "$(dep_bound "$depends" libgcc-s1)"
  # libstdc++6 of GCC 12 provides up to GLIBCXX_3.4.30 and CXXABI_1.3.13.
  local stdcxx
  stdcxx=$(dep_bound "$depends" 'libstdc++6')
  check "GLIBCXX_$glibcxx, CXXABI_$cxxabi within libstdc++6 (>= $stdcxx)" \
    bash -c "[ '$stdcxx' = 12 ] && dpkg --compare-versions '$glibcxx' le 3.4.30 && dpkg --compare-versions '$cxxabi' le 1.3.13"
  check "Depends names adduser (postinst fallback)" depends_has "$depends" adduser

  # --- the shipped configuration ---
  local c=$root$cfg
  check "shipped config differs from firmware/rov_firmware.toml in the vehicle line only" \
    only_vehicle_differs "$repo/firmware/rov_firmware.toml" "$c"
  local vehicle sock log
  vehicle=$(cfg_value "$c" vehicle)
  sock=$(cfg_value "$c" command_socket)
  log=$(cfg_value "$c" telemetry_log)
  state=$(cfg_value "$c" state_file)
  check "config: vehicle $vehicle is absolute and in the package" test "${vehicle#/}" != "$vehicle" -a -f "$root$vehicle"
  check "config: vehicle file is the repository's $(basename "$vehicle")" cmp -s "$root$vehicle" "$repo/sim_host/vehicles/$(basename "$vehicle")"
  check "config: CAN interface can0, MRU /dev/ttyUSB0" \
    test "$(cfg_value "$c" interface) $(cfg_value "$c" device)" = "can0 /dev/ttyUSB0"

  # --- the systemd unit ---
  local u=$root/$unit_path
  check "unit: Type=notify" test "$(unit_value "$u" Type)" = notify
  check "unit: ExecStart=/usr/bin/rov_firmware --config $cfg" test "$(unit_value "$u" ExecStart)" = "/usr/bin/rov_firmware --config $cfg"
  check "unit: WatchdogSec set (a stalled loop is restarted)" grep -Eq '^[0-9]+(ms|s)?$' <<< "$(unit_value "$u" WatchdogSec)"
  check "unit: Restart=on-failure" test "$(unit_value "$u" Restart)" = on-failure
  check "unit: User=rov Group=rov SupplementaryGroups=dialout" \
    test "$(unit_value "$u" User) $(unit_value "$u" Group) $(unit_value "$u" SupplementaryGroups)" = "rov rov dialout"
  check "unit: AmbientCapabilities is exactly CAP_SYS_NICE CAP_IPC_LOCK" \
    same_words "$(unit_value "$u" AmbientCapabilities)" "CAP_SYS_NICE CAP_IPC_LOCK"
  check "unit: CapabilityBoundingSet is exactly CAP_SYS_NICE CAP_IPC_LOCK" \
    same_words "$(unit_value "$u" CapabilityBoundingSet)" "CAP_SYS_NICE CAP_IPC_LOCK"
  check "unit: RestrictAddressFamilies is exactly AF_UNIX AF_CAN AF_INET AF_INET6" \
    same_words "$(unit_value "$u" RestrictAddressFamilies)" "AF_UNIX AF_CAN AF_INET AF_INET6"
  check "unit: IPAddressDeny=any, IPAddressAllow= localhost and the tether subnet only" \
    test "$(unit_value "$u" IPAddressDeny) / $(unit_value "$u" IPAddressAllow)" = "any / localhost 192.168.2.0/24"
  check "unit: NoNewPrivileges ProtectHome PrivateTmp yes, ProtectSystem strict, RestrictRealtime not yes" \
    test "$(unit_value "$u" NoNewPrivileges) $(unit_value "$u" ProtectHome) $(unit_value "$u" PrivateTmp) $(unit_value "$u" ProtectSystem) $(unit_value "$u" RestrictRealtime)" = "yes yes yes strict no"
  check "unit: command socket $sock is in RuntimeDirectory=$(unit_value "$u" RuntimeDirectory)" \
    test "$(dirname "$sock")" = "/run/$(unit_value "$u" RuntimeDirectory)"
  check "unit: telemetry log $log is in LogsDirectory=$(unit_value "$u" LogsDirectory)" \
    test "$(dirname "$log")" = "/var/log/$(unit_value "$u" LogsDirectory)"
  check "unit: learned estimates $state are in StateDirectory=$(unit_value "$u" StateDirectory)" \
    test "$(dirname "$state")" = "/var/lib/$(unit_value "$u" StateDirectory)"
  check "unit: [Install] WantedBy=multi-user.target" test "$(unit_value "$u" WantedBy)" = multi-user.target

  # systemd-analyze verify: on a copy whose ExecStart names the binary in the scratch root
  # (verify checks that the binary exists and is executable; --root= would need the whole
  # systemd unit tree, sysinit.target etc., inside the scratch root). Only ExecStart differs.
  mkdir -p "$d/verify/ok" "$d/verify/typo" "$d/verify/nobin"
  sed "s|^ExecStart=/usr/bin/rov_firmware |ExecStart=$root/usr/bin/rov_firmware |" "$u" > "$d/verify/ok/rov-firmware.service"
  check "verify copy differs from the unit in ExecStart only" \
    test "$(diff "$u" "$d/verify/ok/rov-firmware.service" | grep -c '^[<>]')" = 2
  if verify_unit "$d/verify/ok/rov-firmware.service" "$d/verify/ok.log"; then
    pass "systemd-analyze verify: exit 0, no warnings"
  else
    fail "systemd-analyze verify: $(head -c 2000 "$d/verify/ok.log")"
  fi
  # Negative controls: the same check must reject a misspelt key and a missing binary.
  sed 's/^WatchdogSec=/WatchdogSek=/' "$d/verify/ok/rov-firmware.service" > "$d/verify/typo/rov-firmware.service"
  sed "s|^ExecStart=$root/usr/bin/rov_firmware |ExecStart=$root/usr/bin/rov_firmware_missing |" \
    "$d/verify/ok/rov-firmware.service" > "$d/verify/nobin/rov-firmware.service"
  check "negative control: the verify check rejects a unit with a misspelt key" \
    not verify_unit "$d/verify/typo/rov-firmware.service" "$d/verify/typo.log"
  check "negative control: the verify check rejects a unit whose binary is missing" \
    not verify_unit "$d/verify/nobin/rov-firmware.service" "$d/verify/nobin.log"
  # Exposure score (0 = locked down, 10 = unprotected; --threshold is in tenths): fails above
  # the 2.0 README records (systemd 252), so any loosening of the unit shows here.
  systemd-analyze security --offline=yes --threshold=20 "$d/verify/ok/rov-firmware.service" > "$d/verify/security.log" 2>&1
  local src=$?
  check "systemd-analyze security: $(grep -o 'exposure level for [^:]*: [0-9.]*' "$d/verify/security.log" | sed 's/.*: //') <= 2.0" test $src -eq 0

  # --- the logrotate snippet: the telemetry log, SIGHUP to the main process afterwards ---
  local lr=$root$logrotate_conf
  check "logrotate: the snippet rotates the shipped config's telemetry log $log" grep -qx "$log {" "$lr"
  check "logrotate: postrotate sends SIGHUP to the main process of rov-firmware.service, never fails" \
    grep -qx ' *systemctl kill --kill-whom=main -s HUP rov-firmware.service >/dev/null 2>&1 || true' "$lr"
  if command -v logrotate > /dev/null 2>&1; then
    mkdir -p "$d/logrotate"
    if logrotate_parses "$lr" "$d/logrotate/ok.log"; then
      pass "logrotate -d $logrotate_conf: exit 0, no errors"
    else
      fail "logrotate -d $logrotate_conf: $(head -c 2000 "$d/logrotate/ok.log")"
    fi
    check "logrotate -d: $log daily, 14 kept" \
      grep -Eq "^rotating pattern: $log +after 1 days \(14 rotations\)\$" "$d/logrotate/ok.log"
    # Negative control: the same check must reject a misspelt directive.
    sed 's/^\( *\)delaycompress$/\1delaycompres/' "$lr" > "$d/logrotate/typo"
    check "negative control: the logrotate check rejects a snippet with a misspelt directive" \
      not logrotate_parses "$d/logrotate/typo" "$d/logrotate/typo.log"
  else
    echo "SKIP [$pkg] logrotate -d of $logrotate_conf (logrotate not installed)"
  fi

  # --- the service user: the package's postinst (DPKG_ROOT mode) in a scratch root ---
  local ur=$d/users
  mkdir -p "$ur/etc" "$ur/usr/lib/sysusers.d"
  cp "$root/usr/lib/sysusers.d/rov-firmware.conf" "$ur/usr/lib/sysusers.d/"
  if DPKG_ROOT=$ur sh "$d/control/postinst" configure "" > "$d/postinst.log" 2>&1; then
    pass "postinst configure (DPKG_ROOT) exits 0"
  else
    fail "postinst configure (DPKG_ROOT): $(cat "$d/postinst.log")"
  fi
  check "user rov: system uid, no login shell" \
    bash -c "awk -F: '\$1 == \"rov\" && \$3 < 1000 && \$7 ~ /nologin\$/ { f = 1 } END { exit !f }' '$ur/etc/passwd'"
  check "user rov is in group dialout, group rov exists" \
    bash -c "grep -Eq '^dialout:[^:]*:[0-9]+:(.*,)?rov(,|\$)' '$ur/etc/group' && grep -q '^rov:' '$ur/etc/group'"
  mkdir -p "$ur/etc/systemd/system/multi-user.target.wants"
  ln -sf /lib/systemd/system/rov-firmware.service "$ur/etc/systemd/system/multi-user.target.wants/rov-firmware.service"
  check "prerm remove and postrm purge (DPKG_ROOT) exit 0, purge drops the enable link" \
    bash -c "DPKG_ROOT='$ur' sh '$d/control/prerm' remove && DPKG_ROOT='$ur' sh '$d/control/postrm' purge &&
             ! [ -L '$ur/etc/systemd/system/multi-user.target.wants/rov-firmware.service' ]"

  # --- a real dpkg install and purge into a scratch root (dpkg --root, scripts run with
  # DPKG_ROOT by --force-script-chrootless; Depends are not in that root's database) ---
  if [ "$(id -u)" -eq 0 ]; then
    local dr=$d/dpkg-root
    mkdir -p "$dr/var/lib/dpkg/info" "$dr/var/lib/dpkg/updates" "$dr/var/lib/dpkg/triggers" "$dr/etc" \
      "$dr/usr/lib/sysusers.d"
    touch "$dr/var/lib/dpkg/status" "$dr/var/lib/dpkg/available"
    local dpkg_r=(dpkg --root="$dr" --force-script-chrootless --force-depends --log=/dev/null)
    [ "$arch" = "$(dpkg --print-architecture)" ] || "${dpkg_r[@]}" --add-architecture "$arch"
    if "${dpkg_r[@]}" -i "$deb" > "$d/dpkg-install.log" 2>&1; then
      pass "dpkg --root -i installs"
    else
      fail "dpkg --root -i: $(tail -n 5 "$d/dpkg-install.log")"
    fi
    check "dpkg --root: installed, conffiles registered, user rov created" \
      bash -c "\"\$@\" -s rov-firmware > '$d/dpkg-status.txt' 2>&1 && grep -q '^Status: install ok installed' '$d/dpkg-status.txt' &&
               grep -q '^ $cfg [0-9a-f]\\{32\\}' '$d/dpkg-status.txt' && grep -q '^ $logrotate_conf [0-9a-f]\\{32\\}' '$d/dpkg-status.txt' &&
               grep -q '^rov:' '$dr/etc/passwd' && [ -x '$dr/usr/bin/rov_firmware' ]" \
      _ "${dpkg_r[@]}"
    if "${dpkg_r[@]}" -P rov-firmware > "$d/dpkg-purge.log" 2>&1; then
      pass "dpkg --root -P purges"
    else
      fail "dpkg --root -P: $(tail -n 5 "$d/dpkg-purge.log")"
    fi
    check "dpkg --root: after purge no package file and no conffile is left" \
      bash -c "! [ -e '$dr/usr/bin/rov_firmware' ] && ! [ -e '$dr$cfg' ] && ! [ -e '$dr$logrotate_conf' ] && ! [ -e '$dr/$unit_path' ]"
  else
    echo "SKIP [$pkg] dpkg --root install/purge (needs root)"
  fi

  # --- the binary from the package, with the scratch root as its whole file system ---
  # A chroot into the scratch root: the binary runs under the static qemu copied in (natively
  # on this machine's own architecture), with the control computer's runtime (the dynamic
  # loader and the NEEDED libraries: libc6, libstdc++6, libgcc-s1) copied from the cross
  # toolchain's /usr/<triple>/lib to where the target has them, after the file checks above.
  # So /etc/rov-firmware/rov_firmware.toml and the vehicle file it names are the package's.
  # qemu-user's -L prefix alone does not do it for armhf: qemu 7.2 looks up the paths of
  # open/openat/newfstatat in the prefix first, but not those of statx, and 32-bit glibc 2.36
  # stat()s with statx, so the configuration would be looked for on the host (-L works for
  # arm64, whose glibc uses newfstatat). chroot needs root, else a user namespace
  # (unshare -r); without either, -L (armhf's configuration checks are then skipped).
  local native=0 rt=/usr/$triple/lib mode=prefix
  [ "$arch" = "$(dpkg --print-architecture)" ] && native=1 rt=/lib/$triple
  if [ $native -eq 0 ] && ! command -v "$qemu" > /dev/null 2>&1; then
    fail "$qemu found (qemu-user-static)"
    return
  fi
  if [ "$(id -u)" -eq 0 ]; then
    mode=chroot
  elif unshare -r true 2> /dev/null; then
    mode=userns
  fi
  local interp
  interp=$(readelf -l "$bin" | sed -n 's/.*Requesting program interpreter: \(.*\)]/\1/p')
  mkdir -p "$root/lib/$triple" "$root$(dirname "$interp")"
  if [ $native -eq 1 ]; then cp -L "$interp" "$root$interp"; else cp -L "$rt/$(basename "$interp")" "$root$interp"; fi
  for lib in $needed; do cp -L "$rt/$lib" "$root/lib/$triple/$lib"; done
  [ $native -eq 1 ] || cp "$(command -v "$qemu")" "$root/qemu-user-static"
  local how
  case $mode in
    chroot) how=chroot ;;
    userns) how="unshare -r chroot" ;;
    *) how="$qemu -L" ;;
  esac
  if [ $mode != prefix ]; then
    if [ $native -eq 1 ]; then how="$how, native"; else how="$how, $qemu"; fi
  fi
  in_root() {  # <args...>: the packaged binary, with the scratch root as /
    local exe=(/usr/bin/rov_firmware)
    [ $native -eq 1 ] || exe=(/qemu-user-static /usr/bin/rov_firmware)
    case $mode in
      chroot) chroot "$root" "${exe[@]}" "$@" ;;
      userns) unshare -r chroot "$root" "${exe[@]}" "$@" ;;
      *) "$qemu" -L "$root" "$root/usr/bin/rov_firmware" "$@" ;;
    esac
  }
  local out rc
  out=$(in_root --version 2>&1)
  rc=$?
  echo "      $out"
  check "--version ($how): exit 0, names commit $commit" \
    bash -c "[ $rc -eq 0 ] && grep -q '^rov_firmware [0-9.]* (commit $commit\\(-dirty\\)\\?)\$' <<< \"\$1\"" _ "$out"
  if [ $mode = prefix ] && [ "$arch" = armhf ]; then
    echo "SKIP [$pkg] --check-config in the scratch root (armhf needs chroot: run as root or allow unshare -r)"
    return
  fi
  out=$(in_root --check-config "$cfg" 2>&1)
  rc=$?
  echo "      $out"
  check "--check-config $cfg ($how): exit 0, vehicle, can0, /dev/ttyUSB0" \
    bash -c "[ $rc -eq 0 ] && grep -q '^$cfg: ok (vehicle .*, 8 thrusters, DOFs roll,pitch,yaw, CAN can0 node 10, MRU /dev/ttyUSB0 at 115200 baud)\$' <<< \"\$1\"" _ "$out"
  # Negative controls: the configuration really comes from the scratch root, and a broken
  # one fails.
  if ! [ -e "$cfg" ]; then
    if [ $native -eq 1 ]; then
      "$bin" --check-config "$cfg" > /dev/null 2>&1
    else
      "$qemu" -L "/usr/$triple" "$bin" --check-config "$cfg" > /dev/null 2>&1
    fi
    check "negative control: outside the scratch root --check-config $cfg fails (exit 2)" test $? -eq 2
  else
    echo "SKIP [$pkg] negative control outside the scratch root ($cfg exists on this machine)"
  fi
  sed 's|^vehicle = "[^"]*"|vehicle = "/usr/share/rov-firmware/vehicles/missing.toml"|' "$c" > "$root/etc/rov-firmware/broken.toml"
  out=$(in_root --check-config /etc/rov-firmware/broken.toml 2>&1)
  rc=$?
  check "negative control: a config naming a missing vehicle fails (exit 2, file:line: firmware.vehicle)" \
    bash -c "[ $rc -eq 2 ] && grep -q '^rov_firmware: /etc/rov-firmware/broken.toml:[0-9]*: firmware.vehicle: ' <<< \"\$1\"" _ "$out"
  in_root --bogus > /dev/null 2>&1
  check "negative control: an unknown flag exits 2" test $? -eq 2
}

for deb in "$@"; do test_deb "$deb"; done
pkg=all
echo "package tests: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
