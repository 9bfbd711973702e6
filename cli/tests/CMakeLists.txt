# CLI tests run the real program: PROBEKIT_CLI_PATH points at it. They read its PNG output with
# stb_image (the implementation is in probekit::io) and environment maps with probekit::bake.
# gl/: `probekit render` and `probekit play` (label gl: they skip with the program's message
# without an OpenGL 4.5 context); the data suite renders a Khronos sample too. llvmpipe gets a
# fixed thread count, as in render/tests (the tests also set it in each child's environment).
probekit_add_test_suites(cli LIBS probekit::io probekit::bake GL_ENVIRONMENT LP_NUM_THREADS=2 DATA_NEEDS_GL)
foreach(t cli_unit_tests cli_data_tests cli_gl_tests)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE PROBEKIT_CLI_PATH="$<TARGET_FILE:probekit>")
    target_include_directories(${t} SYSTEM PRIVATE ${STB_INCLUDE_DIR})
    add_dependencies(${t} probekit)
  endif()
endforeach()

# Without a usable driver (Mesa pointed at an empty driver folder, which the program inherits)
# every render test must skip with the program's message, not fail: what CI without Mesa sees.
if(TARGET cli_gl_tests)
  add_test(NAME cli.GlTestsSkipWithoutADriver COMMAND cli_gl_tests)
  set_tests_properties(cli.GlTestsSkipWithoutADriver PROPERTIES LABELS gl
    ENVIRONMENT "LIBGL_DRIVERS_PATH=${CMAKE_CURRENT_BINARY_DIR}/no-drivers-here"
    PASS_REGULAR_EXPRESSION "no OpenGL 4.5 core context: .*libegl-mesa0"
    FAIL_REGULAR_EXPRESSION "\\[  FAILED  \\]")
endif()
