# The Debian package of this build (tools/packaging): contents, Depends, lintian, reproducible
# bytes, the unit's systemd-analyze security score. Host-side tools only; a cross build's
# binary runs under its emulator for the man page.
add_test(NAME packaging_deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_deb.sh
  ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
mocapi_test_programs(TARGETS mocapi LABELS packaging)
set_tests_properties(packaging_deb PROPERTIES LABELS packaging TIMEOUT 300)

# mocapi setup on vivid's nodes in the test VM (label vm): the listing, answers from stdin,
# the udev rule and the configuration edit, with real V4L2 nodes and sysfs.
if(TARGET mocapi AND COMMAND mocapi_add_vm_test)
  mocapi_add_vm_test(packaging_setup_vm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_setup_vm.sh
    $<TARGET_FILE:mocapi> ${PROJECT_SOURCE_DIR} SETUP vivid LABELS packaging TIMEOUT 240)
endif()
