#!/usr/bin/env bash
# Boots the image under qemu-system-aarch64 (software emulation, no network device) and checks on the serial
# console that rangesiftd reached READY with its watchdog armed (rangesift-bootcheck.service prints
# "RANGESIFT-BOOTCHECK PASS|FAIL ..." and powers off):
#   image/boot-test.sh [--board virt] [--image build/image/virt/rangesift-virt.ext4] [--timeout 600]
# The kernel and initrd are read out of the ext4 image itself (debugfs, no loop mount). The image is booted from
# a throw-away copy so the flashable file stays pristine (first boot writes machine-id etc.).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root_dir=$(cd "$here/.." && pwd)
board=virt
image=""
limit=600
while [ $# -gt 0 ]; do
  case "$1" in
    --board) board=$2; shift 2 ;;
    --image) image=$2; shift 2 ;;
    --timeout) limit=$2; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "boot-test.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
# shellcheck source=boards/virt.conf
. "$here/boards/$board.conf"
image=${image:-$root_dir/build/image/$board/rangesift-$board.ext4}
[ -f "$image" ] || { echo "boot-test.sh: no image '$image' (run image/build-image.sh first)" >&2; exit 2; }
command -v qemu-system-aarch64 >/dev/null || { echo "boot-test.sh: install qemu-system-arm" >&2; exit 1; }
command -v debugfs >/dev/null || { echo "boot-test.sh: debugfs (e2fsprogs) missing" >&2; exit 1; }

work=$(mktemp -d "${TMPDIR:-/tmp}/boot-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
# Kernel + initrd out of the image: /vmlinuz and /initrd.img are symlinks to boot/vmlinuz-<version> etc.
target() {  # resolve one symlink level inside the image
  local t
  t=$(debugfs -R "stat $1" "$image" 2>/dev/null | sed -n 's/^Fast link dest: "\(.*\)"$/\1/p')
  case "$t" in
    "") echo "$1" ;;
    /*) echo "$t" ;;
    *) local d; d=$(dirname "$1"); echo "${d%/}/$t" ;;
  esac
}
for f in vmlinuz initrd.img; do
  src=$(target "/$f")
  debugfs -R "dump $src $work/$f" "$image" >/dev/null 2>&1
  [ -s "$work/$f" ] || { echo "boot-test.sh: could not read $src out of $image" >&2; exit 1; }
done
cp --sparse=always "$image" "$work/disk.ext4"

console="$work/console.log"
echo "boot-test.sh: booting $(basename "$image") (kernel $(target /vmlinuz)), limit ${limit}s"
t0=$SECONDS
set +e
timeout -k 10 "$limit" qemu-system-aarch64 -M virt -cpu cortex-a72 -m 1536 -smp 2 -nographic \
  -nic none -no-reboot \
  -kernel "$work/vmlinuz" -initrd "$work/initrd.img" \
  -append "$BOARD_CMDLINE rangesift.bootcheck systemd.show_status=1" \
  -drive "file=$work/disk.ext4,format=raw,if=virtio" \
  < /dev/null > "$console" 2>&1
rc=$?
set -e
elapsed=$((SECONDS - t0))
cp "$console" "$root_dir/build/image/$board/boot-test-console.log" 2>/dev/null || true
verdict=$(tr -d '\r' < "$console" | grep -a 'RANGESIFT-BOOTCHECK \(PASS\|FAIL\)' | tail -1 || true)
tr -d '\r' < "$console" | grep -a 'RANGESIFT-BOOTCHECK' || true
if [ "$rc" = 124 ] || [ "$rc" = 137 ]; then
  echo "boot-test.sh: FAIL: no power-off within ${limit}s; console tail:" >&2
  tail -40 "$console" >&2
  exit 1
fi
case "$verdict" in
  *PASS*) echo "boot-test.sh: PASS in ${elapsed}s (boot, READY, 3 watchdog periods, power-off)" ;;
  *)
    echo "boot-test.sh: FAIL after ${elapsed}s (qemu exit $rc); console tail:" >&2
    tail -60 "$console" >&2
    exit 1
    ;;
esac
