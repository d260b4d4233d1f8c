# cmpc-physics (optional): the firmware loop in lock-step with a MuJoCo plant node. Built only when
# Debian's libmujoco-dev (2.2.2) is found; scripts/setup.sh installs it with libqhull-dev.
# Debian's mujocoConfig.cmake needs OpenGL found (find_dependency(OpenGL)) and lists
# /usr/include/libqhull_r/ as an include directory (only libqhull-dev creates it), although a
# simulation-only program needs neither; without them, a plain find_library / find_path.
find_package(CLI11 REQUIRED)
find_package(mujoco 2.2 CONFIG QUIET)
set(cmpc_mujoco "")
if(TARGET mujoco::mujoco)
  get_target_property(cmpc_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(cmpc_mj_ok TRUE)
  foreach(dir IN LISTS cmpc_mj_inc)
    if(NOT EXISTS "${dir}")
      set(cmpc_mj_ok FALSE)
    endif()
  endforeach()
  if(cmpc_mj_ok)
    set(cmpc_mujoco mujoco::mujoco)
  endif()
endif()
if(NOT cmpc_mujoco)
  find_library(CMPC_MUJOCO_LIB mujoco)
  find_path(CMPC_MUJOCO_INC mujoco/mujoco.h)
  if(CMPC_MUJOCO_LIB AND CMPC_MUJOCO_INC)
    add_library(cmpc_mujoco_plain INTERFACE)
    target_link_libraries(cmpc_mujoco_plain INTERFACE ${CMPC_MUJOCO_LIB})
    target_include_directories(cmpc_mujoco_plain SYSTEM INTERFACE ${CMPC_MUJOCO_INC})
    set(cmpc_mujoco cmpc_mujoco_plain)
  endif()
endif()
if(NOT cmpc_mujoco)
  message(STATUS "MuJoCo (libmujoco-dev) not found: cmpc-physics is not built and the physics tests are skipped")
  return()
endif()
message(STATUS "MuJoCo found (${cmpc_mujoco}): building cmpc-physics")

add_library(cmpc_physics_lib STATIC src/physics_config.cpp src/robot_model.cpp src/legged_plant.cpp
            src/physics_node.cpp src/physics_run.cpp src/physics_study.cpp)
target_include_directories(cmpc_physics_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_physics_lib PUBLIC cmpc_sil_lib ${cmpc_mujoco} PRIVATE cmpc::candump)

add_executable(cmpc-physics src/physics_main.cpp)
target_link_libraries(cmpc-physics PRIVATE cmpc_physics_lib CLI11::CLI11)
