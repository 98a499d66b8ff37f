# The C flight software of the LTV SIL (see README.md).  Builds against the ROS 2 rcl C API
# of the repository's virtual environment (`make venv`) through cmake/LtvRos2.cmake:
#
#   cmake -S examples/c_gnc -B build/c_gnc && cmake --build build/c_gnc
#
# -DLTV_VENV=/path/to/.venv selects another environment.
cmake_minimum_required(VERSION 3.16)
project(ltv_c_gnc LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_LIST_DIR}/../../cmake")
include(LtvRos2)

add_executable(c_gnc src/main.c src/gnc_law.c src/scenario.c)
target_compile_definitions(c_gnc PRIVATE _POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
target_compile_options(c_gnc PRIVATE -Wall -Wextra -Werror=implicit-function-declaration)
target_link_libraries(c_gnc PRIVATE ltv::rcl m)
ltv_ros2_link_messages(c_gnc std_msgs sensor_msgs geometry_msgs builtin_interfaces)
