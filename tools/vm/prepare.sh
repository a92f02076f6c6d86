#!/usr/bin/env bash
# Prepares the assets of the test VM (tools/vm/README.md) for one guest architecture:
#   tools/vm/prepare.sh amd64|arm64
#
# Everything comes from Debian's archive: the kernel image linux-image-<arch> depends on now,
# linux-source / headers / kbuild of exactly that version (gpio-sim and vimc are built out of
# tree from them: Debian's kernel does not ship them), busybox-static for the initramfs and,
# for arm64, a small root file system for the guest. apt runs with a private configuration and
# state (tools/private-apt.sh, shared with tools/sysroot/make-sysroot.sh), so the host is never changed and no root is
# needed. Results are cached in $MOCAPI_VM_CACHE (default ${XDG_CACHE_HOME:-~/.cache}/mocapi-vm)
# under <arch>/<kernel version>; a run with a warm cache only checks the archive for a newer
# kernel (and keeps what it has when the archive cannot be reached).
#
# Environment: MOCAPI_VM_CACHE, MOCAPI_VM_MIRROR, MOCAPI_VM_SECURITY (Debian mirrors; default:
# the host's sources, else deb.debian.org), MOCAPI_VM_OFFLINE=1 (use the cache, no network).
set -euo pipefail

arch=${1:-}
case "$arch" in
	amd64) kflavour=amd64 cross= karch=x86_64 ;;
	arm64) kflavour=arm64 cross=aarch64-linux-gnu- karch=arm64 ;;
	*) echo "usage: $0 amd64|arm64" >&2; exit 2 ;;
esac
here=$(cd "$(dirname "$0")" && pwd)
cache_root=${MOCAPI_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/mocapi-vm}
cache=$cache_root/$arch
mkdir -p "$cache" "$cache_root/debs"
exec 9>"$cache_root/.lock"
flock 9
log() { echo "vm-prepare($arch): $*" >&2; }
die() { log "$*"; exit 1; }
t0=$SECONDS

# ---- private apt: host-native and guest architectures, its own lists and an empty status ----
native=$(dpkg --print-architecture)
. "$here/../private-apt.sh"
private_apt_mirrors "${MOCAPI_VM_MIRROR:-}" "${MOCAPI_VM_SECURITY:-}"
[ -r "$keyring" ] || die "$keyring missing (package debian-archive-keyring)"
apt_dir=$cache_root/apt
private_apt_dirs "$apt_dir"
# (Touching the status would make apt rebuild its package cache on every call.)
[ -e "$apt_dir/state/status" ] || : >"$apt_dir/state/status"
private_apt_sources "$apt_dir" "$native,arm64"
private_apt_options "$apt_dir"
# Both architectures (the kernel packages of either, kbuild for this host) ...
# Each has its own package cache files (named: some hosts' apt.conf.d disable the default ones).
apt_opts=(-o "APT::Architecture=$native" -o "APT::Architectures::=$native" -o "APT::Architectures::=arm64" "${apt_common[@]}"
	-o "Dir::Cache::pkgcache=pkgcache-both.bin" -o "Dir::Cache::srcpkgcache=srcpkgcache-both.bin")
# ... and arm64 alone, to resolve the arm64 guest root (no host packages in its closure).
apt_arm64=(-o "APT::Architecture=arm64" -o "APT::Architectures::=arm64" "${apt_common[@]}"
	-o "Dir::Cache::pkgcache=pkgcache-arm64.bin" -o "Dir::Cache::srcpkgcache=srcpkgcache-arm64.bin")
aptq() { apt-get "${apt_opts[@]}" "$@"; }
aptc() { apt-cache "${apt_opts[@]}" "$@"; }

online=1
if [ "${MOCAPI_VM_OFFLINE:-0}" = 1 ]; then
	online=0
elif ! aptq -qq update >"$cache/apt-update.log" 2>&1 || grep -q '^[WE]: ' "$cache/apt-update.log"; then
	online=0
	log "cannot reach the archive ($mirror): $(grep -m1 '^[WE]: ' "$cache/apt-update.log" || true)"
fi
if [ $online = 0 ]; then
	if [ -e "$cache/current/.complete" ]; then
		log "using the cached assets of $(readlink "$cache/current")"
		exit 0
	fi
	die "no cached assets and the archive cannot be reached"
fi
# The arm64 guest root's packages (see below).
root_pkgs=(${MOCAPI_VM_ROOT_PACKAGES:-libc6 libstdc++6 dash bash coreutils grep sed findutils
	libcamera0.0.3 libcamera-ipa libgpiod2 gpiod v4l-utils libpng16-16 zlib1g libturbojpeg0 libcivetweb1 python3 socat})
# The same package lists and root package list as at the last complete run, and its assets
# still there: nothing to do.
lists=$({ cd "$apt_dir/state/lists" && find . -maxdepth 1 -type f ! -name lock -printf '%f %s %T@\n' | sort
	echo "root: ${root_pkgs[*]}"; } | md5sum)
assets_ready() { [ -e "$cache/current/.complete" ] && { [ "$arch" != arm64 ] || [ -e "$cache/root/.complete" ]; }; }
if assets_ready && [ "$(cat "$cache/.lists" 2>/dev/null)" = "$lists" ]; then
	log "up to date ($(readlink "$cache/current"); the archive has not changed), $((SECONDS - t0)) s"
	exit 0
fi

# ---- the kernel version: what linux-image-<flavour> depends on now ----
kpkg=$(aptc depends "linux-image-$kflavour:$arch" | sed -n 's/^ *Depends: \(linux-image-[0-9][^ :]*\).*/\1/p' | head -n1)
[ -n "$kpkg" ] || die "cannot resolve linux-image-$kflavour:$arch"
kver=${kpkg#linux-image-}             # e.g. 6.1.0-59-amd64
kabi=${kver%-"$kflavour"}             # 6.1.0-59
kseries=${kver%%.[0-9]-*}             # 6.1
kseries=$(echo "$kver" | sed 's/^\([0-9]*\.[0-9]*\).*/\1/')
pkgver() { aptc show "$1" 2>/dev/null | sed -n 's/^Version: //p' | head -n1; }
kdebver=$(pkgver "$kpkg:$arch")
out=$cache/$kver
stamp="kernel=$kpkg $kdebver"

# fetch PKG:ARCH=VERSION [apt options...]: downloads the package into the shared deb cache
# (once) and prints the file's path (apt's name for it: the epoch's colon as %3a).
fetch() {
	local spec=$1 name ver a file
	shift
	name=${spec%%=*}; ver=${spec#*=}; a=${name#*:}; name=${name%%:*}
	file=$cache_root/debs/${name}_${ver//:/%3a}_$a.deb
	if [ ! -s "$file" ]; then
		if [ $# -gt 0 ]; then
			(cd "$cache_root/debs" && apt-get "$@" -qq download "$name=$ver" >/dev/null)
		else
			(cd "$cache_root/debs" && aptq -qq download "$name:$a=$ver" >/dev/null)
		fi || die "download of $spec failed"
		[ -s "$file" ] || die "download of $spec did not make $file"
	fi
	echo "$file"
}

kernel_ready() { [ -e "$out/.complete" ] && [ "$(cat "$out/.complete")" = "$stamp" ]; }
deb_busybox=$(fetch "busybox-static:$arch=$(pkgver "busybox-static:$arch")")
if kernel_ready; then
	ln -sfn "$kver" "$cache/current"
	log "kernel $kver (Debian $kdebver): up to date"
else
log "kernel $kver (Debian $kdebver)"
work=$cache/build
rm -rf "$work"
mkdir -p "$work"
log "downloading (cached in $cache_root/debs)"
deb_image=$(fetch "$kpkg:$arch=$kdebver")
deb_headers=$(fetch "linux-headers-$kver:$arch=$kdebver")
deb_common=$(fetch "linux-headers-$kabi-common:all=$kdebver")
deb_kbuild=$(fetch "linux-kbuild-$kseries:$native=$kdebver")
deb_source=$(fetch "linux-source-$kseries:all=$kdebver")
log "downloads ready, $((SECONDS - t0)) s"

# ---- the kernel and its modules ----
dpkg-deb --fsys-tarfile "$deb_image" | tar -x -C "$work" ./boot ./lib/modules
moddir=$work/lib/modules/$kver
[ -d "$moddir" ] || die "$deb_image has no lib/modules/$kver"
mkdir -p "$work/assets"
if [ "$arch" = amd64 ]; then
	cp "$work/boot/vmlinuz-$kver" "$work/assets/kernel"
else
	# Debian's arm64 vmlinuz is a gzip-compressed Image; qemu boots the plain Image faster.
	gzip -dc "$work/boot/vmlinuz-$kver" >"$work/assets/kernel" 2>/dev/null ||
		cp "$work/boot/vmlinuz-$kver" "$work/assets/kernel"
fi
cp "$work/boot/config-$kver" "$work/assets/config"

# ---- gpio-sim (with irq_sim built in) and vimc, built out of tree against the headers ----
k=$work/k
for d in "$deb_headers" "$deb_common" "$deb_kbuild"; do dpkg-deb -x "$d" "$k"; done
hdr=$k/usr/src/linux-headers-$kver
# The flavour's Makefile includes the -common one by absolute path.
sed -i "s|^include /usr/src/|include $k/usr/src/|" "$hdr/Makefile"
src=linux-source-$kseries
dpkg-deb --fsys-tarfile "$deb_source" | tar -x -O "./usr/src/$src.tar.xz" |
	tar -xJ -C "$work" "$src/drivers/gpio/gpio-sim.c" "$src/drivers/gpio/gpiolib.h" \
		"$src/kernel/irq/irq_sim.c" "$src/drivers/media/test-drivers/vimc" "$src/scripts/extract-vmlinux"
mkdir -p "$work/kmod/gpio-sim" "$work/kmod/vimc"
cp "$work/$src/drivers/gpio/gpio-sim.c" "$work/kmod/gpio-sim/gpio-sim-main.c"
cp "$work/$src/drivers/gpio/gpiolib.h" "$work/$src/kernel/irq/irq_sim.c" "$work/kmod/gpio-sim/"
# irq_to_desc() is not exported to modules; generic_handle_domain_irq() looks the interrupt up
# in the domain and runs its flow handler, which is what the two lines it replaces do.
sed -i -e '/irqnum = irq_find_mapping(work_ctx->domain, offset);/d' \
	-e 's/handle_simple_irq(irq_to_desc(irqnum));/generic_handle_domain_irq(work_ctx->domain, offset);/' \
	"$work/kmod/gpio-sim/irq_sim.c"
grep -q generic_handle_domain_irq "$work/kmod/gpio-sim/irq_sim.c" || die "irq_sim.c: the expected lines were not found"
printf '%s\n' 'obj-m := gpio-sim.o' 'gpio-sim-y := gpio-sim-main.o irq_sim.o' >"$work/kmod/gpio-sim/Kbuild"
cp "$work/$src/drivers/media/test-drivers/vimc/"*.[ch] "$work/kmod/vimc/"
cp "$work/$src/drivers/media/test-drivers/vimc/Makefile" "$work/kmod/vimc/Kbuild"
log "building gpio-sim.ko and vimc.ko"
for m in gpio-sim vimc; do
	make -s -C "$hdr" M="$work/kmod/$m" ARCH="$karch" CROSS_COMPILE="$cross" CONFIG_VIDEO_VIMC=m \
		-j"$(nproc)" modules >"$work/kmod/$m.log" 2>&1 || { cat "$work/kmod/$m.log" >&2; die "building $m.ko failed"; }
	cp "$work/kmod/$m/$m.ko" "$moddir/"
done

# ---- amd64: the kernel decompressed to its ELF vmlinux, booted through the PVH entry ----
if [ "$arch" = amd64 ]; then
	if bash "$work/$src/scripts/extract-vmlinux" "$work/assets/kernel" >"$work/assets/vmlinux" 2>/dev/null &&
		readelf -n "$work/assets/vmlinux" 2>/dev/null | grep -q 'Xen'; then
		:
	else
		log "no PVH-capable vmlinux could be extracted; the compressed kernel will be booted"
		rm -f "$work/assets/vmlinux"
	fi
fi

# ---- initramfs: busybox, the guest /init and the modules with their load order ----
ird=$work/initramfs
mkdir -p "$ird"/{bin,dev,proc,sys,mnt,lib/modules,run,tmp}
dpkg-deb --fsys-tarfile "$deb_busybox" | tar -x -O ./bin/busybox >"$ird/bin/busybox"
chmod 755 "$ird/bin/busybox"
cp "$here/init.sh" "$ird/init"
chmod 755 "$ird/init"

declare -A modpath=() seen=()
while IFS= read -r f; do
	b=${f##*/}; b=${b%%.ko*}; modpath[${b//-/_}]=$f
done < <(find "$moddir" -name '*.ko' -o -name '*.ko.xz' -o -name '*.ko.zst')
builtin=" $(sed -e 's|.*/||' -e 's|\.ko$||' -e 'y/-/_/' "$moddir/modules.builtin" 2>/dev/null | tr '\n' ' ') "
# closure NAME: appends NAME's modules, dependencies first, to $order (each once).
closure() {
	local m=${1//-/_} dep f
	[ -n "${seen[$m]:-}" ] && return 0
	seen[$m]=1
	f=${modpath[$m]:-}
	if [ -z "$f" ]; then
		case "$builtin" in *" $m "*) return 0 ;; esac
		die "module $m: not in $kpkg and not built in"
	fi
	for dep in $(modinfo -F depends "$f" | tr ',' ' '); do closure "$dep"; done
	case "$f" in
	*.ko.xz) xz -dc "$f" >"$ird/lib/modules/$m.ko" ;;
	*.ko.zst) zstd -qdc "$f" >"$ird/lib/modules/$m.ko" ;;
	*) cp "$f" "$ird/lib/modules/$m.ko" ;;
	esac
	order+=" $m"
}
# Module sets /init loads: base (the 9p root and the console ports) at boot, the others on
# request (run.sh --setup).
for set in "base:virtio_pci virtio_console 9pnet_virtio 9p overlay configfs" \
	"vivid:vivid" "gpio-sim:gpio_sim" "vimc:vimc"; do
	name=${set%%:*} order=""
	seen=()
	for m in ${set#*:}; do closure "$m"; done
	echo "${order# }" >"$ird/lib/modules/$name.load"
done
(cd "$ird" && find . | LC_ALL=C sort | cpio -o -H newc --quiet -R 0:0 | gzip -1) >"$work/assets/initramfs.gz"
echo "$kver" >"$work/assets/kernel-version"

# ---- publish atomically, drop older kernels ----
echo "$stamp" >"$work/assets/.complete"
rm -rf "$out"
mv "$work/assets" "$out"
ln -sfn "$kver" "$cache/current"
rm -rf "$work"
for old in "$cache"/*/.complete; do
	d=$(dirname "$old")
	case "${d##*/}" in "$kver" | current | root) ;; *) rm -rf "$d" ;; esac
done
for f in "$cache_root"/debs/linux-*.deb; do
	case "${f##*/}" in *_"$kdebver"_*) ;; *) rm -f "$f" ;; esac
done
log "kernel assets ready: $out ($(du -sh "$out" | cut -f1)), $((SECONDS - t0)) s"
fi


# ---- arm64: the guest's root file system (the amd64 guest shares the host's) ----
# Debian's runtime packages of what the project links (tools/sysroot) plus a shell, the usual
# tools and the drivers' user-space tools, so test scripts run as on a Pi.
if [ "$arch" = arm64 ]; then
	# "Inst NAME (VERSION ... [ARCH])": NAME:ARCH=VERSION of each package of the closure.
	mapfile -t rclosure < <(apt-get "${apt_arm64[@]}" -s -q install "${root_pkgs[@]}" |
		sed -n 's/^Inst \([^ ]*\) (\([^ ]*\) .*\[\([a-z0-9]*\)\]).*/\1:\3=\2/p' | sort -u)
	[ ${#rclosure[@]} -gt 0 ] || die "dependency resolution of the arm64 root found nothing"
	rstamp=$(printf '%s\n' "${rclosure[@]}")
	root=$cache/root
	if [ ! -e "$root/.complete" ] || [ "$(cat "$root/.complete")" != "$rstamp" ]; then
		log "arm64 root: ${#rclosure[@]} packages"
		rm -rf "$root.new"
		mkdir -p "$root.new"
		# One apt-get for all missing downloads (each call loads the package cache anew).
		missing=()
		for spec in "${rclosure[@]}"; do
			n=${spec%%=*} v=${spec#*=}
			[ -s "$cache_root/debs/${n%%:*}_${v//:/%3a}_${n#*:}.deb" ] || missing+=("${n%%:*}=$v")
		done
		if [ ${#missing[@]} -gt 0 ]; then
			(cd "$cache_root/debs" && apt-get "${apt_arm64[@]}" -qq download "${missing[@]}" >/dev/null) ||
				die "download of the arm64 root's packages failed"
		fi
		for spec in "${rclosure[@]}"; do
			dpkg-deb -x "$(fetch "$spec" "${apt_arm64[@]}")" "$root.new"
		done
		for d in lib bin sbin; do
			if [ -d "$root.new/$d" ] && [ ! -L "$root.new/$d" ]; then
				mkdir -p "$root.new/usr/$d"
				cp -a "$root.new/$d/." "$root.new/usr/$d/"
				rm -rf "${root:?}.new/$d"
			fi
			[ -e "$root.new/$d" ] || ln -s "usr/$d" "$root.new/$d"
		done
		[ -e "$root.new/usr/bin/sh" ] || ln -s dash "$root.new/usr/bin/sh"
		# busybox for the tools no package above brings (ps, awk, ip, ...), linked only where
		# the root has no program of that name.
		dpkg-deb --fsys-tarfile "$deb_busybox" | tar -x -O ./bin/busybox >"$root.new/usr/bin/busybox"
		chmod 755 "$root.new/usr/bin/busybox"
		applets=$(busybox --list-full 2>/dev/null || qemu-aarch64 "$root.new/usr/bin/busybox" --list-full) ||
			die "cannot list busybox's applets (install busybox-static or qemu-user)"
		for applet in $applets; do
			applet=usr/${applet#usr/}
			b=${applet##*/}
			[ -e "$root.new/usr/bin/$b" ] || [ -e "$root.new/usr/sbin/$b" ] || ln -s /usr/bin/busybox "$root.new/$applet"
		done
		mkdir -p "$root.new"/{proc,sys,dev,run,tmp,root,home,mnt,etc}
		chmod 1777 "$root.new/tmp"
		echo 'root:x:0:0:root:/root:/bin/sh' >"$root.new/etc/passwd"
		echo 'root:x:0:' >"$root.new/etc/group"
		echo "$rstamp" >"$root.new/.complete"
		rm -rf "$root"
		mv "$root.new" "$root"
		log "arm64 root ready: $root ($(du -sh "$root" | cut -f1)), $((SECONDS - t0)) s"
	else
		log "arm64 root: up to date"
	fi
fi
echo "$lists" >"$cache/.lists"
log "done, $((SECONDS - t0)) s"

