#!/usr/bin/env bash
# Makes the Debian package of a configured and built tree:
#   tools/packaging/make-deb.sh BUILD_DIR [OUT_DIR]   ->  OUT_DIR/mocapi_<version>_<arch>.deb
# BUILD_DIR is a host build (amd64) or a cross build (presets rpi4 -> arm64,
# rpi3-armhf -> armhf). OUT_DIR defaults to BUILD_DIR/deb.
#
# The package is assembled from `cmake --install` (tools/cmake/MocapiInstall.cmake) plus what
# Debian policy wants beside it: a man page made by help2man from `mocapi --help` (run under
# qemu-user for a cross build), copyright and changelog, conffiles, md5sums, maintainer
# scripts, and Depends computed from the binary by dpkg-shlibdeps (for a cross build against
# the target sysroot's package database, written by tools/sysroot/make-sysroot.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?usage: make-deb.sh BUILD_DIR [OUT_DIR]}" && pwd)
out=${2:-$build/deb}
pkg=$root/tools/packaging

[ -f "$build/mocapi-package.env" ] || { echo "make-deb: $build is not a configured mocapi build" >&2; exit 1; }
version='' processor='' emulator='' sysroot=''
. "$build/mocapi-package.env"
case "$processor" in
x86_64 | AMD64) arch=amd64 triple=x86_64-linux-gnu ;;
aarch64 | arm64) arch=arm64 triple=aarch64-linux-gnu ;;
arm*) arch=armhf triple=arm-linux-gnueabihf ;;
*) echo "make-deb: unknown processor '$processor' in $build" >&2; exit 1 ;;
esac
[ -n "$version" ] || { echo "make-deb: no project version in $build/CMakeCache.txt" >&2; exit 1; }
debver=$version-1
[ -x "$build/firmware/mocapi" ] || { echo "make-deb: $build/firmware/mocapi is not built" >&2; exit 1; }

stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
DESTDIR=$stage cmake --install "$build" --prefix /usr >/dev/null
doc=$stage/usr/share/doc/mocapi
# Binaries stripped, debug information left to a -dbgsym package nobody builds yet.
strip_tool=strip
[ "$arch" != amd64 ] && strip_tool=$triple-strip
"$strip_tool" --strip-unneeded --remove-section=.comment --remove-section=.note "$stage/usr/bin/mocapi"

# Documentation: copyright, changelog (compressed, as policy 12.7 wants), man page.
install -m 0644 "$pkg/copyright" "$doc/copyright"
gzip -9n <"$pkg/changelog" >"$doc/changelog.Debian.gz"
gzip -9n "$doc/README.md"
mkdir -p "$stage/usr/share/man/man1"
# help2man runs the program; for a cross build through the same emulator the tests use.
wrapper=$stage/.mocapi-run
printf '#!/bin/sh\nexec %s %s "$@"\n' "$emulator" "$build/firmware/mocapi" >"$wrapper"
chmod +x "$wrapper"
help2man --no-info --name "optical motion capture for Raspberry-Pi-class boards" \
	--version-string "$version" --section 1 "$wrapper" |
	sed 's/\.mocapi-run/mocapi/g' | gzip -9n >"$stage/usr/share/man/man1/mocapi.1.gz"
rm "$wrapper"

mkdir -p "$stage/usr/share/lintian/overrides"
install -m 0644 "$pkg/lintian-overrides" "$stage/usr/share/lintian/overrides/mocapi"

# Configuration: every file under /etc is a conffile (dpkg keeps the user's edits).
mkdir -p "$stage/DEBIAN"
if [ -d "$stage/etc" ]; then
	(cd "$stage" && find etc -type f | sed 's|^|/|' | sort) >"$stage/DEBIAN/conffiles"
fi

# Depends from the binary's NEEDED entries and the providing packages' symbols files.
shl=$(mktemp -d)
mkdir -p "$shl/debian"
printf 'Source: mocapi\n\nPackage: mocapi\nArchitecture: %s\n' "$arch" >"$shl/debian/control"
shlibdeps_opts=()
if [ "$arch" != amd64 ]; then
	# No dpkg database describes the target's libraries here: the sysroot's record of its
	# packages' shlibs files stands in for it, and the libraries are found in the sysroot
	# and the cross toolchain's C library.
	[ -s "$sysroot/.mocapi-shlibs" ] ||
		{ echo "make-deb: $sysroot/.mocapi-shlibs is missing (remake the sysroot: tools/sysroot/make-sysroot.sh $arch)" >&2; exit 1; }
	cp "$sysroot/.mocapi-shlibs" "$shl/debian/shlibs.local"
	shlibdeps_opts=(-l"$sysroot/usr/lib/$triple" -l"/usr/$triple/lib")
fi
(cd "$shl" && DEB_HOST_ARCH=$arch DEB_HOST_MULTIARCH=$triple OBJDUMP=$triple-objdump \
	dpkg-shlibdeps -O "${shlibdeps_opts[@]}" "$stage/usr/bin/mocapi" 2>"$shl/log") >"$shl/vars" ||
	{ cat "$shl/log" >&2; exit 1; }
depends=$(sed -n 's/^shlibs:Depends=//p' "$shl/vars")
rm -rf "$shl"
[ -n "$depends" ] || { echo "make-deb: dpkg-shlibdeps found no dependencies" >&2; exit 1; }

installed_kb=$(du -sk --exclude=DEBIAN "$stage" | cut -f1)
cat >"$stage/DEBIAN/control" <<CONTROL
Package: mocapi
Version: $debver
Architecture: $arch
Maintainer: mocapi developers <dev@mocapi.invalid>
Installed-Size: $installed_kb
Depends: $depends, systemd (>= 247), init-system-helpers (>= 1.52)
Section: video
Priority: optional
Homepage: https://mocapi.invalid/
Description: low-cost optical motion capture for Raspberry-Pi-class boards
 mocapi tracks colour markers on a seated actor's shoulders, elbows and hands
 with two cameras (USB webcams over V4L2, or Pi camera modules over libcamera),
 triangulates them, turns them into arm joint rotations and streams the poses
 over a serial line and UDP to an avatar display.
 .
 The package holds the board program, its systemd service (not enabled until
 configured), udev rules for the GPIO chips and the board files.
CONTROL
install -m 0755 "$pkg/postinst" "$stage/DEBIAN/postinst"
install -m 0755 "$pkg/postrm" "$stage/DEBIAN/postrm"
install -m 0755 "$pkg/prerm" "$stage/DEBIAN/prerm"
(cd "$stage" && find . -path ./DEBIAN -prune -o -type f -print | sed 's|^\./||' | sort | xargs md5sum) \
	>"$stage/DEBIAN/md5sums"

# Owner root, modes normalised, timestamps from the changelog: the same tree gives the same
# package bytes.
find "$stage" -type d -exec chmod 0755 {} +
find "$stage" -type f ! -path '*/DEBIAN/*' -exec chmod 0644 {} +
chmod 0755 "$stage/usr/bin/mocapi" "$stage"/DEBIAN/p*
epoch=$(date -d "$(sed -n 's/^ -- .*>  //p' "$pkg/changelog" | head -1)" +%s)
find "$stage" -exec touch -h -d "@$epoch" {} +
mkdir -p "$out"
deb=$out/mocapi_${debver}_$arch.deb
SOURCE_DATE_EPOCH=$epoch dpkg-deb --root-owner-group -Zxz --build "$stage" "$deb" >/dev/null
echo "$deb"
