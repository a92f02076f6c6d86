# mocapi colours: the marker boxes found on a small hostile take (tools/synth --hostile), the
# config edited in place, the preview PNGs, the backdrop warning and bad inputs.
if(TARGET mocapi_synth_core AND TARGET mocapi)
  mocapi_add_test(colours_tests SOURCES test_colours.cpp LIBS mocapi_test_takes mocapi_fw LABELS firmware e2e TIMEOUT 900)
  mocapi_test_runs_mocapi(colours_tests)
endif()
