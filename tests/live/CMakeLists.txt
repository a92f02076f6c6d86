# The live daemon (firmware/src/live): pairing and hand-off logic, the run configuration,
# systemd notification, and end to end: `mocapi run` on replay cameras against `mocapi replay`.
mocapi_add_test(live_unit SOURCES test_pairing.cpp test_run_config.cpp test_notify.cpp test_supervisor.cpp
  LIBS mocapi_fw mocapi_hal LABELS firmware live)

if(TARGET mocapi AND TARGET mocapi_synth_core)
  mocapi_add_test(live_e2e SOURCES test_live_e2e.cpp LIBS mocapi_test_takes mocapi_hal mocapi_packet util
    LABELS firmware live e2e TIMEOUT 600)
  mocapi_test_runs_mocapi(live_e2e)
endif()

# `mocapi run` capturing a take played through two vivid instances, inside the test VM.
if(TARGET mocapi)
  add_executable(live_vivid test_live_vivid.cpp ${PROJECT_SOURCE_DIR}/tests/firmware/tiny_take.cpp)
  target_include_directories(live_vivid PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
  target_link_libraries(live_vivid PRIVATE mocapi_fw mocapi_hal mocapi_packet mocapi_test_vivid util GTest::gtest
    GTest::gtest_main mocapi_warnings)
  target_compile_definitions(live_vivid PRIVATE MOCAPI_BIN="$<TARGET_FILE:mocapi>")
  add_dependencies(live_vivid mocapi)
  if(COMMAND mocapi_add_vm_test)
    mocapi_add_vm_test(live_vivid COMMAND live_vivid SETUP vivid LABELS live e2e TIMEOUT 400 MEM 1024)
  endif()
endif()

# `mocapi run` with the board's LED and button on gpio-sim lines (boards/vm-sim), in the test VM.
if(TARGET mocapi)
  add_executable(live_gpio test_live_gpio.cpp ${PROJECT_SOURCE_DIR}/tests/firmware/tiny_take.cpp)
  target_include_directories(live_gpio PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
  target_link_libraries(live_gpio PRIVATE mocapi_fw mocapi_hal mocapi_packet util mocapi_test_support GTest::gtest
    GTest::gtest_main mocapi_warnings)
  target_compile_definitions(live_gpio PRIVATE MOCAPI_BIN="$<TARGET_FILE:mocapi>"
    MOCAPI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(live_gpio mocapi)
  if(COMMAND mocapi_add_vm_test)
    mocapi_add_vm_test(live_gpio COMMAND live_gpio SETUP vivid gpio-sim LABELS live gpio TIMEOUT 300)
  endif()
endif()

mocapi_add_test(live_replay SOURCES test_replay_source.cpp ${PROJECT_SOURCE_DIR}/tests/firmware/tiny_take.cpp
  LIBS mocapi_fw mocapi_hal LABELS firmware live)
target_include_directories(live_replay PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)

# Fault runs (test_live_faults.cpp): cameras unplugged, stalling, at half rate, timestamps
# jumping back, an unreachable UDP peer, a full disk while recording.
mocapi_add_test(live_faults SOURCES test_live_faults.cpp ${PROJECT_SOURCE_DIR}/tests/firmware/tiny_take.cpp
  LIBS mocapi_fw mocapi_hal mocapi_packet LABELS firmware live TIMEOUT 300)
target_include_directories(live_faults PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
if(TARGET mocapi)
  mocapi_test_runs_mocapi(live_faults)
endif()

# Soak (test_live_soak.cpp): MOCAPI_SOAK_PAIRS frame pairs of a looped take through `mocapi run`
# (default 3000; the full soak, 100000, by the command in firmware/src/live/README.md).
if(TARGET mocapi AND TARGET mocapi_synth_core)
  mocapi_add_test(live_soak SOURCES test_live_soak.cpp LIBS mocapi_test_takes mocapi_packet
    LABELS firmware live soak TIMEOUT 1800)
  mocapi_test_runs_mocapi(live_soak) # under qemu-user it skips: RSS would be the emulator's
endif()
