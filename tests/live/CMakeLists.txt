# The live daemon (firmware/src/live): pairing and hand-off logic, the run configuration,
# systemd notification, and end to end: `mocapi run` on replay cameras against `mocapi replay`.
mocapi_add_test(live_unit SOURCES test_pairing.cpp test_run_config.cpp test_notify.cpp
  LIBS mocapi_fw mocapi_hal LABELS firmware live)

if(TARGET mocapi AND TARGET mocapi_synth_core)
  mocapi_add_test(live_e2e SOURCES test_live_e2e.cpp LIBS mocapi_synth_core mocapi_hal mocapi_packet util
    LABELS firmware live e2e TIMEOUT 600)
  target_compile_definitions(live_e2e PRIVATE MOCAPI_BIN="$<TARGET_FILE:mocapi>")
  add_dependencies(live_e2e mocapi)
endif()
