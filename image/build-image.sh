#!/usr/bin/env bash
# Builds a flashable Debian 12 root file system for a board, with the rangesift .deb installed and enabled:
#   image/build-image.sh --deb build/aarch64/rangesift_0.1.0-1_arm64.deb [--board virt] [--out build/image]
#   image/build-image.sh --base-only [--board virt]     only stage 1 (e.g. while the cross build still runs)
# Writes <out>/<board>/rangesift-<board>-rootfs.tar and rangesift-<board>.ext4 (mkfs.ext4 -d: no loop mounts),
# plus vmlinuz/initrd.img copies for boards booted by QEMU or a bootloader reading them from a boot partition.
#
# Two stages, so a new .deb does not rebuild Debian: (1) mmdebstrap builds the base (kernel, systemd, the .deb's
# dependencies) into a tarball cached under <out>/cache/, keyed by its package list; (2) the base is unpacked,
# the .deb is installed with dpkg in a chroot (arm64 maintainer scripts run through qemu-user binfmt), the
# system is configured and packed. As root (mmdebstrap --mode=root, chroot, device nodes in the tarball).
#
# Under emulation the expensive part is initramfs generation: it is disabled while packages install (dpkg
# diversion of update-initramfs) and run once at the end with MODULES=list, so it happens once, not twice, and
# includes only the board's modules. dpkg runs under eatmydata (no fsync per file).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root_dir=$(cd "$here/.." && pwd)
board=virt
deb=""
base_only=0
out="$root_dir/build/image"
mirror="${RANGESIFT_DEBIAN_MIRROR:-http://deb.debian.org/debian}"
suite=bookworm

usage() { sed -n '2,6p' "$0"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --deb) deb=$2; shift 2 ;;
    --board) board=$2; shift 2 ;;
    --base-only) base_only=1; shift ;;
    --out) out=$2; shift 2 ;;
    --mirror) mirror=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "build-image.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "build-image.sh: must run as root (mmdebstrap --mode=root, chroot)" >&2; exit 1; }
if [ "$base_only" = 0 ]; then
  [ -n "$deb" ] || { echo "build-image.sh: --deb <rangesift .deb> is required" >&2; exit 2; }
  [ -f "$deb" ] || { echo "build-image.sh: --deb '$deb': no such file" >&2; exit 2; }
fi
board_conf="$here/boards/$board.conf"
[ -f "$board_conf" ] || { echo "build-image.sh: --board '$board': no $board_conf" >&2; exit 2; }
# shellcheck source=boards/virt.conf
. "$board_conf"
for tool in mmdebstrap mkfs.ext4 dpkg-deb; do
  command -v "$tool" >/dev/null || { echo "build-image.sh: '$tool' missing (apt-get install mmdebstrap e2fsprogs)" >&2; exit 1; }
done
deb_arch=$BOARD_ARCH
[ "$base_only" = 1 ] || deb_arch=$(dpkg-deb -f "$deb" Architecture)
if [ "$deb_arch" != "$BOARD_ARCH" ]; then
  echo "build-image.sh: $deb is for '$deb_arch', board '$board' is '$BOARD_ARCH'" >&2
  exit 2
fi

log() { printf '[build-image %s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }

# Foreign maintainer scripts run through qemu-user. The F flag makes the kernel open the interpreter at
# registration time, so it works inside the chroot without copying qemu into it.
ensure_binfmt() {
  local host_arch
  host_arch=$(dpkg --print-architecture)
  [ "$BOARD_ARCH" = "$host_arch" ] && return 0
  [ "$BOARD_ARCH" = arm64 ] || { echo "build-image.sh: no binfmt recipe for $BOARD_ARCH" >&2; exit 1; }
  [ -e /proc/sys/fs/binfmt_misc/register ] || mount -t binfmt_misc binfmt_misc /proc/sys/fs/binfmt_misc
  if [ ! -e /proc/sys/fs/binfmt_misc/qemu-aarch64 ]; then
    if command -v update-binfmts >/dev/null && update-binfmts --enable qemu-aarch64 2>/dev/null; then
      :
    else
      local qemu
      qemu=$(command -v qemu-aarch64-static) || { echo "build-image.sh: install qemu-user-static" >&2; exit 1; }
      printf '%s' ":qemu-aarch64:M::\\x7fELF\\x02\\x01\\x01\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x02\\x00\\xb7\\x00:\\xff\\xff\\xff\\xff\\xff\\xff\\xff\\x00\\xff\\xff\\xff\\xff\\xff\\xff\\xff\\xff\\xfe\\xff\\xff\\xff:$qemu:F" \
        > /proc/sys/fs/binfmt_misc/register
    fi
  fi
  grep -q '^flags:.*F' /proc/sys/fs/binfmt_misc/qemu-aarch64 || {
    echo "build-image.sh: qemu-aarch64 binfmt is registered without the F flag; chroots cannot use it" >&2
    exit 1
  }
}

# Base packages: the system, the board's kernel/bootloader/extras, and the runtime libraries the package is
# known to need (pre-installed so stage 2 is usually offline; the .deb's actual Depends: are resolved from the
# mirror in stage 2 if they are not all here). The .deb itself does not enter the cache key.
runtime_prefetch="adduser libc6 libgcc-s1 libstdc++6 libopencv-core406 libopencv-imgproc406 libhwy1 libsystemd0 libusb-1.0-0 libaravis-0.8-0 libglib2.0-0 libzstd1 libv4lconvert0 libiceoryx-posh2 libiceoryx-hoofs2 libiceoryx-platform2 iceoryx"
base_pkgs="systemd-sysv udev dbus kmod e2fsprogs initramfs-tools zstd iproute2 $BOARD_KERNEL_PACKAGE $BOARD_BOOTLOADER_PACKAGES $BOARD_EXTRA_PACKAGES $runtime_prefetch"
base_pkgs=$(printf '%s\n' $base_pkgs | sort -u | tr '\n' ' ')
base_recipe=2  # bump when the mmdebstrap call below changes
key=$(printf '%s|%s|%s|%s|%s|%s' "$base_recipe" "$suite" "$mirror" "$BOARD_ARCH" "$base_pkgs" "$BOARD_INITRAMFS_MODULES" | sha256sum | cut -c1-16)
cache="$out/cache/base-$BOARD_ARCH-$key.tar"
work="$out/$board"
mkdir -p "$out/cache" "$work"

t_start=$SECONDS
ensure_binfmt
if [ -f "$cache" ]; then
  log "base: cached $cache"
else
  log "base: mmdebstrap $suite $BOARD_ARCH: $base_pkgs"
  t0=$SECONDS
  modules_file=$(mktemp)
  printf '%s\n' $BOARD_INITRAMFS_MODULES > "$modules_file"
  mmdebstrap --mode=root --arch="$BOARD_ARCH" --variant=apt --format=tar \
    --aptopt='APT::Install-Recommends "false"' \
    --hook-dir=/usr/share/mmdebstrap/hooks/eatmydata \
    --include="$(echo $base_pkgs | tr ' ' ',')" \
    --essential-hook='chroot "$1" dpkg-divert --quiet --local --rename --add /usr/sbin/update-initramfs' \
    --essential-hook='ln -s /bin/true "$1/usr/sbin/update-initramfs"' \
    --customize-hook='rm "$1/usr/sbin/update-initramfs"' \
    --customize-hook='chroot "$1" dpkg-divert --quiet --local --rename --remove /usr/sbin/update-initramfs' \
    --customize-hook="mkdir -p \"\$1/etc/initramfs-tools/conf.d\" && echo MODULES=list > \"\$1/etc/initramfs-tools/conf.d/rangesift-modules.conf\"" \
    --customize-hook="cat '$modules_file' >> \"\$1/etc/initramfs-tools/modules\"" \
    --customize-hook='chroot "$1" update-initramfs -c -k all' \
    "$suite" "$cache.tmp" "$mirror"
  rm -f "$modules_file"
  mv "$cache.tmp" "$cache"
  log "base: built in $((SECONDS - t0)) s"
fi
[ "$base_only" = 0 ] || exit 0

rootfs="$work/rootfs"
cleanup() {
  for m in "$rootfs/proc" "$rootfs/dev"; do mountpoint -q "$m" && umount -l "$m"; done
  return 0
}
trap cleanup EXIT
rm -rf "$rootfs"
mkdir -p "$rootfs"
log "rootfs: unpacking base"
tar -C "$rootfs" --numeric-owner -xpf "$cache"

log "rootfs: installing $(basename "$deb")"
cp "$deb" "$rootfs/tmp/rangesift.deb"
mount -t proc proc "$rootfs/proc"
mount --bind /dev "$rootfs/dev"
# No running systemd or udev in the chroot: the postinst enables the unit but starts nothing.
in_root() { chroot "$rootfs" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8 "$@"; }
if ! in_root dpkg -i /tmp/rangesift.deb > "$work/dpkg-install.log" 2>&1; then
  # Dependencies that are not in the base: fetch them from the mirror (resolv.conf only for this step).
  log "rootfs: installing the package's missing dependencies from $mirror"
  cp /etc/resolv.conf "$rootfs/etc/resolv.conf.rangesift-build"
  mv "$rootfs/etc/resolv.conf" "$rootfs/etc/resolv.conf.image" 2>/dev/null || true
  mv "$rootfs/etc/resolv.conf.rangesift-build" "$rootfs/etc/resolv.conf"
  in_root apt-get update -q >> "$work/dpkg-install.log" 2>&1
  in_root apt-get install -y -q -f --no-install-recommends >> "$work/dpkg-install.log" 2>&1 ||
    { tail -30 "$work/dpkg-install.log" >&2; echo "build-image.sh: installing $deb failed" >&2; exit 1; }
  rm -f "$rootfs/etc/resolv.conf"
  mv "$rootfs/etc/resolv.conf.image" "$rootfs/etc/resolv.conf" 2>/dev/null || true
fi
in_root dpkg-query -W -f='${Status}\n' rangesift | grep -qx 'install ok installed' ||
  { tail -30 "$work/dpkg-install.log" >&2; echo "build-image.sh: rangesift is not installed" >&2; exit 1; }
rm "$rootfs/tmp/rangesift.deb"
cleanup

log "rootfs: configuring hostname, console, network, first boot"
echo "$BOARD_HOSTNAME" > "$rootfs/etc/hostname"
printf '127.0.0.1\tlocalhost\n127.0.1.1\t%s\n::1\t\tlocalhost ip6-localhost ip6-loopback\n' "$BOARD_HOSTNAME" > "$rootfs/etc/hosts"
printf 'LABEL=rangesift-root\t/\text4\tdefaults,noatime\t0\t1\n' > "$rootfs/etc/fstab"
# Empty machine-id: every flashed board generates its own on first boot (and runs ConditionFirstBoot= units).
: > "$rootfs/etc/machine-id"
rm -f "$rootfs/var/lib/dbus/machine-id"
# First-boot network: DHCP on every wired interface via systemd-networkd (edit /etc/systemd/network/ for static).
mkdir -p "$rootfs/etc/systemd/network"
cat > "$rootfs/etc/systemd/network/20-wired.network" <<EOF
# rangesift image default: DHCP (v4 + v6) on every wired interface, link-local IPv4 as fallback for GigE cameras.
[Match]
Name=en* eth*

[Network]
DHCP=yes
LinkLocalAddressing=yes
EOF
# Serial console: a login prompt on the board's UART (the kernel console= is in BOARD_CMDLINE).
systemctl --root="$rootfs" enable systemd-networkd.service "serial-getty@$BOARD_CONSOLE.service" >/dev/null
# A board without a network cable must not wait 2 minutes for it.
systemctl --root="$rootfs" mask systemd-networkd-wait-online.service >/dev/null
# The boot check: inert unless the kernel command line has rangesift.bootcheck (image/boot-test.sh sets it).
install -m 0644 "$here/systemd/rangesift-bootcheck.service" "$rootfs/etc/systemd/system/"
install -m 0755 "$here/systemd/rangesift-bootcheck.sh" "$rootfs/usr/local/sbin/rangesift-bootcheck"
systemctl --root="$rootfs" enable rangesift-bootcheck.service >/dev/null
for u in ${BOARD_ENABLE_UNITS:-}; do
  systemctl --root="$rootfs" enable "$u" >/dev/null
done
systemctl --root="$rootfs" is-enabled rangesift.service >/dev/null || {
  echo "build-image.sh: rangesift.service is not enabled after installing the package" >&2
  exit 1
}
# The boot check (and integrators) run the service on the demo config when no cameras are configured yet:
# BOARD_RANGESIFT_CONFIG in the board file, default the shipped production config.
if [ -n "${BOARD_RANGESIFT_CONFIG:-}${BOARD_RANGESIFT_ENV:-}" ]; then
  {
    echo "# Written by image/build-image.sh for board $board (image/boards/$board.conf)."
    [ -z "${BOARD_RANGESIFT_CONFIG:-}" ] || echo "RANGESIFT_CONFIG=$BOARD_RANGESIFT_CONFIG"
    for assignment in ${BOARD_RANGESIFT_ENV:-}; do echo "$assignment"; done
  } > "$rootfs/etc/default/rangesift"
fi
# The units as installed on this board: verify prints nothing, exposure <= 3.0; the boot check unit verifies too.
# RANGESIFT_IMAGE_SKIP_CHECKS=1 only to try the image pipeline with a package that has no daemon yet.
if [ "${RANGESIFT_IMAGE_SKIP_CHECKS:-0}" = 1 ]; then
  log "rootfs: unit checks SKIPPED (RANGESIFT_IMAGE_SKIP_CHECKS=1)"
else
"$here/check-units.sh" "$rootfs"
out_verify=$(SYSTEMD_LOG_COLOR=0 systemd-analyze verify --root="$rootfs" --man=no --generators=no \
  "$rootfs/etc/systemd/system/rangesift-bootcheck.service" 2>&1) || true
[ -z "$out_verify" ] || { echo "build-image.sh: rangesift-bootcheck.service: $out_verify" >&2; exit 1; }
fi
rm -rf "$rootfs/var/cache/apt/archives/"*.deb "$rootfs/var/lib/apt/lists/"* "$rootfs/tmp/"*

# Kernel + initrd beside the image for QEMU (-kernel/-initrd) and for boards whose bootloader loads them.
vmlinuz=$(readlink -f "$rootfs/vmlinuz" 2>/dev/null || ls "$rootfs"/boot/vmlinuz-* | tail -1)
initrd=$(readlink -f "$rootfs/initrd.img" 2>/dev/null || ls "$rootfs"/boot/initrd.img-* | tail -1)
cp "$rootfs/${vmlinuz#"$rootfs"}" "$work/vmlinuz"
cp "$rootfs/${initrd#"$rootfs"}" "$work/initrd.img"
if [ -n "$BOARD_DTB" ]; then
  cp "$rootfs/$BOARD_DTB" "$work/$(basename "$BOARD_DTB")"
fi

log "rootfs: writing tarball"
tar -C "$rootfs" --numeric-owner -cf "$work/rangesift-$board-rootfs.tar.tmp" .
mv "$work/rangesift-$board-rootfs.tar.tmp" "$work/rangesift-$board-rootfs.tar"

log "ext4: mkfs.ext4 -d"
used_mb=$(du -sm "$rootfs" | cut -f1)
size_mb=$(( used_mb * 13 / 10 + 256 ))
img="$work/rangesift-$board.ext4"
rm -f "$img"
truncate -s "${size_mb}M" "$img"
mkfs.ext4 -q -F -L rangesift-root -d "$rootfs" "$img"
rm -rf "$rootfs"
log "done in $((SECONDS - t_start)) s: $img (${size_mb} MB, ${used_mb} MB used), $work/rangesift-$board-rootfs.tar"
