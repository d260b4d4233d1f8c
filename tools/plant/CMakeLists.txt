# cmpc-plant: the plant node on SocketCAN (the node itself lives in tools/sil's library).
if(NOT TARGET cmpc::hal_linux)
  return()
endif()
find_package(CLI11 REQUIRED)
add_executable(cmpc-plant src/plant_main.cpp)
target_link_libraries(cmpc-plant PRIVATE cmpc_sil_lib cmpc::hal_linux CLI11::CLI11)
