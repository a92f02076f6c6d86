# mocapi colours: the marker boxes found on a small hostile take (tools/synth --hostile), the
# config edited in place, the preview PNGs, the backdrop warning and bad inputs.
if(TARGET mocapi_synth_core AND TARGET mocapi)
  mocapi_add_test(colours_tests SOURCES test_colours.cpp LIBS mocapi_test_takes mocapi_fw LABELS firmware e2e TIMEOUT 900)
  target_compile_definitions(colours_tests PRIVATE MOCAPI_BIN="$<TARGET_FILE:mocapi>")
  add_dependencies(colours_tests mocapi)
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _mocapi_emu)
    target_compile_definitions(colours_tests PRIVATE MOCAPI_RUN_PREFIX="${_mocapi_emu}")
  endif()
endif()
