# The live daemon (firmware/src/live): pairing and hand-off logic, the run configuration,
# systemd notification, and end to end: `mocapi run` on replay cameras against `mocapi replay`.
mocapi_add_test(live_unit SOURCES test_pairing.cpp test_run_config.cpp test_notify.cpp
  LIBS mocapi_fw mocapi_hal LABELS firmware live)
