#!/usr/bin/env bash
# The fresh-machine check: the README's commands, run verbatim, in a pristine Debian 12 root.
#
#   tests/fresh/fresh_machine.sh [--suite] [--keep] [--repo DIR]
#
# A developer's or CI's machine keeps whatever earlier sessions installed, so a clean clone
# passing there proves nothing about a newcomer's machine. This check makes one:
#   1. a `debootstrap --variant=minbase bookworm` root (Debian's packages only), built once
#      and cached as the untouched tarball $ROV_FRESH_CACHE/bookworm-minbase.tar
#      (default /var/cache/rov-fresh-root); every run unpacks a new copy of it;
#   2. this machine's package-source configuration copied in, as a fresh machine of this kind
#      has it: Debian's apt sources and apt.conf.d snippets, /etc/pip.conf, the CA certificates
#      this machine trusts, resolv.conf, and the pip/TLS variables of the environment;
#   3. a clone of the committed HEAD of --repo (default: this repository) in /root/rov;
#   4. README command 1 (the first ```sh block of README.md, via readme_command.sh), verbatim,
#      as root in a chroot; then what it promises: six caseN.csv and six caseN.png in
#      out/paper and the paper-claims table printed, every claim holding;
#   5. with --suite, README command 2 (the whole suite, every ctest tier) in the same root.
#      Its VM tiers (tests/vcan/with_vcan.sh) share the root they run in, here the fresh root,
#      so they too see only what tests/install_deps.sh installed (systemd, logrotate, ...).
# Downloaded .deb files are kept between runs in $ROV_FRESH_CACHE/apt-archives (a package
# cache, as apt-cacher keeps one: every package is still unpacked and configured afresh).
# Needs root (debootstrap, chroot, mounts). Exit status: 0 pass; 1 a README command or a
# promise failed (the log says which); 2 bad usage; 3 the root could not be made.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
SUITE=0
KEEP=0
while (($#)); do
  case $1 in
    --suite) SUITE=1 ;;
    --keep) KEEP=1 ;;
    --repo) shift; REPO=$(cd "${1:?--repo needs a directory}" && pwd) ;;
    -h | --help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "fresh_machine: unknown option '$1' (usage: fresh_machine.sh [--suite] [--keep] [--repo DIR])" >&2; exit 2 ;;
  esac
  shift
done
say() { printf 'fresh_machine: %s\n' "$*"; }
die3() { printf 'fresh_machine: %s\n' "$*" >&2; exit 3; }
[[ $(id -u) == 0 ]] || die3 "needs root (debootstrap, chroot, bind mounts)"
git -C "$REPO" rev-parse --verify -q HEAD >/dev/null || die3 "$REPO is not a git repository with a commit"

CACHE=${ROV_FRESH_CACHE:-/var/cache/rov-fresh-root}
TARBALL=$CACHE/bookworm-minbase.tar
MIRROR=${ROV_FRESH_MIRROR:-http://deb.debian.org/debian}
mkdir -p "$CACHE/apt-archives/partial"

# ------------------------------------------------------------------ 1. the pristine root
if [[ ! -s $TARBALL ]]; then
  if ! command -v debootstrap >/dev/null; then
    say "installing debootstrap on this machine"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap >/dev/null 2>&1 ||
      { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap >/dev/null; } ||
      die3 "cannot install debootstrap"
  fi
  t0=$(date +%s)
  stage=$(mktemp -d /var/tmp/rov-debootstrap.XXXXXX)
  say "debootstrap --variant=minbase bookworm from $MIRROR"
  if ! debootstrap --variant=minbase bookworm "$stage" "$MIRROR" >"$stage.log" 2>&1; then
    tail -n 20 "$stage.log" >&2
    rm -rf "$stage" "$stage.log"
    die3 "debootstrap failed"
  fi
  tar -C "$stage" --numeric-owner -cf "$TARBALL.tmp" . && mv "$TARBALL.tmp" "$TARBALL"
  rm -rf "$stage" "$stage.log"
  say "pristine root cached as $TARBALL ($(du -h "$TARBALL" | cut -f1), $(($(date +%s) - t0)) s)"
fi

WORK=$(mktemp -d /var/tmp/rov-fresh.XXXXXX)
ROOT=$WORK/root
MOUNTS=()
cleanup() {
  local i
  for ((i = ${#MOUNTS[@]} - 1; i >= 0; i--)); do umount -l "${MOUNTS[i]}" 2>/dev/null || true; done
  if [[ $KEEP == 1 ]]; then say "kept $ROOT"; else rm -rf --one-file-system "$WORK"; fi
}
trap cleanup EXIT
mkdir -p "$ROOT"
tar -C "$ROOT" --numeric-owner -xf "$TARBALL" || die3 "cannot unpack $TARBALL"

# --------------------------------------------------- 2. this machine's package sources
rm -f "$ROOT/etc/apt/sources.list"
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
  [[ -f $f ]] || continue
  # Debian's own archives only: third-party lists need keyrings a fresh machine lacks.
  grep -qE 'deb\.debian\.org|security\.debian\.org' "$f" || continue
  mkdir -p "$ROOT$(dirname "$f")" && cp "$f" "$ROOT$f"
done
for f in /etc/apt/apt.conf.d/*; do
  [[ -f $f ]] || continue
  case $(basename "$f") in docker-clean | *autoremove* | 20packagekit | 50appstream) continue ;; esac
  cp "$f" "$ROOT/etc/apt/apt.conf.d/"
done
[[ -f /etc/pip.conf ]] && cp /etc/pip.conf "$ROOT/etc/pip.conf"
mkdir -p "$ROOT/etc/ssl/certs" "$ROOT/usr/local/share/ca-certificates"
cp /etc/ssl/certs/ca-certificates.crt "$ROOT/etc/ssl/certs/" 2>/dev/null || true
cp -r /usr/local/share/ca-certificates/. "$ROOT/usr/local/share/ca-certificates/" 2>/dev/null || true
[[ -d /opt/wheels ]] && mkdir -p "$ROOT/opt/wheels" && cp -r /opt/wheels/. "$ROOT/opt/wheels/"
cp -L /etc/resolv.conf "$ROOT/etc/resolv.conf"
cp /etc/hosts "$ROOT/etc/hosts"

bind() {  # bind SRC DST [ro]
  mkdir -p "$2"
  mount --bind "$1" "$2" || die3 "cannot bind $1 on $2"
  MOUNTS+=("$2")
}
mount -t proc proc "$ROOT/proc" && MOUNTS+=("$ROOT/proc") || die3 "cannot mount /proc"
bind /sys "$ROOT/sys"
bind /dev "$ROOT/dev"
bind /dev/pts "$ROOT/dev/pts"
mount -t tmpfs -o mode=1777 shm "$ROOT/dev/shm" && MOUNTS+=("$ROOT/dev/shm") || die3 "cannot mount /dev/shm"
bind "$CACHE/apt-archives" "$ROOT/var/cache/apt/archives"

# ------------------------------------------------------------------- 3. the repository
git clone -q "$REPO" "$ROOT/root/rov" || die3 "cannot clone $REPO"
rev=$(git -C "$ROOT/root/rov" rev-parse --short HEAD)
cmd1=$("$HERE/readme_command.sh" 1 "$ROOT/root/rov/README.md") || die3 "README has no first sh block"
cmd2=$("$HERE/readme_command.sh" 2 "$ROOT/root/rov/README.md") || die3 "README has no second sh block"

# A newcomer's login environment, plus this machine's pip/TLS settings.
envs=(HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 TERM=dumb)
while IFS= read -r v; do envs+=("$v"); done < <(env | grep -E '^(PIP_[A-Z_]*|SSL_CERT_[A-Z]*|REQUESTS_CA_BUNDLE|CURL_CA_BUNDLE|[a-z]*_proxy|[A-Z]*_PROXY)=' || true)
in_root() { chroot "$ROOT" /usr/bin/env -i "${envs[@]}" /bin/bash -c "cd /root/rov && $1"; }

say "fresh Debian 12 minbase root, $(chroot "$ROOT" dpkg-query -W -f='.\n' | wc -l) packages; repository at $rev"
# run_readme N COMMAND: README command N, verbatim, in the root, logged to $WORK/cmdN.log; its
# time in $elapsed [s]. On failure: exit 1, with the lines of the log that name a missing
# program or module (the usual cause on a fresh root).
run_readme() {
  local t0 rc
  say "README command $1, verbatim: $2"
  t0=$(date +%s)
  set +e
  in_root "$2" 2>&1 | tee "$WORK/cmd$1.log"
  rc=${PIPESTATUS[0]}
  set -e
  elapsed=$(($(date +%s) - t0))
  [[ $rc == 0 ]] && return 0
  say "FAIL: README command $1 exited $rc after $elapsed s on the fresh root"
  grep -hoE "No such file or directory: '[^']+'|command not found: [^ ]+|[^ :]+: (command )?not found|No module named '[^']+'|Could NOT find [A-Za-z0-9_]+|Could not find [A-Za-z0-9_]+ using the following names: [^ ]+" \
    "$WORK/cmd$1.log" | sort | uniq -c | sed 's/^/fresh_machine:   /' || true
  exit 1
}
run_readme 1 "$cmd1"
t1e=$elapsed
fail=0
for n in 1 2 3 4 5 6; do
  for ext in csv png; do
    f=$ROOT/root/rov/out/paper/case$n.$ext
    if [[ ! -s $f ]]; then say "FAIL: README command 1 promises out/paper/case$n.$ext: missing or empty"; fail=1; fi
  done
  f=$ROOT/root/rov/out/paper/case$n.csv
  if [[ -s $f && $(head -n 1 "$f") != "t,r,psi_d,psi,tau_c,tau,m_hat,d_hat,f_a" ]]; then
    say "FAIL: out/paper/case$n.csv: header is '$(head -n 1 "$f")'"; fail=1
  fi
  f=$ROOT/root/rov/out/paper/case$n.png
  if [[ -s $f && $(head -c 8 "$f" | od -An -tx1 | tr -d ' \n') != 89504e470d0a1a0a ]]; then
    say "FAIL: out/paper/case$n.png is not a PNG"; fail=1
  fi
done
claims=$(sed -n "/^the paper's claims on these runs:/,\$p" "$WORK/cmd1.log" | tail -n +2 | grep -cE 'holds|FAILS' || true)
if ! grep -q "^the paper's claims on these runs:" "$WORK/cmd1.log" || [[ $claims == 0 ]]; then
  say "FAIL: README command 1 printed no paper-claims table"; fail=1
elif grep -A "$claims" "^the paper's claims on these runs:" "$WORK/cmd1.log" | grep -q FAILS; then
  say "FAIL: a paper claim fails on these runs"; fail=1
fi
((fail == 0)) || exit 1
say "README command 1 passed on the fresh root in $t1e s: six CSVs and six PNGs in out/paper, $claims claims, all holding"

if [[ $SUITE == 1 ]]; then
  run_readme 2 "$cmd2"
  say "README command 2 passed on the fresh root in $elapsed s"
fi
say "passed"
