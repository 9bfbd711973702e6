# probekit_add_test_suites(<module> LIBS <libs...> [UNIT_DIRS <dirs...>] [GL_ENVIRONMENT <VAR=value...>]
#                          [DATA_NEEDS_GL])
# Builds <module>_unit_tests from the .cpp files of UNIT_DIRS (default: unit; CTest label
# "unit": no data, no GPU), <module>_data_tests from data/*.cpp (label "data": reads
# ../shared, skips when absent) and <module>_gl_tests from gl/*.cpp (label "gl": needs an
# OpenGL 4.5 context, skips with a message when the machine cannot give one; GL_ENVIRONMENT is
# set for each of its tests: one VAR=value, since gtest_discover_tests flattens PROPERTIES into
# one list). DATA_NEEDS_GL sets the GL environment for the data suite too; its label stays
# "data" (a second label would not survive that flattening either), and its tests skip without
# a context as the gl suite's do. Test sources include their helpers by folder
# ("world/world_test_util.h"), so the tests folder is on the include path.
function(probekit_add_test_suites module)
  cmake_parse_arguments(ARG "DATA_NEEDS_GL" "" "LIBS;UNIT_DIRS;GL_ENVIRONMENT" ${ARGN})
  if(NOT ARG_UNIT_DIRS)
    set(ARG_UNIT_DIRS unit)
  endif()
  foreach(kind unit data gl)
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
    set(uses_gl OFF)
    if(kind STREQUAL "gl" OR (kind STREQUAL "data" AND ARG_DATA_NEEDS_GL))
      set(uses_gl ON)
    endif()
    set(properties LABELS ${kind})
    if(uses_gl AND ARG_GL_ENVIRONMENT)
      list(APPEND properties ENVIRONMENT "${ARG_GL_ENVIRONMENT}")
    endif()
    gtest_discover_tests(${exe}
      PROPERTIES ${properties}
      DISCOVERY_TIMEOUT 60
      TEST_PREFIX "${module}.")
  endforeach()
endfunction()
