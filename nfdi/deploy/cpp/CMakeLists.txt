# nfdi's DNF controller as a C library (include/nfdi/dnf.h), against any Pinocchio 4.x that
# find_package(pinocchio) finds: the pip wheel's (CMAKE_PREFIX_PATH=<site-packages>/cmeel.prefix)
# or a ROS install.
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build -j 2
#
# Targets: nfdi_dnf (the shared library); with NFDI_MUJOCO_DIR (the mujoco Python package's
# folder: include/mujoco/mujoco.h, libmujoco.so.<version>) the example nfdi_dnf_mujoco_loop (a
# fixed-rate closed loop against MuJoCo's C API, examples/mujoco_loop.cpp); with NFDI_DNF_TOOLS
# (default ON) the test and
# benchmark programs of nfdi's test suite: nfdi_dnf_rt_check (allocation counting, threads,
# subnormals), nfdi_dnf_rt_check_guarded (the same with Eigen's EIGEN_RUNTIME_NO_MALLOC guard
# and its asserts on), nfdi_dnf_step_bench (step time against the empty loop and raw D+C+g).
cmake_minimum_required(VERSION 3.16)
project(nfdi_dnf LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
option(NFDI_DNF_TOOLS "build the real-time check and the step-time benchmark" ON)

# No FMA contraction: the law's arithmetic is nfdi's Python law's, operation for operation
# (compilers contract a*b + c by default where the instruction set has FMA, e.g. aarch64).
set(NFDI_EXTRA_FLAGS "-ffp-contract=off")

find_package(pinocchio 4.0 REQUIRED)
if(pinocchio_VERSION VERSION_GREATER_EQUAL 5)
  message(FATAL_ERROR "nfdi: needs Pinocchio 4.x, found ${pinocchio_VERSION}")
endif()
include(cmake/EigenConfig.cmake)
nfdi_check_eigen_config()

# The law, the file reader, the C interface and the dynamics terms of the step (Pinocchio's
# precompiled algorithms, called through their Eigen::Ref signatures).
set(NFDI_CORE_SOURCES src/arm_terms.cpp src/c_api.cpp src/data_file.cpp src/dnf_law.cpp
                      src/firing.cpp src/json.cpp src/kernels.cpp src/message.cpp src/premises.cpp
                      src/realign.cpp src/sha256.cpp src/soft_start.cpp
                      src/velocity_estimate.cpp src/latency_predictor.cpp src/own_robot.cpp)

# The one translation unit that instantiates Pinocchio's URDF parser and model reduction
# (the slow part of the build; construction only).
add_library(nfdi_dnf_pinocchio OBJECT src/arm_model.cpp src/arm_observer.cpp)
add_library(nfdi_dnf_core OBJECT ${NFDI_CORE_SOURCES})
foreach(target nfdi_dnf_pinocchio nfdi_dnf_core)
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE ${NFDI_EXTRA_FLAGS} -Wall -Wextra)
  target_compile_definitions(${target} PRIVATE NFDI_DNF_BUILD)
  set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden
                                             VISIBILITY_INLINES_HIDDEN ON)
endforeach()
target_link_libraries(nfdi_dnf_pinocchio PUBLIC pinocchio::pinocchio_parsers)
target_link_libraries(nfdi_dnf_core PUBLIC pinocchio::pinocchio_default)

add_library(nfdi_dnf SHARED $<TARGET_OBJECTS:nfdi_dnf_core> $<TARGET_OBJECTS:nfdi_dnf_pinocchio>)
target_include_directories(nfdi_dnf PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:include>)
target_link_libraries(nfdi_dnf PRIVATE pinocchio::pinocchio_parsers)
install(TARGETS nfdi_dnf LIBRARY DESTINATION lib)
install(FILES include/nfdi/dnf.h include/nfdi/soft_start.h DESTINATION include/nfdi)

if(NFDI_DNF_TOOLS)
  find_package(Threads REQUIRED)
  add_executable(nfdi_dnf_rt_check tools/rt_check.cpp tools/alloc_counter.cpp
                                   $<TARGET_OBJECTS:nfdi_dnf_core>
                                   $<TARGET_OBJECTS:nfdi_dnf_pinocchio>)
  # the step's sources again, with Eigen's runtime malloc guard and every Eigen assert on;
  # linked before the unguarded construction code, so that the guarded copies of Eigen's
  # inline functions are the program's
  add_library(nfdi_dnf_core_guarded OBJECT ${NFDI_CORE_SOURCES})
  target_include_directories(nfdi_dnf_core_guarded PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                                     ${CMAKE_CURRENT_SOURCE_DIR}/tools)
  target_compile_options(nfdi_dnf_core_guarded PRIVATE ${NFDI_EXTRA_FLAGS} -UNDEBUG
                         -include ${CMAKE_CURRENT_SOURCE_DIR}/tools/eigen_guard.hpp)
  target_compile_definitions(nfdi_dnf_core_guarded PRIVATE NFDI_DNF_BUILD
                             EIGEN_RUNTIME_NO_MALLOC)
  target_link_libraries(nfdi_dnf_core_guarded PRIVATE pinocchio::pinocchio_default)
  add_executable(nfdi_dnf_rt_check_guarded tools/rt_check.cpp tools/alloc_counter.cpp
                                           $<TARGET_OBJECTS:nfdi_dnf_core_guarded>
                                           $<TARGET_OBJECTS:nfdi_dnf_pinocchio>)
  target_compile_options(nfdi_dnf_rt_check_guarded PRIVATE -UNDEBUG
                         -include ${CMAKE_CURRENT_SOURCE_DIR}/tools/eigen_guard.hpp)
  target_compile_definitions(nfdi_dnf_rt_check_guarded PRIVATE EIGEN_RUNTIME_NO_MALLOC
                                                               NFDI_EIGEN_GUARD)
  add_executable(nfdi_dnf_step_bench tools/step_bench.cpp $<TARGET_OBJECTS:nfdi_dnf_core>
                                     $<TARGET_OBJECTS:nfdi_dnf_pinocchio>)
  foreach(target nfdi_dnf_rt_check nfdi_dnf_rt_check_guarded nfdi_dnf_step_bench)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/src
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/tools)
    target_compile_options(${target} PRIVATE ${NFDI_EXTRA_FLAGS} -Wall -Wextra)
    target_link_libraries(${target} PRIVATE pinocchio::pinocchio_parsers Threads::Threads)
  endforeach()
endif()

# The example: nfdi's DNF closing a fixed-rate loop around MuJoCo's C API. The mujoco wheel
# ships include/mujoco/mujoco.h and libmujoco.so.<version> but no unversioned libmujoco.so:
# the library is linked by its full path, and the example's RPATH holds its folder.
set(NFDI_MUJOCO_DIR "" CACHE PATH
    "folder with include/mujoco/mujoco.h and libmujoco.so.<version> (the mujoco wheel's)")
if(NFDI_MUJOCO_DIR)
  file(GLOB NFDI_MUJOCO_LIBRARIES "${NFDI_MUJOCO_DIR}/libmujoco.so.*")
  list(SORT NFDI_MUJOCO_LIBRARIES)
  list(LENGTH NFDI_MUJOCO_LIBRARIES NFDI_MUJOCO_COUNT)
  if(NFDI_MUJOCO_COUNT EQUAL 0 OR NOT EXISTS "${NFDI_MUJOCO_DIR}/include/mujoco/mujoco.h")
    message(FATAL_ERROR "nfdi: NFDI_MUJOCO_DIR=${NFDI_MUJOCO_DIR} has no "
                        "include/mujoco/mujoco.h and libmujoco.so.<version>")
  endif()
  list(GET NFDI_MUJOCO_LIBRARIES -1 NFDI_MUJOCO_LIBRARY)
  message(STATUS "nfdi: the MuJoCo example links ${NFDI_MUJOCO_LIBRARY}")
  add_library(nfdi_mujoco SHARED IMPORTED)
  set_target_properties(nfdi_mujoco PROPERTIES IMPORTED_LOCATION "${NFDI_MUJOCO_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${NFDI_MUJOCO_DIR}/include")
  add_executable(nfdi_dnf_mujoco_loop examples/mujoco_loop.cpp)
  target_compile_options(nfdi_dnf_mujoco_loop PRIVATE -Wall -Wextra)
  target_link_libraries(nfdi_dnf_mujoco_loop PRIVATE nfdi_dnf nfdi_mujoco)
  set_target_properties(nfdi_dnf_mujoco_loop PROPERTIES
                        INSTALL_RPATH "$ORIGIN/../lib;${NFDI_MUJOCO_DIR}")
  install(TARGETS nfdi_dnf_mujoco_loop RUNTIME DESTINATION bin)
endif()
