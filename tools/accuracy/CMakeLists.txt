# mocapi-lossdiag: where a synthesized take's visible markers are lost, stage by stage
# (lossdiag.cpp; tools/synth/README.md, "Where the visible markers are lost"). Host only.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
add_executable(mocapi-lossdiag lossdiag.cpp)
target_link_libraries(mocapi-lossdiag PRIVATE mocapi_synth_core mocapi_fw mocapi_warnings)
