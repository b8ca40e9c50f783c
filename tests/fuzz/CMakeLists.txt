# The libFuzzer targets of the board protocol, a project of its own built with clang (the main
# build uses GCC): scripts/fuzz.sh configures it and runs each target for a bounded time.
cmake_minimum_required(VERSION 3.25)
project(jointd_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): CXX=clang++")
endif()
find_package(yaml-cpp REQUIRED CONFIG)
find_package(Threads REQUIRED)

set(JOINTD_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
add_compile_options(-fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1
                    -Wall -Wextra)
add_link_options(-fsanitize=fuzzer,address,undefined)

add_library(fuzz_protocol STATIC
  ${JOINTD_ROOT}/hal/can/codec.cpp
  ${JOINTD_ROOT}/hal/socketcan/can_host.cpp
  ${JOINTD_ROOT}/hal/socketcan/host_safety.cpp
  ${JOINTD_ROOT}/hal/socketcan/host_settings.cpp
  ${JOINTD_ROOT}/hal/socketcan/host_events.cpp
  ${JOINTD_ROOT}/hal/socketcan/joint_tracker.cpp
  ${JOINTD_ROOT}/hal/socketcan/transport.cpp
  ${JOINTD_ROOT}/hal/can_board_sim/board_simulator.cpp
  ${JOINTD_ROOT}/hal/arming.cpp
  ${JOINTD_ROOT}/hal/registry.cpp
  ${JOINTD_ROOT}/settings/config_source.cpp
  ${JOINTD_ROOT}/settings/config_reader.cpp
  ${JOINTD_ROOT}/hal/joint_map.cpp
  ${JOINTD_ROOT}/hal/mock_backend.cpp
  ${JOINTD_ROOT}/rt/loop_clock.cpp
  ${JOINTD_ROOT}/rt/syscall_filter.cpp)
target_include_directories(fuzz_protocol PUBLIC
  ${JOINTD_ROOT}/hal/include ${JOINTD_ROOT}/hal/can/include ${JOINTD_ROOT}/hal/socketcan/include
  ${JOINTD_ROOT}/hal/can_board_sim/include ${JOINTD_ROOT}/rt/include ${JOINTD_ROOT}/settings/include)
target_link_libraries(fuzz_protocol PUBLIC yaml-cpp Threads::Threads)

foreach(target can_codec_fuzz can_bus_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE fuzz_protocol)
endforeach()

# The control socket's request parser and dispatcher over the daemon (control.cmake).
include(control.cmake)
