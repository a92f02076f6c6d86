#!/usr/bin/env bash
# Installs the Debian 12 / Raspberry Pi OS packages mocapi needs to build and test.
# Idempotent: installs only what is missing. Usage: tools/deps.sh [host|dev|cross]
#   host   what building and running needs (tools/demo.sh): compilers, CMake, GoogleTest
#          sources, Google Benchmark, libpng, header-only CLI11 and Eigen (also used by cross
#          builds, see tools/cmake/MocapiThirdParty.cmake), libturbojpeg (the synthesizer's
#          MJPEG round trip), python3 (tests/wire/decode_packets.py, stdlib only), libgpiod-dev
#          (hal GPIO lines: the status LED and the button), libcamera-dev and libcamera-ipa
#          (the libcamera frame source; the IPA modules hold the vimc pipeline the VM tests use),
#          libcivetweb-dev (`mocapi bridge`'s HTTP/WebSocket server, hal/web_server.hpp),
#          nodejs + npm (tools/viewer: the page is bundled from npm packages at build time),
#          clang-format (the formatting check, tools/checks/check-format.sh)
#   dev    host + development-only tools, never linked into mocapi: OpenCV for the
#          side-by-side benchmark (tools/bench), valgrind for instruction counts, clang-14
#          with its runtime for the fuzzers and sanitizers (tools/fuzz), help2man, lintian and
#          systemd-analyze for the Debian package and its test (tools/packaging), chromium (the
#          viewer's headless test, tests/viewer), liblo-tools (oscdump: the VMC output's
#          receiver), and the test VM (tools/vm/README.md): qemu-system-x86, busybox-static,
#          kmod (modinfo), cpio, xz-utils, the archive keyring; v4l-utils and gpiod for test
#          scripts in the guest
#   cross  dev + aarch64/armhf cross compilers and qemu-user (to run ARM tests here), and
#          qemu-system-arm for the arm64 test VM
set -euo pipefail
what=${1:-host}
pkgs=(build-essential cmake g++ googletest libbenchmark-dev libpng-dev pkg-config libcli11-dev
      libeigen3-dev python3 libturbojpeg0-dev libgpiod-dev libcamera-dev libcamera-ipa libcivetweb-dev
      clang-format)
# node and npm from Debian unless some node (e.g. NodeSource's, which bundles npm) is there.
{ command -v node && command -v npm; } >/dev/null 2>&1 || pkgs+=(nodejs npm)
if [ "$what" = dev ] || [ "$what" = cross ]; then
  pkgs+=(libopencv-dev valgrind clang-14 libclang-rt-14-dev help2man lintian systemd chromium
         liblo-tools qemu-system-x86 busybox-static kmod cpio xz-utils debian-archive-keyring
         v4l-utils gpiod)
fi
if [ "$what" = cross ]; then
  pkgs+=(g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user binutils-aarch64-linux-gnu
         binutils-arm-linux-gnueabihf qemu-system-arm)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
sudo=""
[ "$(id -u)" -ne 0 ] && sudo=sudo
echo "deps: installing ${missing[*]}"
$sudo apt-get update -q
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
