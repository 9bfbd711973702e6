# One unit-test program over the runtime's four areas (tests/core, sh, world, format).
probekit_add_test_suites(runtime LIBS probekit::runtime UNIT_DIRS core sh world format)
# Lets core/cpu_features_test.cpp compare the detection with the compiler's when the library
# was built with its AVX2 kernels.
if(PROBEKIT_USE_AVX2)
  target_compile_definitions(runtime_unit_tests PRIVATE PROBEKIT_HAVE_AVX2_KERNELS=1)
endif()

# The data tests read the oracle JSON files of ../shared/oracles (tests only: the runtime
# library itself stays dependency-free).
if(TARGET runtime_data_tests)
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(runtime_data_tests PRIVATE nlohmann_json::nlohmann_json)
endif()
