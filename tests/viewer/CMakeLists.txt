# The avatar viewer (tools/viewer): its JavaScript decoder and playout in node's test runner,
# on PROTOCOL.md's golden bytes and on a `mocapi replay --capture` file compared with
# `mocapi decode`; and the page in headless Chromium fed by `mocapi bridge`, then replaying
# the replay's --capture file (?replay=URL).
if(NOT TARGET mocapi_viewer OR NOT TARGET mocapi OR NOT TARGET mocapi-synth)
  return()
endif()
mocapi_test_programs(TARGETS mocapi mocapi-synth mocapi_viewer LABELS viewer)
set(_vdir ${CMAKE_CURRENT_BINARY_DIR}/take)
add_test(NAME viewer_take
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_take.sh $<TARGET_FILE:mocapi> $<TARGET_FILE:mocapi-synth> ${_vdir})
set_tests_properties(viewer_take PROPERTIES FIXTURES_SETUP viewer_take LABELS "viewer" TIMEOUT 600)

add_test(NAME viewer_node
  COMMAND ${CMAKE_COMMAND} -E env MOCAPI_CAPTURE=${_vdir}/capture.bin MOCAPI_DECODE_CSV=${_vdir}/decode.csv
    MOCAPI_PROTOCOL_MD=${PROJECT_SOURCE_DIR}/firmware/PROTOCOL.md
    ${MOCAPI_NODE} --test ${PROJECT_SOURCE_DIR}/tools/viewer/test/)
set_tests_properties(viewer_node PROPERTIES FIXTURES_REQUIRED viewer_take LABELS "viewer" TIMEOUT 120)

if(MOCAPI_HAVE_WEB_SERVER)
  find_program(MOCAPI_CHROMIUM NAMES chromium chromium-browser google-chrome)
  # The test runs whether or not chromium exists; run_headless.sh skips (77) only without it.
  add_test(NAME viewer_headless
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_headless.sh "${MOCAPI_CHROMIUM}" ${MOCAPI_NODE}
      ${PROJECT_SOURCE_DIR}/tools/viewer/e2e/headless.mjs $<TARGET_FILE:mocapi> ${_vdir}/take
      ${CMAKE_CURRENT_BINARY_DIR}/headless ${MOCAPI_VIEWER_NODE_MODULES})
  set_tests_properties(viewer_headless PROPERTIES FIXTURES_REQUIRED viewer_take LABELS "viewer"
    TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL ON)
  # The bridge on a serial line (a pseudo-terminal): two clients get every packet byte for byte.
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME viewer_bridge_serial
      COMMAND ${MOCAPI_NODE} ${PROJECT_SOURCE_DIR}/tools/viewer/e2e/bridge_serial.mjs $<TARGET_FILE:mocapi>
        ${Python3_EXECUTABLE} ${_vdir}/capture.bin)
    set_tests_properties(viewer_bridge_serial PROPERTIES FIXTURES_REQUIRED viewer_take LABELS "viewer;hal" TIMEOUT 120)
  endif()
endif()

# VMC (OSC) from `mocapi replay --vmc` received by liblo's oscdump: four arm bones in every
# bundle, their rotated T-pose directions within 2 deg of the poses CSV.
find_program(MOCAPI_OSCDUMP oscdump)
find_package(Python3 COMPONENTS Interpreter)
if(MOCAPI_OSCDUMP AND Python3_Interpreter_FOUND)
  add_test(NAME viewer_vmc_oscdump
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_vmc.py $<TARGET_FILE:mocapi>
      ${MOCAPI_OSCDUMP} ${_vdir}/take ${CMAKE_CURRENT_BINARY_DIR}/vmc)
  set_tests_properties(viewer_vmc_oscdump PROPERTIES FIXTURES_REQUIRED viewer_take LABELS "viewer;wire" TIMEOUT 120)
else()
  message(STATUS "viewer: oscdump (liblo-tools) or python3 not found: viewer_vmc_oscdump not run")
endif()

# BVH from `mocapi replay --bvh` read by three.js's BVHLoader: bone directions within 2 deg
# of the poses CSV, frame count and frame time of the take.
add_test(NAME viewer_bvh
  COMMAND ${CMAKE_COMMAND} -E env MOCAPI_NODE_MODULES=${MOCAPI_VIEWER_NODE_MODULES}
    ${CMAKE_CURRENT_SOURCE_DIR}/check_bvh.sh $<TARGET_FILE:mocapi> ${MOCAPI_NODE}
    ${PROJECT_SOURCE_DIR}/tools/viewer/e2e/bvh_check.mjs ${_vdir}/take ${CMAKE_CURRENT_BINARY_DIR}/bvh)
set_tests_properties(viewer_bvh PROPERTIES FIXTURES_REQUIRED viewer_take LABELS "viewer" TIMEOUT 120)
