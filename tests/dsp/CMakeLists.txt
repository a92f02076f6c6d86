# One test executable per tests/dsp/test_*.cpp, each linking mocapi_dsp only.
file(GLOB MOCAPI_DSP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS MOCAPI_DSP_TESTS)
  get_filename_component(name ${src} NAME_WE)
  mocapi_add_test(dsp_${name} SOURCES ${src} LIBS mocapi_dsp LABELS dsp)
endforeach()
