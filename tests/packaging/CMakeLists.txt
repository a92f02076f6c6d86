# The Debian package of this build (tools/packaging): contents, Depends, lintian, reproducible
# bytes, the unit's systemd-analyze security score. Host-side tools only; a cross build's
# binary runs under its emulator for the man page.
add_test(NAME packaging_deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_deb.sh
  ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
mocapi_test_programs(TARGETS mocapi LABELS packaging)
set_tests_properties(packaging_deb PROPERTIES LABELS packaging TIMEOUT 300)
