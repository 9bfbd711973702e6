probekit_add_test_suites(hdr LIBS probekit::hdr)

# The data tests read the packing oracles of ../shared/oracles.
if(TARGET hdr_data_tests)
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(hdr_data_tests PRIVATE nlohmann_json::nlohmann_json)
endif()
