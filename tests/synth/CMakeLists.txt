# Synthesizer tests: determinism, truth consistency, Y4M headers, calibration points, BVH, hostile options.
if(TARGET mocapi_synth_core)
  mocapi_add_test(synth_tests SOURCES test_synth.cpp test_bvh.cpp test_hostile.cpp LIBS mocapi_synth_core mocapi::cli11 LABELS synth)
endif()
