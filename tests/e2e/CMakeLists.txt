# Recorded-frame end-to-end tests: synthesize takes with ground truth (tools/synth),
# calibrate them, replay them through the board's pipeline and score against truth.
# In-process (no child programs), so they run unchanged under qemu-user.
if(TARGET mocapi_synth_core)
  mocapi_add_test(e2e_accuracy SOURCES test_e2e.cpp LIBS mocapi_test_takes mocapi_fw LABELS e2e TIMEOUT 1500)
endif()
