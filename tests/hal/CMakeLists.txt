# HAL and protocol suites: the codec, E2E and the in-memory bus with its fault injection.
cmpc_add_suite(hal_crc8_check_values test_crc8_check_values.cpp)
cmpc_add_suite(hal_e2e_counter_wraparound test_e2e_counter_wraparound.cpp)
cmpc_add_suite(hal_codec_limits test_codec_limits.cpp)
cmpc_add_suite(hal_memory_bus_faults_detected test_memory_bus_faults_detected.cpp)
cmpc_add_suite(hal_receiver_state test_receiver_state.cpp)
cmpc_add_suite(hal_protocol_filters test_protocol_filters.cpp)
cmpc_add_suite(hal_footstep_plan_messages test_footstep_plan_messages.cpp)
foreach(suite hal_crc8_check_values hal_e2e_counter_wraparound hal_codec_limits hal_memory_bus_faults_detected
        hal_receiver_state hal_protocol_filters hal_footstep_plan_messages)
  target_link_libraries(${suite} PRIVATE cmpc::can_protocol cmpc::hal_memory)
endforeach()
cmpc_add_suite(hal_baremetal_backend test_baremetal_backend.cpp)
target_link_libraries(hal_baremetal_backend PRIVATE cmpc::hal_baremetal)
# Counts every malloc of its process: one executable of its own.
cmpc_add_suite(hal_allocates_nothing test_hal_allocates_nothing.cpp ../core/allocation_counter.cpp)
target_link_libraries(hal_allocates_nothing PRIVATE cmpc::can_protocol cmpc::hal_memory)

# candump logs (tools/can): round trip, a hand-written log, the atomic writer.
if(TARGET cmpc_candump)
  cmpc_add_suite(can_candump_logs test_candump_logs.cpp)
  target_link_libraries(can_candump_logs PRIVATE cmpc::candump)
  target_compile_definitions(can_candump_logs PRIVATE CMPC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  set_tests_properties(can_candump_logs PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()

# The DBC: the committed file is the table's (regenerate: cmpc-can dbc -o hal/protocol/cmpc.dbc),
# and software this project did not write (Debian's python3-canmatrix, python3-can) reads it and
# the project's logs with the same values as the project's decoder.
if(TARGET cmpc-can)
  add_test(NAME can_dbc_matches_table
           COMMAND cmpc-can dbc --check ${PROJECT_SOURCE_DIR}/hal/protocol/cmpc.dbc)
  add_test(NAME can_message_doc_matches_table
           COMMAND cmpc-can table --check ${PROJECT_SOURCE_DIR}/hal/protocol/messages.md)
  add_test(NAME can_dbc_decodes_with_canmatrix
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc_with_canmatrix.py
                   $<TARGET_FILE:cmpc-can> ${PROJECT_SOURCE_DIR}/hal/protocol/cmpc.dbc ${CMAKE_CURRENT_BINARY_DIR}/canmatrix)
  # A mismatch must fail: a DBC with one changed scale is refused.
  add_test(NAME can_dbc_check_detects_a_change
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:cmpc-can> -DDBC=${PROJECT_SOURCE_DIR}/hal/protocol/cmpc.dbc
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/dbc_changed.dbc -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_dbc_mismatch.cmake)
endif()

# libFuzzer harnesses, built by clang in a script (the main build is g++), run for a bounded time
# on their committed seed corpora; a crash, or clang/libFuzzer missing, fails the test.
set(CMPC_FUZZ_SECONDS 15 CACHE STRING "run time of each libFuzzer test, seconds")
add_test(NAME hal_fuzz_frame_decoder
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_frame_decoder.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_decoder ${CMAKE_CURRENT_BINARY_DIR}/fuzz ${CMPC_FUZZ_SECONDS}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/hal/protocol/src/can_protocol.cpp)
add_test(NAME can_fuzz_candump_reader
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_candump_reader.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_candump ${CMAKE_CURRENT_BINARY_DIR}/fuzz ${CMPC_FUZZ_SECONDS}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/can/src/candump.cpp)
add_test(NAME hal_fuzz_plan_assembler
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_plan_assembler.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_plan ${CMAKE_CURRENT_BINARY_DIR}/fuzz ${CMPC_FUZZ_SECONDS}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/hal/protocol/src/can_protocol.cpp
                 ${PROJECT_SOURCE_DIR}/hal/protocol/src/plan_assembler.cpp)
set_tests_properties(hal_fuzz_frame_decoder can_fuzz_candump_reader hal_fuzz_plan_assembler PROPERTIES TIMEOUT 300)
