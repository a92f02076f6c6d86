# Header-only host libraries the firmware and tools use, as INTERFACE targets that also work in
# cross builds. Debian installs them for every architecture at once (Architecture: all), but
# CLI11 sits directly in /usr/include: putting /usr/include on a cross compiler's include
# path would pull in the HOST's C library headers. So each library gets a folder of its own in
# the build tree that holds only a symlink to it.
#   mocapi::cli11   CLI11 (package libcli11-dev):  #include <CLI/CLI.hpp>
#   mocapi::eigen   Eigen 3 (package libeigen3-dev): #include <Eigen/Dense>
# Both are marked SYSTEM (no warnings from their headers). Missing packages only fail the
# targets that link them; configure says what to install.
include_guard(GLOBAL)

set(MOCAPI_CLI11_DIR "/usr/include/CLI" CACHE PATH "CLI11 header folder (the one holding CLI.hpp)")
set(MOCAPI_EIGEN_DIR "/usr/include/eigen3" CACHE PATH "Eigen 3 folder (the one holding Eigen/)")
set(_mocapi_tp "${CMAKE_BINARY_DIR}/third_party")

# mocapi_header_only(TARGET NAME DIR LINK CHECK PACKAGE): TARGET's include folder holds LINK -> DIR.
function(mocapi_header_only target dir link check package)
  add_library(mocapi_${target} INTERFACE)
  add_library(mocapi::${target} ALIAS mocapi_${target})
  set(inc "${_mocapi_tp}/${target}")
  if(EXISTS "${dir}/${check}")
    file(MAKE_DIRECTORY "${inc}")
    file(CREATE_LINK "${dir}" "${inc}/${link}" SYMBOLIC)
    target_include_directories(mocapi_${target} SYSTEM INTERFACE "${inc}")
  else()
    message(STATUS "mocapi::${target}: ${dir}/${check} not found (install ${package}: bash tools/deps.sh)")
    # Fail loudly only where it is used.
    target_include_directories(mocapi_${target} INTERFACE "${inc}-MISSING-install-${package}")
  endif()
endfunction()

mocapi_header_only(cli11 "${MOCAPI_CLI11_DIR}" CLI CLI.hpp libcli11-dev)
mocapi_header_only(eigen "${MOCAPI_EIGEN_DIR}/Eigen" Eigen Dense libeigen3-dev)
# Eigen's own headers include <unsupported/...> only from unsupported modules; expose that too.
if(EXISTS "${MOCAPI_EIGEN_DIR}/unsupported")
  file(CREATE_LINK "${MOCAPI_EIGEN_DIR}/unsupported" "${_mocapi_tp}/eigen/unsupported" SYMBOLIC)
endif()
