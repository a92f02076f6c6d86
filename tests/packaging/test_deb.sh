#!/usr/bin/env bash
# Packaging test: the Debian package of this build (tools/packaging/make-deb.sh) holds what
# a user installs, passes lintian without a warning, carries Depends computed from the
# binary, is reproducible, its service unit is clean for `systemd-analyze verify` and scores
# "OK" or better in `systemd-analyze security` (exposure <= 2.0), and it installs, upgrades
# with a user's configuration kept, runs, and purges to nothing but what policy allows, in a
# scratch root.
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
	./etc/mocapi/mocapi.conf ./etc/mocapi/detection.conf ./usr/share/doc/mocapi/calibration.md \
	./usr/lib/sysusers.d/mocapi.conf ./usr/share/doc/mocapi/copyright \
	./usr/share/doc/mocapi/changelog.Debian.gz ./usr/share/man/man1/mocapi.1.gz \
	./usr/share/mocapi/boards/rpi4/board.conf ./usr/share/mocapi/boards/rpi3-armhf/board.conf; do
	grep -qxF "$f" <<<"$list" || fail "$f missing from the package"
done
grep -q 'build/\|/work/\|sysroots' <<<"$list" && fail "a build path leaked into the package"
dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/bin/mocapi >"$out/mocapi"
if readelf -d "$out/mocapi" | grep -qE 'R(UN)?PATH'; then fail "the packaged binary carries an RPATH"; fi

# Control: the conffiles and the maintainer scripts (dpkg-deb -I).
info=$(dpkg-deb -I "$deb")
for f in conffiles postinst prerm postrm md5sums; do
	grep -qE "^ +[0-9]+ bytes, +[0-9]+ lines +\*? *$f( |$)" <<<"$info" || fail "dpkg-deb -I: no $f"
done
[ "$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles)" = "$(printf '/etc/mocapi/detection.conf\n/etc/mocapi/mocapi.conf')" ] ||
	fail "conffiles are not /etc/mocapi/detection.conf and mocapi.conf"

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
	# lintian leaves scratch files of its own in TMPDIR: give it a folder inside ours.
	mkdir -p "$out/lintian-tmp"
	TMPDIR=$out/lintian-tmp lintian --pedantic --fail-on error,warning,pedantic "$deb" 2>&1 | grep -v '^running with root' || true
	TMPDIR=$out/lintian-tmp lintian --pedantic --fail-on error,warning,pedantic "$deb" >/dev/null 2>&1 || fail "lintian"
	echo "lintian: clean (--pedantic)"
else
	fail "lintian is not installed (tools/deps.sh dev)"
fi

unit=$src/tools/packaging/mocapi.service
score=$(systemd-analyze security --offline=true "$unit" 2>/dev/null | sed -n 's/.*Overall exposure level for mocapi.service: \([0-9.]*\).*/\1/p')
[ -n "$score" ] || fail "systemd-analyze security gave no score"
echo "systemd-analyze security: exposure $score"
systemd-analyze security --offline=true --threshold=20 "$unit" >/dev/null 2>&1 || fail "exposure $score above 2.0"

# Install, upgrade, purge in a scratch root: dpkg --root with the maintainer scripts run
# outside a chroot (they honour DPKG_ROOT), over a copy of this machine's package database so
# Depends are met by what is installed here. A cross build's package is forced in (its
# Depends name the target's libraries) and its binary runs under the build's emulator.
emulator='' sysroot=''
eval "$(grep -E '^(emulator|sysroot)=' "$build/mocapi-package.env")"
arch=$(dpkg-deb -f "$deb" Architecture)
root=$out/root
mkdir -p "$root/var/lib/dpkg/info" "$root/var/lib/dpkg/updates"
cp /var/lib/dpkg/status "$root/var/lib/dpkg/status"
: >"$root/var/lib/dpkg/available"
force=(--force-script-chrootless --force-not-root)
[ "$arch" = "$(dpkg --print-architecture)" ] || force+=(--force-architecture --force-depends)
dpkgr() { dpkg --root="$root" "${force[@]}" "$@"; }
dpkgr -i "$deb" >"$out/dpkg.log" 2>&1 || { cat "$out/dpkg.log" >&2; fail "dpkg -i into a scratch root"; }
[ "$(dpkg-query --admindir="$root/var/lib/dpkg" -W -f '${Status}' mocapi)" = "install ok installed" ] ||
	fail "mocapi is not 'install ok installed' in the scratch root"
run=("$root/usr/bin/mocapi")
if [ -n "$emulator" ]; then
	# The packaged binary has no RPATH: the target's libraries come from the sysroot.
	case "$arch" in arm64) triple=aarch64-linux-gnu ;; *) triple=arm-linux-gnueabihf ;; esac
	read -ra run <<<"$emulator"
	[ -z "$sysroot" ] || run+=(-E "LD_LIBRARY_PATH=$sysroot/usr/lib/$triple")
	run+=("$root/usr/bin/mocapi")
fi
ver=$("${run[@]}" --version) || fail "the installed mocapi --version"
[ "$ver" = "mocapi $(dpkg-deb -f "$deb" Version | sed 's/-[^-]*$//')" ] || fail "mocapi --version says '$ver'"
echo "installed in a scratch root: $ver"
# systemd-analyze verify on the installed unit, with ExecStart= and the man page its
# Documentation= names looked up in the scratch root: nothing printed.
sed "s|/usr/bin/mocapi|$root/usr/bin/mocapi|" "$root/lib/systemd/system/mocapi.service" >"$out/mocapi.service"
man=(--man=no)
command -v man >/dev/null && man=()
verify=$(MANPATH=$root/usr/share/man systemd-analyze verify "${man[@]}" "$out/mocapi.service" 2>&1) ||
	fail "systemd-analyze verify: $verify"
[ -z "$verify" ] || fail "systemd-analyze verify printed: $verify"
echo "systemd-analyze verify${man:+ --man=no}: silent"
# A user's edit of the configuration survives an upgrade to a newer package (dpkg keeps a
# modified conffile whose packaged version did not change).
echo "# the user's line" >>"$root/etc/mocapi/mocapi.conf"
dpkg-deb -R "$deb" "$out/next"
sed -i 's/^Version: \(.*\)-1$/Version: \1-2/' "$out/next/DEBIAN/control"
dpkg-deb --root-owner-group -b "$out/next" "$out/next.deb" >/dev/null
dpkgr -i "$out/next.deb" >"$out/dpkg.log" 2>&1 || { cat "$out/dpkg.log" >&2; fail "upgrade in the scratch root"; }
dpkg-query --admindir="$root/var/lib/dpkg" -W -f '${Version}' mocapi | grep -q -- '-2$' || fail "not upgraded"
tail -n 1 "$root/etc/mocapi/mocapi.conf" | grep -qxF "# the user's line" || fail "the upgrade lost the user's configuration"
echo "upgraded to $(dpkg-query --admindir="$root/var/lib/dpkg" -W -f '${Version}' mocapi) with the edited mocapi.conf kept"
# Purge: nothing left but dpkg's own database and the gpio group (policy: a group a package
# made may stay; systemd-sysusers leaves its lock file /etc/.pwd.lock, as on every system).
# The state directory and the camera rule `mocapi setup` writes go with it.
mkdir -p "$root/var/lib/private/mocapi" "$root/etc/udev/rules.d"
: >"$root/var/lib/private/mocapi/left_bg.y4m"
echo '# mocapi cameras: written by `mocapi setup` (run it again to change them).' \
	>"$root/etc/udev/rules.d/61-mocapi-cameras.rules"
dpkgr --purge mocapi >"$out/dpkg.log" 2>&1 || { cat "$out/dpkg.log" >&2; fail "dpkg --purge in the scratch root"; }
left=$(cd "$root" && find . -mindepth 1 ! -path './var/lib/dpkg*' ! -path './etc/group*' \
	! -path './etc/gshadow*' ! -path ./etc/.pwd.lock ! -type d | sort)
[ -z "$left" ] || fail "purge left: $left"
[ ! -e "$root/etc/mocapi" ] || fail "purge left /etc/mocapi"
dirs=$(cd "$root" && find . -mindepth 1 -type d -empty ! -path './var/lib/dpkg*' | sort | tr '\n' ' ')
echo "purged: no file left beside dpkg's database and /etc/group (empty folders: ${dirs:-none})"
echo "ok"
