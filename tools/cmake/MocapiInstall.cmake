# Install layout of the board program (cmake --install; the Debian package is made from it
# by tools/packaging/make-deb.sh):
#   /usr/bin/mocapi
#   /usr/share/mocapi/boards/<board>/board.conf   every board file (data only)
#   /lib/systemd/system/mocapi.service            the daemon (hardened, DynamicUser)
#   /usr/lib/udev/rules.d/60-mocapi.rules         GPIO chips for group gpio
#   /usr/lib/sysusers.d/mocapi.conf               the gpio group where the OS lacks it
#   /usr/share/doc/mocapi/                        README.md, PROTOCOL.md, take-format.md, live.md,
#                                                 calibration.md
#   /etc/mocapi/mocapi.conf, detection.conf       the daemon's configuration (conffiles)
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
install(FILES ${PROJECT_SOURCE_DIR}/firmware/src/take/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}
  RENAME take-format.md)
install(FILES ${PROJECT_SOURCE_DIR}/firmware/src/live/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}
  RENAME live.md)
install(FILES ${PROJECT_SOURCE_DIR}/firmware/src/calib/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}
  RENAME calibration.md)

# /etc/mocapi (conffiles): the daemon's configuration, made from the commented example with
# the board file of this build where the package puts it, and starter detection settings.
# Absolute paths: the service reads /etc whatever the prefix.
set(_run_example ${PROJECT_SOURCE_DIR}/firmware/src/live/run.conf.example)
set(_board_installed ${CMAKE_INSTALL_FULL_DATADIR}/mocapi/boards/${MOCAPI_BOARD}/board.conf)
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
  # make-deb.sh installs with --prefix /usr; a plain `cmake --install` keeps /usr/local.
  set(_board_installed /usr/share/mocapi/boards/${MOCAPI_BOARD}/board.conf)
endif()
file(READ ${_run_example} _run_conf)
string(REGEX REPLACE "\nboard = [^\n]*" "\nboard = ${_board_installed}" _run_conf "${_run_conf}")
if(MOCAPI_BOARD STREQUAL "host-sim")
  # A laptop or desktop: two USB webcams (each UVC camera makes two nodes, the second one
  # for metadata), not the board's replayed streams.
  string(REPLACE "[camera.left]\n" "[camera.left]\ndevice = /dev/video0\n" _run_conf "${_run_conf}")
  string(REPLACE "[camera.right]\n" "[camera.right]\ndevice = /dev/video2\n" _run_conf "${_run_conf}")
endif()
file(WRITE ${CMAKE_BINARY_DIR}/packaging/mocapi.conf "${_run_conf}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_run_example})
install(FILES ${CMAKE_BINARY_DIR}/packaging/mocapi.conf ${_pkg}/detection.conf DESTINATION /etc/mocapi)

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
