# Cross toolchain: 32-bit Raspberry Pi OS / Debian armhf (rpi3-armhf preset).
# Debian packages g++-arm-linux-gnueabihf, binutils-arm-linux-gnueabihf, qemu-user. See README.md.
# The compiler's own default is ARMv7-A Thumb-2 hard-float; the board adds -mcpu/-mfpu.
set(MOCAPI_CROSS_TRIPLE arm-linux-gnueabihf)
set(MOCAPI_CROSS_DEBARCH armhf)
set(MOCAPI_CROSS_PROCESSOR armv7l)
set(MOCAPI_CROSS_QEMU qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/mocapi-cross.cmake)
