# Shared body of the Debian cross toolchain files in this folder (tools/cross/README.md).
# The including file sets MOCAPI_CROSS_TRIPLE, MOCAPI_CROSS_DEBARCH, MOCAPI_CROSS_PROCESSOR and
# MOCAPI_CROSS_QEMU, then includes this one.
#
# Compilers, binutils: Debian's g++-<triple> and binutils-<triple> (tools/deps.sh cross).
# Tests: CMAKE_CROSSCOMPILING_EMULATOR = qemu-user with the cross C library as its -L prefix,
#   so ctest runs the ARM test binaries unchanged (MocapiBoard.cmake adds -cpu <board core>).
# Target libraries: an optional sysroot MOCAPI_SYSROOT (tools/sysroot/make-sysroot.sh), given
#   with -DMOCAPI_SYSROOT=DIR or the environment; <repo>/sysroots/<debarch> is used when it
#   exists. It joins the find root path, pkg-config, the linker's -rpath-link and qemu's
#   LD_LIBRARY_PATH. The compiler itself keeps the toolchain's own C library (no --sysroot).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR ${MOCAPI_CROSS_PROCESSOR})
set(CMAKE_LIBRARY_ARCHITECTURE ${MOCAPI_CROSS_TRIPLE})

# Toolchain files are read again for every try_compile; carry our settings into those.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES MOCAPI_SYSROOT)

find_program(MOCAPI_CROSS_CXX NAMES ${MOCAPI_CROSS_TRIPLE}-g++ ${MOCAPI_CROSS_TRIPLE}-g++-12)
find_program(MOCAPI_CROSS_CC NAMES ${MOCAPI_CROSS_TRIPLE}-gcc ${MOCAPI_CROSS_TRIPLE}-gcc-12)
if(NOT MOCAPI_CROSS_CXX OR NOT MOCAPI_CROSS_CC)
  message(FATAL_ERROR "${MOCAPI_CROSS_TRIPLE}-g++ not found: install g++-${MOCAPI_CROSS_TRIPLE} (bash tools/deps.sh cross)")
endif()
set(CMAKE_C_COMPILER ${MOCAPI_CROSS_CC})
set(CMAKE_CXX_COMPILER ${MOCAPI_CROSS_CXX})
foreach(_tool AR RANLIB NM OBJDUMP OBJCOPY READELF STRIP)
  string(TOLOWER ${_tool} _name)
  find_program(CMAKE_${_tool} NAMES ${MOCAPI_CROSS_TRIPLE}-${_name})
  if(NOT CMAKE_${_tool})
    message(FATAL_ERROR "${MOCAPI_CROSS_TRIPLE}-${_name} not found: install binutils-${MOCAPI_CROSS_TRIPLE}")
  endif()
endforeach()

set(_cross_root /usr/${MOCAPI_CROSS_TRIPLE})
set(MOCAPI_SYSROOT_USED "")
find_program(MOCAPI_QEMU NAMES ${MOCAPI_CROSS_QEMU} ${MOCAPI_CROSS_QEMU}-static)
if(MOCAPI_QEMU)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${MOCAPI_QEMU} -L ${_cross_root})
else()
  message(WARNING "${MOCAPI_CROSS_QEMU} not found (package qemu-user): ARM tests cannot run on this machine")
endif()

# Optional sysroot with the target's libraries: -DMOCAPI_SYSROOT=DIR, else $ENV{MOCAPI_SYSROOT},
# else <repo>/sysroots/<debarch> if make-sysroot.sh made it; OFF (or NONE) for none. Picked at the
# first configure of a build folder (linker flags are cached): change it with `cmake --fresh`.
set(_sysroot "${MOCAPI_SYSROOT}")
if(_sysroot STREQUAL "" AND DEFINED ENV{MOCAPI_SYSROOT})
  set(_sysroot "$ENV{MOCAPI_SYSROOT}")
endif()
get_filename_component(_default_sysroot "${CMAKE_CURRENT_LIST_DIR}/../../sysroots/${MOCAPI_CROSS_DEBARCH}" ABSOLUTE)
if(_sysroot STREQUAL "" AND EXISTS "${_default_sysroot}/.mocapi-sysroot")
  set(_sysroot "${_default_sysroot}")
endif()
if(_sysroot MATCHES "^(OFF|NONE|off|none)$")
  set(_sysroot "")
endif()
set(MOCAPI_SYSROOT "${MOCAPI_SYSROOT}" CACHE PATH "Target-library sysroot (tools/sysroot/make-sysroot.sh); empty: auto, OFF: none")

set(CMAKE_FIND_ROOT_PATH ${_cross_root})
# Host pkg-config must never hand out host libraries: only the target's .pc files count.
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_LIBDIR} "${_cross_root}/lib/pkgconfig")
unset(ENV{PKG_CONFIG_SYSROOT_DIR})
if(_sysroot)
  get_filename_component(_sysroot "${_sysroot}" ABSOLUTE)
  if(NOT EXISTS "${_sysroot}/usr/lib/${MOCAPI_CROSS_TRIPLE}")
    message(FATAL_ERROR "MOCAPI_SYSROOT=${_sysroot} has no usr/lib/${MOCAPI_CROSS_TRIPLE}: wrong architecture? "
      "Make one with tools/sysroot/make-sysroot.sh ${MOCAPI_CROSS_DEBARCH}")
  endif()
  set(MOCAPI_SYSROOT_USED "${_sysroot}")
  list(APPEND CMAKE_FIND_ROOT_PATH "${_sysroot}")
  set(_libdirs "${_sysroot}/usr/lib/${MOCAPI_CROSS_TRIPLE}" "${_sysroot}/usr/lib")
  set(ENV{PKG_CONFIG_LIBDIR} "${_sysroot}/usr/lib/${MOCAPI_CROSS_TRIPLE}/pkgconfig:${_sysroot}/usr/share/pkgconfig")
  set(ENV{PKG_CONFIG_SYSROOT_DIR} "${_sysroot}")
  # The compiler does not search the sysroot by itself: keep -I<sysroot>/usr/include from .pc files.
  set(ENV{PKG_CONFIG_ALLOW_SYSTEM_CFLAGS} 1)
  set(ENV{PKG_CONFIG_ALLOW_SYSTEM_LIBS} 1)
  # Libraries in the sysroot need each other at link time (-rpath-link) and at run time (qemu).
  foreach(_d IN LISTS _libdirs)
    string(APPEND CMAKE_EXE_LINKER_FLAGS_INIT " -Wl,-rpath-link,${_d}")
    string(APPEND CMAKE_SHARED_LINKER_FLAGS_INIT " -Wl,-rpath-link,${_d}")
  endforeach()
  # No build RPATH into the sysroot: the emulator gets LD_LIBRARY_PATH, and an installed or
  # packaged binary must find its libraries where the target keeps them.
  set(CMAKE_SKIP_BUILD_RPATH ON)
  if(MOCAPI_QEMU)
    list(JOIN _libdirs ":" _ldpath)
    list(APPEND CMAKE_CROSSCOMPILING_EMULATOR -E "LD_LIBRARY_PATH=${_ldpath}")
  endif()
endif()
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
