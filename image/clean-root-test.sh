#!/usr/bin/env bash
# Installs the rangesift .deb into a clean Debian 12 root and runs it there: catches runtime dependencies the
# build machine hides (a library installed here as a -dev dependency, but missing from Depends:).
#   image/clean-root-test.sh --deb build/release/rangesift_0.1.0-1_amd64.deb [--out build/clean-root]
# Steps: base root (mmdebstrap --variant=apt + systemd, cached as a tarball under <out>/cache/), apt-get install
# of the .deb from the Debian mirror (downloaded packages cached in <out>/apt-archives), checks of what the
# postinst did, `ldd` of every packaged ELF file inside the root, the installed unit's ExecStart= under
# tests/package/run_unit.py (chroot, User=rangesift, real NOTIFY_SOCKET, READY=1 + WATCHDOG=1, inside a network
# namespace with only lo), image/check-units.sh on the installed units, a systemd-nspawn boot of the root in which
# systemd itself runs the sandboxed service on the demo config (READY + watchdog checked by
# rangesift-bootcheck.service), then remove + purge.
# The root stays in <out>/root for inspection. As root.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root_dir=$(cd "$here/.." && pwd)
deb=""
out="$root_dir/build/clean-root"
mirror="${RANGESIFT_DEBIAN_MIRROR:-http://deb.debian.org/debian}"
while [ $# -gt 0 ]; do
  case "$1" in
    --deb) deb=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "clean-root-test.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "clean-root-test.sh: must run as root (mmdebstrap, chroot)" >&2; exit 1; }
[ -f "$deb" ] || { echo "clean-root-test.sh: --deb '$deb': no such file" >&2; exit 2; }
deb=$(cd "$(dirname "$deb")" && pwd)/$(basename "$deb")
arch=$(dpkg-deb -f "$deb" Architecture)
[ "$arch" = "$(dpkg --print-architecture)" ] || { echo "clean-root-test.sh: $deb is $arch, not the host's architecture" >&2; exit 2; }

log() { printf '[clean-root %s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
fail() { echo "clean-root-test.sh: FAIL: $*" >&2; exit 1; }

recipe=1  # bump when the mmdebstrap call changes
key=$(printf '%s|%s|%s' "$recipe" "$mirror" "$arch" | sha256sum | cut -c1-16)
cache="$out/cache/base-$arch-$key.tar"
root="$out/root"
archives="$out/apt-archives"
mkdir -p "$out/cache" "$archives/partial"

if [ ! -f "$cache" ]; then
  log "base: mmdebstrap bookworm $arch (variant apt + systemd)"
  t0=$SECONDS
  # apt lists are kept so the .deb's dependencies resolve without an apt-get update on every run.
  mmdebstrap --mode=root --variant=apt --arch="$arch" --format=tar \
    --aptopt='APT::Install-Recommends "false"' --include=systemd --skip=cleanup/apt/lists \
    bookworm "$cache.tmp" "$mirror"
  mv "$cache.tmp" "$cache"
  log "base: $((SECONDS - t0)) s"
fi

unmount_all() {
  for m in "$root/var/cache/apt/archives" "$root/proc" "$root/dev" "$root/sys"; do
    mountpoint -q "$m" && umount -l "$m"
  done
  return 0
}
trap unmount_all EXIT
unmount_all
rm -rf "$root"
mkdir -p "$root"
tar -C "$root" --numeric-owner -xpf "$cache"
mount -t proc proc "$root/proc"
mount --bind /dev "$root/dev"
mount -t sysfs sysfs "$root/sys"
mount --bind "$archives" "$root/var/cache/apt/archives"
cp /etc/resolv.conf "$root/etc/resolv.conf"
in_root() { chroot "$root" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8 "$@"; }

log "install: apt-get install ./$(basename "$deb")"
t0=$SECONDS
cp "$deb" "$root/tmp/"
in_root apt-get install -y -q --no-install-recommends "/tmp/$(basename "$deb")" > "$out/apt-install.log" 2>&1 ||
  { tail -30 "$out/apt-install.log" >&2; fail "apt-get install of the package failed (log: $out/apt-install.log)"; }
log "install: $((SECONDS - t0)) s"

log "postinst: user, groups, directories, conffiles, enabled unit"
in_root id rangesift | grep -q '(video)' || fail "rangesift user is not in group video: $(in_root id rangesift)"
in_root id rangesift | grep -q '(plugdev)' || fail "rangesift user is not in group plugdev: $(in_root id rangesift)"
[ "$(in_root stat -c %U:%G:%a /var/lib/rangesift/recordings)" = rangesift:rangesift:750 ] ||
  fail "/var/lib/rangesift/recordings: $(in_root stat -c %U:%G:%a /var/lib/rangesift/recordings)"
conffiles=$(in_root dpkg-query -W -f='${Conffiles}' rangesift)
if [ -f "$root/etc/rangesift/rangesift.toml" ]; then
  printf '%s\n' "$conffiles" | grep -q ' /etc/rangesift/rangesift.toml ' || fail "rangesift.toml is not a conffile"
fi
[ -L "$root/etc/systemd/system/multi-user.target.wants/rangesift.service" ] || fail "rangesift.service not enabled"

log "ldd: every packaged ELF file resolves all its libraries inside the clean root"
missing=0
while read -r f; do
  [ -f "$root$f" ] || continue
  head -c4 "$root$f" | grep -q 'ELF' || continue
  if in_root ldd "$f" 2>&1 | grep -q 'not found'; then
    echo "  $f:" >&2
    in_root ldd "$f" | grep 'not found' | sed 's/^/    /' >&2
    missing=1
  else
    echo "  $f: ok"
  fi
done < <(in_root dpkg -L rangesift)
[ "$missing" = 0 ] || fail "libraries missing in the clean root: a runtime dependency is not declared"

if [ -x "$root/usr/sbin/rangesiftd" ]; then
  log "run: the installed unit's ExecStart on the demo config (chroot, User=rangesift, own network namespace)"
  # Results go to 127.0.0.1 inside the namespace; nothing leaves the machine.
  unshare -n sh -c 'ip link set lo up && exec "$@"' sh \
    python3 "$root_dir/tests/package/run_unit.py" --root "$root" /lib/systemd/system/rangesift.service \
      --env RANGESIFT_CONFIG=/usr/share/rangesift/demo.toml --expect-udp 47800 \
      --log "$out/rangesiftd.log" || fail "rangesiftd did not run from the installed unit (log: $out/rangesiftd.log)"
else
  log "run: SKIPPED: the package has no /usr/sbin/rangesiftd"
fi

log "units: systemd-analyze verify + security"
"$here/check-units.sh" "$root" || fail "unit checks"

if [ -x "$root/usr/sbin/rangesiftd" ] && [ "${RANGESIFT_SKIP_NSPAWN:-0}" != 1 ] && command -v systemd-nspawn >/dev/null; then
  # The real thing on amd64: systemd boots the clean root in a container (own network namespace), starts
  # rangesift.service with all of its sandboxing on the demo config, and rangesift-bootcheck.service waits for
  # READY + three watchdog periods, prints the verdict and powers the container off. Always under timeout -k: a
  # container that falls into rescue mode keeps running.
  log "boot: systemd-nspawn -b, rangesift.service on the demo config under systemd"
  unmount_all
  printf 'RANGESIFT_CONFIG=/usr/share/rangesift/demo.toml\n' > "$root/etc/default/rangesift"
  touch "$root/etc/rangesift/bootcheck"
  install -m 0644 "$here/systemd/rangesift-bootcheck.service" "$root/etc/systemd/system/"
  install -m 0755 "$here/systemd/rangesift-bootcheck.sh" "$root/usr/local/sbin/rangesift-bootcheck"
  ln -sf /etc/systemd/system/rangesift-bootcheck.service "$root/etc/systemd/system/multi-user.target.wants/"
  # RouDi too (when packaged), so the boot check sees the daemon start its tap publisher helper under the sandbox.
  roudi_wants="$root/etc/systemd/system/multi-user.target.wants/rangesift-roudi.service"
  [ ! -f "$root/lib/systemd/system/rangesift-roudi.service" ] || ln -sf /lib/systemd/system/rangesift-roudi.service "$roudi_wants"
  t0=$SECONDS
  timeout -k 10 "${RANGESIFT_NSPAWN_TIMEOUT:-180}" systemd-nspawn -q -D "$root" -b --register=no --keep-unit \
    --private-network < /dev/null > "$out/nspawn-console.log" 2>&1 || true
  verdict=$(tr -d '\r' < "$out/nspawn-console.log" | sed 's/\x1b\[[0-9;]*m//g' | grep -a 'RANGESIFT-BOOTCHECK' || true)
  printf '%s\n' "$verdict" | sed 's/^/  /'
  printf '%s\n' "$verdict" | grep -q 'RANGESIFT-BOOTCHECK PASS' ||
    { tail -40 "$out/nspawn-console.log" >&2; fail "container boot check (console: $out/nspawn-console.log)"; }
  log "boot: PASS in $((SECONDS - t0)) s"
  rm -f "$root/etc/default/rangesift" "$root/etc/rangesift/bootcheck" "$root/usr/local/sbin/rangesift-bootcheck" \
    "$root/etc/systemd/system/rangesift-bootcheck.service" "$root/etc/systemd/system/multi-user.target.wants/rangesift-bootcheck.service" \
    "$roudi_wants"
  mount -t proc proc "$root/proc"
  mount --bind /dev "$root/dev"
fi

log "remove + purge"
in_root dpkg -r rangesift > "$out/remove.log" 2>&1 || { cat "$out/remove.log" >&2; fail "dpkg -r"; }
in_root dpkg -P rangesift > "$out/purge.log" 2>&1 || { cat "$out/purge.log" >&2; fail "dpkg -P"; }
[ ! -e "$root/lib/systemd/system/rangesift.service" ] || fail "unit still present after purge"
log "PASS"
