# Project-level tests: a separate CMake project that consumes the installed package. It is built
# with this build's compiler and linker flags: libraries built with a sanitizer (the asan preset)
# link only into programs that bring its runtime.
add_test(NAME install.consumer
  COMMAND ${CMAKE_COMMAND}
    -DPROBEKIT_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DGENERATOR=${CMAKE_GENERATOR}
    "-DPACKAGE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DPACKAGE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS unit TIMEOUT 300)
