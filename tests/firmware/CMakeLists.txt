# Firmware tests: take loading (Y4M, raw YUYV, timestamps, layouts), mocapi.conf,
# the INI line reader, poses CSV formatting, and the mocapi program end to end on a tiny generated take.
mocapi_add_test(firmware_take
  SOURCES test_y4m.cpp test_config.cpp test_ini.cpp test_poses_csv.cpp test_observations.cpp test_score.cpp tiny_take.cpp
  LIBS mocapi_fw LABELS firmware)
# mocapi setup on a fake machine (folders standing in for /dev, sysfs and udev's database).
mocapi_add_test(firmware_setup SOURCES test_setup.cpp ${PROJECT_SOURCE_DIR}/tests/hal/fake_v4l2.cpp
  LIBS mocapi_fw mocapi_hal LABELS firmware)
target_include_directories(firmware_setup PRIVATE ${PROJECT_SOURCE_DIR}/tests/hal)
if(TARGET mocapi)
  mocapi_add_test(firmware_cli SOURCES test_cli.cpp tiny_take.cpp LIBS mocapi_fw LABELS firmware e2e)
  mocapi_test_runs_mocapi(firmware_cli)
  # Bad inputs, hostile command lines, interrupted runs; also checks io/README.md's table.
  mocapi_add_test(firmware_bad_input SOURCES test_bad_input.cpp tiny_take.cpp LIBS mocapi_fw LABELS firmware e2e)
  mocapi_test_runs_mocapi(firmware_bad_input)
endif()
# Overlay PNGs and the trajectory SVG on a small rendered take (the synthesizer requires libpng,
# so with it mocapi_fw has the overlay too).
if(TARGET mocapi_synth_core)
  mocapi_add_test(firmware_pictures SOURCES test_pictures.cpp tiny_take.cpp LIBS mocapi_test_takes mocapi_fw LABELS firmware e2e)
endif()
