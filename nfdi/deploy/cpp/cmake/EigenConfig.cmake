# nfdi_check_eigen_config(): refuse a build whose Eigen configuration differs from
# libpinocchio's. Pinocchio's Model and Data hold fixed-size Eigen types whose alignment
# (EIGEN_MAX_ALIGN_BYTES, EIGEN_MAX_STATIC_ALIGN_BYTES) and vectorization (EIGEN_VECTORIZE_*)
# follow the compiler flags: a translation unit built with other flags than libpinocchio
# lays them out differently and crashes at once (e.g. -march=native against the pip wheel).
#
# libpinocchio's configuration is what its CMake package gives a consumer: the probe compiled
# with pinocchio's usage requirements and none of this project's flags (the wheel's and ROS's
# libpinocchio are built for the compiler's baseline instruction set). This build's is the
# probe compiled with CMAKE_CXX_FLAGS, the build type's flags and NFDI_EXTRA_FLAGS.
function(nfdi_eigen_probe out_var flags)
  get_target_property(eigen_dirs Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  set(includes "")
  foreach(dir IN LISTS eigen_dirs)
    list(APPEND includes "-I${dir}")
  endforeach()
  string(MD5 tag "${flags}")
  set(exe "${CMAKE_BINARY_DIR}/eigen_probe_${tag}")
  separate_arguments(flag_list UNIX_COMMAND "${flags}")
  execute_process(
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 ${flag_list} ${includes}
            "${CMAKE_CURRENT_SOURCE_DIR}/cmake/eigen_probe.cpp" -o "${exe}"
    RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "nfdi: cannot compile the Eigen probe with flags '${flags}': ${err}")
  endif()
  execute_process(COMMAND "${exe}" RESULT_VARIABLE rc OUTPUT_VARIABLE text)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "nfdi: the Eigen probe built with flags '${flags}' does not run")
  endif()
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

function(nfdi_check_eigen_config)
  string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type)
  set(ours "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type}} ${NFDI_EXTRA_FLAGS}")
  nfdi_eigen_probe(library "${ours}")
  nfdi_eigen_probe(pinocchio "")
  string(REPLACE "\n" ";" library_lines "${library}")
  string(REPLACE "\n" ";" pinocchio_lines "${pinocchio}")
  set(differences "")
  foreach(line IN LISTS library_lines)
    if(line STREQUAL "")
      continue()
    endif()
    string(REGEX REPLACE "=.*" "" name "${line}")
    string(REGEX REPLACE ".*=" "" mine "${line}")
    set(theirs "?")
    foreach(other IN LISTS pinocchio_lines)
      if(other MATCHES "^${name}=")
        string(REGEX REPLACE ".*=" "" theirs "${other}")
      endif()
    endforeach()
    if(NOT mine STREQUAL theirs)
      list(APPEND differences "${name}: this build ${mine}, libpinocchio ${theirs}")
    endif()
  endforeach()
  if(differences)
    string(REPLACE ";" "\n  " text "${differences}")
    message(FATAL_ERROR
      "nfdi: this build's Eigen configuration differs from libpinocchio's:\n  ${text}\n"
      "Pinocchio's Model and Data would be laid out differently on the two sides (a crash "
      "at the first call). Build without the flags that change it (-march=native, -mavx, "
      "-DEIGEN_MAX_ALIGN_BYTES=...): flags '${ours}'")
  endif()
  message(STATUS "nfdi: Eigen configuration matches libpinocchio's "
                 "(EIGEN_MAX_ALIGN_BYTES, EIGEN_VECTORIZE_*)")
endfunction()
