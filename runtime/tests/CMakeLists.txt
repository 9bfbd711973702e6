# One unit-test program over the runtime's four areas (tests/core, sh, world, format).
probekit_add_test_suites(runtime LIBS probekit::runtime UNIT_DIRS core sh world format)

# The data tests read the oracle JSON files of ../shared/oracles (tests only: the runtime
# library itself stays dependency-free).
if(TARGET runtime_data_tests)
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(runtime_data_tests PRIVATE nlohmann_json::nlohmann_json)
endif()
