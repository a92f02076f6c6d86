#!/usr/bin/env bash
# Installs the Debian 12 / Raspberry Pi OS packages mocapi needs to build and test.
# Idempotent: installs only what is missing. Usage: tools/deps.sh [host|cross]
#   host   compilers, CMake, GoogleTest sources, Google Benchmark, libpng,
#          header-only CLI11 and Eigen (also used by cross builds, see tools/cmake/MocapiThirdParty.cmake),
#          libturbojpeg (the synthesizer's MJPEG round trip)
#   cross  host + aarch64/armhf cross compilers and qemu-user (to run ARM tests here)
set -euo pipefail
what=${1:-host}
pkgs=(build-essential cmake g++ googletest libbenchmark-dev libpng-dev pkg-config libcli11-dev
      libeigen3-dev libturbojpeg0-dev)
if [ "$what" = cross ]; then
  pkgs+=(g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user binutils-aarch64-linux-gnu
         binutils-arm-linux-gnueabihf)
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
