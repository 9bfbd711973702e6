# probekit_add_test_suites(<module> LIBS <libs...> [UNIT_DIRS <dirs...>])
# Builds <module>_unit_tests from the .cpp files of UNIT_DIRS (default: unit; CTest label
# "unit": no data, no GPU) and <module>_data_tests from data/*.cpp (label "data": reads
# ../shared, skips when absent). Test sources include their helpers by folder
# ("world/world_test_util.h"), so the tests folder is on the include path.
function(probekit_add_test_suites module)
  cmake_parse_arguments(ARG "" "" "LIBS;UNIT_DIRS" ${ARGN})
  if(NOT ARG_UNIT_DIRS)
    set(ARG_UNIT_DIRS unit)
  endif()
  foreach(kind unit data)
    set(dirs ${kind})
    if(kind STREQUAL "unit")
      set(dirs ${ARG_UNIT_DIRS})
    endif()
    set(sources "")
    foreach(dir ${dirs})
      file(GLOB dir_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp")
      list(APPEND sources ${dir_sources})
    endforeach()
    if(NOT sources)
      continue()
    endif()
    set(exe ${module}_${kind}_tests)
    add_executable(${exe} ${sources})
    target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${exe} PRIVATE ${ARG_LIBS} probekit_testing GTest::gtest GTest::gtest_main)
    probekit_warnings_relaxed(${exe})
    gtest_discover_tests(${exe}
      PROPERTIES LABELS ${kind}
      DISCOVERY_TIMEOUT 60
      TEST_PREFIX "${module}.")
  endforeach()
endfunction()
