# LtvRos2.cmake -- find the ROS 2 (rcl C API) shipped by the PyPI wheels in the
# LTV SIL's virtual environment, for any C or C++ flight software.
#
# Usage (in your CMakeLists.txt):
#
#   list(APPEND CMAKE_MODULE_PATH "<the LTV SIL repository>/cmake")
#   include(LtvRos2)                     # sets the variables and targets below
#   add_executable(my_gnc main.c)
#   target_link_libraries(my_gnc PRIVATE ltv::rcl)
#   ltv_ros2_link_messages(my_gnc std_msgs sensor_msgs geometry_msgs builtin_interfaces)
#
# Input (cache variable or environment variable of the same name):
#   LTV_VENV   the virtual environment that `make venv` builds (default: the
#              active $VIRTUAL_ENV, else the .venv beside this cmake/ folder).
#
# Output:
#   LTV_ROS2_PREFIX        the venv (the ROS 2 install prefix)
#   LTV_ROS2_INCLUDE_DIRS  ${prefix}/include/<pkg> of every package (ROS 2 puts the
#                          headers of <pkg> in include/<pkg>/<pkg>/...)
#   LTV_ROS2_LIBRARY_DIRS  ${prefix}/lib and the wheels' bundled third-party libraries
#                          ${prefix}/lib/python3.X/site-packages/ros_*.libs/ (OpenSSL,
#                          tinyxml2, lttng-ust, ... renamed by auditwheel); they are needed on
#                          the link path (librcl.so's DT_NEEDED entries name them) and on the
#                          run path (RPATH) of the executable
#   LTV_ROS2_PYTHON_LIBRARY  libpython of the venv's interpreter (see below)
#   target ltv::rcl        INTERFACE target: include dirs, rcl, rcutils, rmw,
#                          rosidl_runtime_c, rosidl_typesupport_c, libpython, and the RPATH
#   function ltv_ros2_link_messages(target pkg...)   links <pkg>__rosidl_generator_c and
#                          <pkg>__rosidl_typesupport_c of each message package
#
# libpython: librcl.so of the wheels has DT_NEEDED entries on some
# *__rosidl_generator_py libraries (rcl_interfaces, service_msgs, type_description_interfaces,
# ...), which reference CPython symbols (functions and data such as _Py_NoneStruct).  They are
# loaded with the program, so these symbols must resolve when it starts.  We LINK the
# program against the venv interpreter's libpython (with --no-as-needed, since the program
# itself references none of its symbols) rather than LD_PRELOAD it: the executable then runs
# as it is, from any shell, from `ltv run --gnc-cmd`, a debugger or a CI job, with no
# environment to set up.  No Python interpreter is ever started (Py_Initialize is never
# called): libpython is only there to satisfy the dynamic linker.
cmake_minimum_required(VERSION 3.16)

if(TARGET ltv::rcl)
  return()
endif()

if(NOT LTV_VENV)
  if(DEFINED ENV{LTV_VENV})
    set(LTV_VENV "$ENV{LTV_VENV}")
  elseif(DEFINED ENV{VIRTUAL_ENV})
    set(LTV_VENV "$ENV{VIRTUAL_ENV}")
  else()
    get_filename_component(LTV_VENV "${CMAKE_CURRENT_LIST_DIR}/../.venv" ABSOLUTE)
  endif()
endif()
set(LTV_VENV "${LTV_VENV}" CACHE PATH "virtual environment holding the ROS 2 wheels (make venv)")

if(NOT EXISTS "${LTV_VENV}/include/rcl/rcl/rcl.h" OR NOT EXISTS "${LTV_VENV}/lib/librcl.so")
  message(FATAL_ERROR "LtvRos2: no ROS 2 rcl in LTV_VENV=${LTV_VENV} (expected include/rcl/rcl/rcl.h "
                      "and lib/librcl.so); run `make venv` in the LTV SIL repository or pass "
                      "-DLTV_VENV=/path/to/.venv")
endif()
set(LTV_ROS2_PREFIX "${LTV_VENV}")

# Headers: include/<pkg>/<pkg>/... for every package.
file(GLOB _ltv_inc_pkgs LIST_DIRECTORIES true "${LTV_VENV}/include/*")
set(LTV_ROS2_INCLUDE_DIRS "")
foreach(_d IN LISTS _ltv_inc_pkgs)
  get_filename_component(_n "${_d}" NAME)
  if(IS_DIRECTORY "${_d}/${_n}")
    list(APPEND LTV_ROS2_INCLUDE_DIRS "${_d}")
  endif()
endforeach()

# Libraries: lib/ and the wheels' bundled libraries.
file(GLOB _ltv_bundled LIST_DIRECTORIES true "${LTV_VENV}/lib/python3*/site-packages/ros_*.libs")
set(LTV_ROS2_LIBRARY_DIRS "${LTV_VENV}/lib" ${_ltv_bundled})

# libpython of the interpreter the venv was made with.
find_program(LTV_VENV_PYTHON NAMES python3 python PATHS "${LTV_VENV}/bin" NO_DEFAULT_PATH)
if(NOT LTV_VENV_PYTHON)
  message(FATAL_ERROR "LtvRos2: no python in ${LTV_VENV}/bin")
endif()
execute_process(
  COMMAND "${LTV_VENV_PYTHON}" -c
          "import sysconfig, os; print(os.path.join(sysconfig.get_config_var('LIBDIR'), sysconfig.get_config_var('LDLIBRARY')))"
  OUTPUT_VARIABLE LTV_ROS2_PYTHON_LIBRARY OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _ltv_rc)
if(NOT _ltv_rc EQUAL 0 OR NOT EXISTS "${LTV_ROS2_PYTHON_LIBRARY}")
  message(FATAL_ERROR "LtvRos2: cannot find the shared libpython of ${LTV_VENV_PYTHON} "
                      "(got '${LTV_ROS2_PYTHON_LIBRARY}'); the interpreter must be built with --enable-shared")
endif()
get_filename_component(_ltv_pylibdir "${LTV_ROS2_PYTHON_LIBRARY}" DIRECTORY)

function(_ltv_find_lib out name)
  find_library(_ltv_lib_${name} NAMES ${name} PATHS "${LTV_VENV}/lib" NO_DEFAULT_PATH)
  if(NOT _ltv_lib_${name})
    message(FATAL_ERROR "LtvRos2: lib${name}.so not found in ${LTV_VENV}/lib")
  endif()
  set(${out} "${_ltv_lib_${name}}" PARENT_SCOPE)
endfunction()

set(_ltv_core "")
foreach(_l rcl rcutils rmw rosidl_runtime_c rosidl_typesupport_c)
  _ltv_find_lib(_p ${_l})
  list(APPEND _ltv_core "${_p}")
endforeach()

add_library(ltv::rcl INTERFACE IMPORTED)
set_target_properties(ltv::rcl PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${LTV_ROS2_INCLUDE_DIRS}"
  INTERFACE_LINK_LIBRARIES "${_ltv_core};-Wl,--no-as-needed;${LTV_ROS2_PYTHON_LIBRARY};-Wl,--as-needed"
  INTERFACE_LINK_DIRECTORIES "${LTV_ROS2_LIBRARY_DIRS}")
# -rpath-link lets the linker follow librcl.so's DT_NEEDED into the bundled libraries;
# the RPATH (not RUNPATH: it also applies to the dependencies' own look-ups) finds them at run time.
set(_ltv_rpath "${LTV_ROS2_LIBRARY_DIRS};${_ltv_pylibdir}")
string(REPLACE ";" ":" _ltv_rpath_colon "${_ltv_rpath}")
target_link_options(ltv::rcl INTERFACE "LINKER:-rpath-link,${_ltv_rpath_colon}"
                                       "LINKER:-rpath,${_ltv_rpath_colon}" "LINKER:--disable-new-dtags")

function(ltv_ros2_link_messages target)
  foreach(_pkg IN LISTS ARGN)
    foreach(_kind rosidl_generator_c rosidl_typesupport_c)
      _ltv_find_lib(_p "${_pkg}__${_kind}")
      target_link_libraries(${target} PRIVATE "${_p}")
    endforeach()
  endforeach()
endfunction()

message(STATUS "LtvRos2: ROS 2 from ${LTV_ROS2_PREFIX} (libpython: ${LTV_ROS2_PYTHON_LIBRARY})")
