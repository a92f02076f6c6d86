# libFuzzer targets for every parser of untrusted bytes (build with the `fuzz` preset:
# clang-14, -fsanitize=fuzzer-no-link,address,undefined on the whole tree). Run them with
# tools/fuzz/run.sh, which seeds each from files in the tree and bounds the time.
option(MOCAPI_FUZZ "Build the libFuzzer targets (clang only)" OFF)
set(_fuzz_targets y4m raw_yuyv timestamps config calib_file calib_points detect mjpeg)
if(NOT MOCAPI_FUZZ)
  # Regression runs, in every other build: each target's inputs (inputs/TARGET: small files the
  # reader accepts, and every input a fuzz run crashed on) once through the same
  # LLVMFuzzerTestOneInput, with regress_main.cpp in place of libFuzzer; under the asan preset
  # with the sanitizers. The wire decoder's harness is tests/wire/fuzz_packet.cpp.
  foreach(t IN LISTS _fuzz_targets ITEMS packet)
    if(t STREQUAL "packet")
      add_executable(fuzz_regress_${t} ${PROJECT_SOURCE_DIR}/tests/wire/fuzz_packet.cpp regress_main.cpp)
      target_link_libraries(fuzz_regress_${t} PRIVATE mocapi_packet mocapi_warnings)
    else()
      add_executable(fuzz_regress_${t} fuzz_${t}.cpp regress_main.cpp)
      target_link_libraries(fuzz_regress_${t} PRIVATE mocapi_fw mocapi_warnings)
    endif()
    if(t STREQUAL "mjpeg")
      # The decoder's header is hal's own (hal/src); hal links libjpeg-turbo when found.
      target_include_directories(fuzz_regress_${t} PRIVATE ${PROJECT_SOURCE_DIR}/hal/src)
    endif()
    add_test(NAME fuzz_regress_${t} COMMAND fuzz_regress_${t} ${CMAKE_CURRENT_SOURCE_DIR}/inputs/${t})
    set_tests_properties(fuzz_regress_${t} PROPERTIES LABELS "firmware;fuzz" TIMEOUT 300)
    mocapi_test_programs(TARGETS fuzz_regress_${t} LABELS firmware fuzz)
  endforeach()
  return()
endif()
foreach(t IN LISTS _fuzz_targets)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE mocapi_fw)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
target_include_directories(fuzz_mjpeg PRIVATE ${PROJECT_SOURCE_DIR}/hal/src)
