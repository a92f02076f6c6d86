# Warnings shared by every target in the tree. dsp adds its own stricter set.
add_library(mocapi_warnings INTERFACE)
target_compile_options(mocapi_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wcast-align -Wunused
  -Werror=return-type -Werror=uninitialized -Werror=format)
# 32-bit ARM: GCC notes on every std::vector insert that the AAPCS passing of some iterator
# types changed in GCC 7.1. The whole program is built by one compiler, so it is only noise.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(arm|armv7|armhf)")
  target_compile_options(mocapi_warnings INTERFACE -Wno-psabi)
endif()
# Under ASan GCC 12 reports "may be used uninitialized" inside libstdc++ (std::regex's
# std::function members) where no path leaves them so; the plain builds keep the error.
if(MOCAPI_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(mocapi_warnings INTERFACE -Wno-error=maybe-uninitialized)
endif()
