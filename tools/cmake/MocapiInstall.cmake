# Install layout of the board program (cmake --install; the Debian package is made from it
# by tools/packaging/make-deb.sh):
#   /usr/bin/mocapi
#   /usr/share/mocapi/boards/<board>/board.conf   every board file (data only)
#   /lib/systemd/system/mocapi.service            the daemon (hardened, DynamicUser)
#   /usr/lib/udev/rules.d/60-mocapi.rules         GPIO chips for group gpio
#   /usr/lib/sysusers.d/mocapi.conf               the gpio group where the OS lacks it
#   /usr/share/doc/mocapi/                        README.md, PROTOCOL.md
# Paths outside the prefix (systemd, udev) follow Debian 12: units in /lib/systemd/system.
include(GNUInstallDirs)

if(TARGET mocapi)
  install(TARGETS mocapi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/boards/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mocapi/boards
  FILES_MATCHING PATTERN "board.conf")
set(_pkg ${PROJECT_SOURCE_DIR}/tools/packaging)
install(FILES ${_pkg}/mocapi.service DESTINATION /lib/systemd/system)
install(FILES ${_pkg}/60-mocapi.rules DESTINATION /usr/lib/udev/rules.d)
install(FILES ${_pkg}/sysusers.conf DESTINATION /usr/lib/sysusers.d RENAME mocapi.conf)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/firmware/PROTOCOL.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})

# What tools/packaging/make-deb.sh needs to know about this build, as shell assignments.
string(REPLACE ";" " " _emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
file(WRITE ${CMAKE_BINARY_DIR}/mocapi-package.env
  "version='${PROJECT_VERSION}'\nprocessor='${CMAKE_SYSTEM_PROCESSOR}'\nemulator='${_emulator}'\nsysroot='${MOCAPI_SYSROOT_USED}'\nboard='${MOCAPI_BOARD}'\n")

# `cmake --build <dir> --target deb`: the Debian package of this build, in <dir>/deb.
if(TARGET mocapi)
  add_custom_target(deb
    COMMAND bash ${PROJECT_SOURCE_DIR}/tools/packaging/make-deb.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/deb
    COMMENT "Debian package (tools/packaging/make-deb.sh)"
    VERBATIM)
  add_dependencies(deb mocapi)
endif()
