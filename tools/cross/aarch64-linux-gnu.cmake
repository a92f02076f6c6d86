# Cross toolchain: 64-bit Raspberry Pi OS / Debian arm64 (rpi4, rpi5, rpi-zero2w presets).
# Debian packages g++-aarch64-linux-gnu, binutils-aarch64-linux-gnu, qemu-user. See README.md.
set(MOCAPI_CROSS_TRIPLE aarch64-linux-gnu)
set(MOCAPI_CROSS_DEBARCH arm64)
set(MOCAPI_CROSS_PROCESSOR aarch64)
set(MOCAPI_CROSS_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/mocapi-cross.cmake)
