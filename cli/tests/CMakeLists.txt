# CLI tests run the real program: PROBEKIT_CLI_PATH points at it. They read its PNG output with
# stb_image (the implementation is in probekit::io) and environment maps with probekit::bake.
probekit_add_test_suites(cli LIBS probekit::io probekit::bake)
foreach(t cli_unit_tests cli_data_tests)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE PROBEKIT_CLI_PATH="$<TARGET_FILE:probekit>")
    target_include_directories(${t} SYSTEM PRIVATE ${STB_INCLUDE_DIR})
    add_dependencies(${t} probekit)
  endif()
endforeach()
