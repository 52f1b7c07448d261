#!/usr/bin/env bash
# Verifies a rangesift .deb's Depends: against what its ELF files really link:
#   image/check-deb-deps.sh build/release/rangesift_0.1.0-1_amd64.deb
# For every NEEDED soname (readelf -d) of every ELF file in the package, the Debian package owning that library
# for the .deb's architecture (dpkg -S on this build machine, which has the amd64 and arm64 libraries) must be
# listed in Depends:. Fails on a missing dependency; lists declared library packages nothing links (a warning:
# e.g. the CLI-only build of the package).
set -euo pipefail

deb=${1:?usage: check-deb-deps.sh PACKAGE.deb}
arch=$(dpkg-deb -f "$deb" Architecture)
multiarch=$(dpkg-architecture -a "$arch" -q DEB_HOST_MULTIARCH 2>/dev/null)
depends=$(dpkg-deb -f "$deb" Depends | tr ',' '\n' | sed -e 's/|.*//' -e 's/(.*)//' -e 's/[[:space:]]//g' | grep -v '^$')
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
dpkg-deb -x "$deb" "$tmp"

declare -A owner_of needed_by
status=0
while IFS= read -r -d '' f; do
  head -c4 "$f" | grep -q ELF || continue
  rel=${f#"$tmp"}
  while read -r soname; do
    if [ -z "${owner_of[$soname]:-}" ]; then
      # "pkg:arch: /usr/lib/<multiarch>/<soname>" (or "pkg: ..." for Architecture: all); the soname must be the
      # whole file name (not a gdb helper named after it) and the architecture the package's.
      owner=$(dpkg -S "*/$multiarch/$soname" 2>/dev/null | awk -v s="/$multiarch/$soname" -v a="$arch" '
        { p = $1; sub(/:$/, "", p); n = split(p, q, ":"); path = $NF
          if (substr(path, length(path) - length(s) + 1) == s && (n == 1 || q[2] == a)) { print q[1]; exit } }') || true
      owner_of[$soname]=${owner:-?}
    fi
    owner=${owner_of[$soname]}
    needed_by[$owner]="${needed_by[$owner]:-} $rel"
    if [ "$owner" = "?" ]; then
      echo "check-deb-deps.sh: FAIL: $rel needs $soname, which no installed $arch package provides" >&2
      status=1
    elif ! printf '%s\n' "$depends" | grep -qx "$owner"; then
      echo "check-deb-deps.sh: FAIL: $rel needs $soname from $owner, which is not in Depends:" >&2
      status=1
    fi
  done < <(readelf -d "$f" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
done < <(find "$tmp" -type f -print0)

for soname in "${!owner_of[@]}"; do
  echo "  $soname -> ${owner_of[$soname]}"
done | sort
for dep in $depends; do
  case "$dep" in
    adduser|iceoryx) continue ;;  # maintainer scripts / iox-roudi for rangesift-roudi.service
  esac
  [ -n "${needed_by[$dep]:-}" ] || echo "check-deb-deps.sh: note: Depends: $dep is linked by no packaged ELF file"
done
[ "$status" = 0 ] && echo "check-deb-deps.sh: $(basename "$deb"): every linked library's package is in Depends:"
exit $status
