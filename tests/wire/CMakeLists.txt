# The wire protocol (firmware/PROTOCOL.md): encoder, C99 decoder, serial/UDP outputs,
# replay --udp/--serial and decode end to end, an independent Python decoder.
mocapi_add_test(wire_packet SOURCES test_packet.cpp LIBS mocapi_fw LABELS firmware wire)
mocapi_add_test(wire_decoder SOURCES test_decoder.cpp LIBS mocapi_fw LABELS firmware wire)
mocapi_add_test(wire_vmc SOURCES test_vmc.cpp LIBS mocapi_fw LABELS firmware wire)

# The same decoder test under AddressSanitizer + UBSan (host builds; the decoder is
# header-only, so the test's own translation unit holds all of it).
include(CheckCXXSourceCompiles)
if(NOT CMAKE_CROSSCOMPILING)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=address,undefined")
  set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=address,undefined")
  check_cxx_source_compiles("int main() { return 0; }" MOCAPI_HAVE_ASAN)
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(MOCAPI_HAVE_ASAN)
    mocapi_add_test(wire_decoder_asan SOURCES test_decoder.cpp LIBS mocapi_fw LABELS firmware wire)
    target_compile_options(wire_decoder_asan PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_link_options(wire_decoder_asan PRIVATE -fsanitize=address,undefined)
  endif()
endif()

# packet.h really compiled as C99, pedantic, warnings as errors.
add_executable(wire_packet_c99 test_packet_c99.c)
target_link_libraries(wire_packet_c99 PRIVATE mocapi_packet)
set_target_properties(wire_packet_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(wire_packet_c99 PRIVATE -std=c99 -Wall -Wextra -pedantic -Werror)
add_test(NAME wire_packet_c99 COMMAND ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:wire_packet_c99>)
mocapi_test_programs(TARGETS wire_packet_c99 LABELS firmware wire)
set_tests_properties(wire_packet_c99 PROPERTIES LABELS "firmware;wire" TIMEOUT 60)

# The independent Python decoder (stdlib only) on the worked example of PROTOCOL.md.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME wire_python_golden
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/decode_packets.py
      --golden ${PROJECT_SOURCE_DIR}/firmware/PROTOCOL.md)
  set_tests_properties(wire_python_golden PROPERTIES LABELS "firmware;wire" TIMEOUT 60)
endif()

# hal outputs through the OS: pseudo-terminal pairs and loopback UDP only (bounded in
# count and time, safe on CI).
mocapi_add_test(wire_hal SOURCES test_hal_serial.cpp test_hal_udp.cpp LIBS mocapi_fw mocapi_hal LABELS hal wire TIMEOUT 120)
target_link_libraries(wire_hal PRIVATE util)
if(CMAKE_CROSSCOMPILING_EMULATOR)
  target_compile_definitions(wire_hal PRIVATE MOCAPI_UNDER_EMULATOR=1)
endif()

# replay --udp/--serial/--capture and decode end to end (child processes; loopback UDP and
# pseudo-terminals only), checked by the independent Python decoder too.
if(TARGET mocapi AND Python3_Interpreter_FOUND)
  set(_wire_cli_libs mocapi_fw util)
  if(TARGET mocapi_synth_core)
    list(APPEND _wire_cli_libs mocapi_test_takes)
  endif()
  mocapi_add_test(wire_cli SOURCES test_wire_cli.cpp ../firmware/tiny_take.cpp
    LIBS ${_wire_cli_libs} LABELS firmware wire TIMEOUT 300)
  mocapi_test_runs_mocapi(wire_cli)
  target_compile_definitions(wire_cli PRIVATE MOCAPI_PYTHON="${Python3_EXECUTABLE}")
  if(TARGET mocapi_synth_core)
    target_compile_definitions(wire_cli PRIVATE MOCAPI_HAVE_SYNTH=1)
  endif()
endif()

# libFuzzer harness for packet.h (clang builds): a bounded ctest run over the golden seed.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND NOT CMAKE_CROSSCOMPILING)
  add_executable(wire_fuzz_packet fuzz_packet.cpp)
  target_link_libraries(wire_fuzz_packet PRIVATE mocapi_packet)
  target_compile_options(wire_fuzz_packet PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(wire_fuzz_packet PRIVATE -fsanitize=fuzzer,address,undefined)
  add_test(NAME wire_fuzz_packet COMMAND wire_fuzz_packet -runs=200000 -seed=1)
  mocapi_test_programs(TARGETS wire_fuzz_packet LABELS firmware wire)
  set_tests_properties(wire_fuzz_packet PROPERTIES LABELS "firmware;wire" TIMEOUT 300)
endif()

# hal::WebServer (civetweb) on loopback, with civetweb's own client as the viewers.
if(MOCAPI_HAVE_WEB_SERVER AND NOT CMAKE_CROSSCOMPILING)
  mocapi_add_test(wire_web_server SOURCES test_web_server.cpp LIBS mocapi_hal ${CIVETWEB_LIBRARY} LABELS hal wire TIMEOUT 120)
  target_include_directories(wire_web_server PRIVATE ${CIVETWEB_INCLUDE_DIR})
endif()
