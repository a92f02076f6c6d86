#!/usr/bin/env bash
# Builds a target-library sysroot for cross builds from Debian 12 (bookworm) packages.
# Usage: tools/sysroot/make-sysroot.sh arm64|armhf [DIR]     (default DIR: <repo>/sysroots/<arch>)
#
# Downloads the target architecture's packages with `apt-get download` and unpacks them with
# `dpkg-deb -x`. apt runs with a PRIVATE configuration and state (sources list, lists, cache,
# an empty dpkg status, APT::Architecture) under DIR/.apt, so the host's package set, its
# architectures (no `dpkg --add-architecture`) and its apt configuration are never changed;
# no root needed. Packages the cross toolchain already provides (libc6, libstdc++, linux
# headers, ...) are left out so the sysroot never shadows the toolchain's own C library.
#
# Environment: MOCAPI_SYSROOT_MIRROR    Debian mirror (default: taken from the host's sources)
#              MOCAPI_SYSROOT_SECURITY  security mirror (default: likewise)
#              MOCAPI_SYSROOT_PACKAGES  packages to install (default: the list below)
set -euo pipefail

arch=${1:-}
case "$arch" in
	arm64) triple=aarch64-linux-gnu ;;
	armhf) triple=arm-linux-gnueabihf ;;
	*) echo "usage: $0 arm64|armhf [DIR]" >&2; exit 2 ;;
esac
repo=$(cd "$(dirname "$0")/../.." && pwd)
out=${2:-$repo/sysroots/$arch}
mkdir -p "$out"
out=$(cd "$out" && pwd)
# Rebuild from scratch (keeping the download cache): refuse to wipe a folder we did not make.
if [ -n "$(ls -A "$out")" ] && [ ! -e "$out/.mocapi-sysroot" ] && [ ! -d "$out/.apt" ]; then
	echo "make-sysroot: $out is not empty and not a mocapi sysroot; refusing to overwrite" >&2
	exit 1
fi
find "$out" -mindepth 1 -maxdepth 1 ! -name .apt -exec rm -rf {} +

# What the project needs on the target (hal: libcamera, libgpiod, civetweb for `mocapi bridge`;
# tools/firmware: libpng, zlib; tools/synth: libturbojpeg).
pkgs=(${MOCAPI_SYSROOT_PACKAGES:-libcamera-dev libgpiod-dev libpng-dev zlib1g-dev libturbojpeg0-dev libcivetweb-dev})
# Supplied by the Debian cross toolchain (libc6-dev-*-cross, libstdc++-12-dev-*-cross, ...).
skip=(libc6 libc6-dev libc-dev-bin libgcc-s1 libgcc-12-dev libstdc++6 libstdc++-12-dev gcc-12-base
      linux-libc-dev libcrypt1 libcrypt-dev libnsl2 libnsl-dev libtirpc3 libtirpc-dev libtirpc-common
      rpcsvc-proto libasan8 libatomic1 libgomp1 libhwasan0 libitm1 liblsan0 libtsan2 libubsan1)
skip=" ${skip[*]} "

# Private apt (tools/private-apt.sh); mirror: the host's Debian mirror, else deb.debian.org.
. "$repo/tools/private-apt.sh"
private_apt_mirrors "${MOCAPI_SYSROOT_MIRROR:-}" "${MOCAPI_SYSROOT_SECURITY:-}"
[ -r "$keyring" ] || { echo "make-sysroot: $keyring missing (package debian-archive-keyring)" >&2; exit 1; }

echo "== sysroot $arch -> $out (mirror $mirror, security $security)"
apt_dir=$out/.apt
private_apt_dirs "$apt_dir"
mkdir -p "$apt_dir/debs"
: >"$apt_dir/state/status"
private_apt_sources "$apt_dir" "$arch"
private_apt_options "$apt_dir"
apt_opts=(-o "APT::Architecture=$arch" -o "APT::Architectures::=$arch" "${apt_common[@]}")
apt-get "${apt_opts[@]}" -q update

# Resolve the full dependency closure against an empty status: apt simulates installing onto
# an empty system and lists every package it would unpack ("Inst NAME (...)").
mapfile -t closure < <(apt-get "${apt_opts[@]}" -s -q install "${pkgs[@]}" | awk '/^Inst /{print $2}' | sort -u)
[ ${#closure[@]} -gt 0 ] || { echo "make-sysroot: dependency resolution found nothing" >&2; exit 1; }
want=()
for p in "${closure[@]}"; do
	p=${p%%:*}
	case "$skip" in *" $p "*) ;; *) want+=("$p") ;; esac
done
echo "sysroot: ${#want[@]} packages: ${want[*]}"

(cd "$apt_dir/debs" && rm -f ./*.deb && apt-get "${apt_opts[@]}" -q download "${want[@]/%/:$arch}")
for deb in "$apt_dir"/debs/*.deb; do
	dpkg-deb -x "$deb" "$out"
done

# Bookworm packages still ship some files under /lib; merge the views like a usrmerged system.
for d in lib bin sbin; do
	if [ -d "$out/$d" ] && [ ! -L "$out/$d" ]; then
		mkdir -p "$out/usr/$d"
		cp -a "$out/$d/." "$out/usr/$d/"
		rm -rf "${out:?}/$d"
		ln -s "usr/$d" "$out/$d"
	fi
done

# Absolute symlinks (e.g. /usr/lib/<triple>/libfoo.so -> /lib/<triple>/libfoo.so.1) would point
# into the HOST; rewrite them relative so they resolve inside the sysroot.
fixed=0
while IFS= read -r -d '' link; do
	target=$(readlink "$link")
	case "$target" in
	/*)
		rel=$(realpath -s -m --relative-to="$(dirname "$link")" "$out$target")
		ln -sfn "$rel" "$link"
		fixed=$((fixed + 1))
		;;
	esac
done < <(find "$out" -path "$apt_dir" -prune -o -type l -print0)

# The target packages' shlibs control files (soname -> dependency), for the Depends of the
# Debian package (tools/packaging/make-deb.sh feeds them to dpkg-shlibdeps as shlibs.local).
# The runtime libraries the cross toolchain supplies are downloaded for their control files
# only; their data never enters the sysroot.
runtime=(libc6 libgcc-s1 libstdc++6)
(cd "$apt_dir/debs" && mkdir -p control && cd control && rm -f ./*.deb &&
	apt-get "${apt_opts[@]}" -q download "${runtime[@]/%/:$arch}")
: >"$out/.mocapi-shlibs"
for deb in "$apt_dir"/debs/*.deb "$apt_dir"/debs/control/*.deb; do
	ctl=$(mktemp -d)
	dpkg-deb -e "$deb" "$ctl"
	[ -f "$ctl/shlibs" ] && grep -v '^[[:space:]]*\(#\|$\|udeb:\)' "$ctl/shlibs" >>"$out/.mocapi-shlibs"
	rm -rf "$ctl"
done

printf '%s\n' "arch=$arch" "triple=$triple" "mirror=$mirror" "packages=${want[*]}" >"$out/.mocapi-sysroot"
echo "sysroot: done ($fixed absolute symlinks made relative); use it with -DMOCAPI_SYSROOT=$out"
for pc in libgpiod libpng zlib libcamera libturbojpeg; do
	f=$(ls "$out"/usr/lib/"$triple"/pkgconfig/$pc.pc "$out"/usr/share/pkgconfig/$pc.pc 2>/dev/null | head -n1 || true)
	echo "  $pc: ${f:-MISSING}"
done
