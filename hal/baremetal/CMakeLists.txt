# The bare-metal skeleton: CanBus/MonotonicClock over the board port functions of
# include/cmpc_hal/baremetal_port.h, which every image must define (no defaults: a missing port
# function is a link error). Built the way a bare-metal image builds it, so an OS header, an
# exception or RTTI in it fails here already.
set(CMPC_FREESTANDING_FLAGS -ffreestanding -fno-exceptions -fno-rtti -fno-threadsafe-statics)
add_library(cmpc_hal_baremetal STATIC src/baremetal_can.cpp)
add_library(cmpc::hal_baremetal ALIAS cmpc_hal_baremetal)
target_include_directories(cmpc_hal_baremetal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_hal_baremetal PUBLIC cmpc::hal)
# UBSan's vptr check needs the classes' typeinfo, so a sanitized host build keeps RTTI here; the
# check target below always builds without it.
if(CMPC_SANITIZE)
  target_compile_options(cmpc_hal_baremetal PRIVATE -ffreestanding -fno-exceptions)
else()
  target_compile_options(cmpc_hal_baremetal PRIVATE ${CMPC_FREESTANDING_FLAGS})
endif()

# The protocol compiled freestanding too (the bare-metal image links it), like core's
# cmpc_core_freestanding_check.
add_library(cmpc_hal_freestanding_check STATIC ${CMAKE_CURRENT_SOURCE_DIR}/../protocol/src/can_protocol.cpp
                                               ${CMAKE_CURRENT_SOURCE_DIR}/../protocol/src/protocol_filters.cpp
                                               ${CMAKE_CURRENT_SOURCE_DIR}/../protocol/src/plan_assembler.cpp
                                               src/baremetal_can.cpp)
target_link_libraries(cmpc_hal_freestanding_check PRIVATE cmpc::hal)
target_include_directories(cmpc_hal_freestanding_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                                ${CMAKE_CURRENT_SOURCE_DIR}/../protocol/include)
target_compile_options(cmpc_hal_freestanding_check PRIVATE ${CMPC_FREESTANDING_FLAGS})
