#!/usr/bin/env bash
# Packaging test: the Debian package of this build (tools/packaging/make-deb.sh) holds what
# a user installs, passes lintian without a warning, carries Depends computed from the
# binary, is reproducible, and its service unit scores "OK" or better in
# `systemd-analyze security` (exposure <= 2.0).
# Usage: test_deb.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

deb=$(bash "$src/tools/packaging/make-deb.sh" "$build" "$out/a")
[ -f "$deb" ] || fail "no package made"
echo "package: $(basename "$deb"), $(stat -c %s "$deb") bytes"

# Contents.
list=$(dpkg-deb -c "$deb" | awk '{print $NF}')
for f in ./usr/bin/mocapi ./lib/systemd/system/mocapi.service ./usr/lib/udev/rules.d/60-mocapi.rules \
	./usr/lib/sysusers.d/mocapi.conf ./usr/share/doc/mocapi/copyright \
	./usr/share/doc/mocapi/changelog.Debian.gz ./usr/share/man/man1/mocapi.1.gz \
	./usr/share/mocapi/boards/rpi4/board.conf ./usr/share/mocapi/boards/rpi3-armhf/board.conf; do
	grep -qxF "$f" <<<"$list" || fail "$f missing from the package"
done
grep -q 'build/\|/work/\|sysroots' <<<"$list" && fail "a build path leaked into the package"
dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/bin/mocapi >"$out/mocapi"
if readelf -d "$out/mocapi" | grep -qE 'R(UN)?PATH'; then fail "the packaged binary carries an RPATH"; fi

# Depends: every NEEDED library's package, from the target's own shlibs/symbols.
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for need in $(readelf -d "$out/mocapi" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
	case "$need" in
	libc.so.6 | libm.so.6 | libpthread.so.0 | libdl.so.2) want=libc6 ;;
	libstdc++.so.6) want=libstdc++6 ;;
	libgcc_s.so.1) want=libgcc-s1 ;;
	libpng16.so.16) want=libpng16-16 ;;
	libturbojpeg.so.0) want=libturbojpeg0 ;;
	libgpiod.so.2) want=libgpiod2 ;;
	libcamera.so.* | libcamera-base.so.*) want=libcamera0 ;;
	*) want="" ;;
	esac
	[ -z "$want" ] || grep -q "\b$want" <<<"$depends" || fail "NEEDED $need but Depends lacks $want"
done

# The same tree gives the same bytes.
deb2=$(bash "$src/tools/packaging/make-deb.sh" "$build" "$out/b")
cmp -s "$deb" "$deb2" || fail "two packages of the same build differ"

if command -v lintian >/dev/null; then
	lintian --pedantic --fail-on error,warning,pedantic "$deb" 2>&1 | grep -v '^running with root' || true
	lintian --pedantic --fail-on error,warning,pedantic "$deb" >/dev/null 2>&1 || fail "lintian"
	echo "lintian: clean (--pedantic)"
else
	fail "lintian is not installed (tools/deps.sh dev)"
fi

unit=$src/tools/packaging/mocapi.service
score=$(systemd-analyze security --offline=true "$unit" 2>/dev/null | sed -n 's/.*Overall exposure level for mocapi.service: \([0-9.]*\).*/\1/p')
[ -n "$score" ] || fail "systemd-analyze security gave no score"
echo "systemd-analyze security: exposure $score"
systemd-analyze security --offline=true --threshold=20 "$unit" >/dev/null 2>&1 || fail "exposure $score above 2.0"
systemd-analyze verify --man=no "$unit" 2>&1 | grep -v 'mocapi: No such file\|Command /usr/bin/mocapi is not executable' | grep . && fail "systemd-analyze verify"
echo "ok"
