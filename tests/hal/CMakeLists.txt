# HAL and protocol suites: the codec, E2E and the in-memory bus with its fault injection.
cmpc_add_suite(hal_crc8_check_values test_crc8_check_values.cpp)
cmpc_add_suite(hal_e2e_counter_wraparound test_e2e_counter_wraparound.cpp)
cmpc_add_suite(hal_codec_limits test_codec_limits.cpp)
cmpc_add_suite(hal_memory_bus_faults_detected test_memory_bus_faults_detected.cpp)
foreach(suite hal_crc8_check_values hal_e2e_counter_wraparound hal_codec_limits hal_memory_bus_faults_detected)
  target_link_libraries(${suite} PRIVATE cmpc::can_protocol cmpc::hal_memory)
endforeach()
