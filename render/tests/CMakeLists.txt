# render tests. unit: no GL (the shared blocks' layout, cameras, include expansion); gl: need an
# OpenGL 4.5 context and skip with the context's error when the machine has none; data: render
# Khronos samples from ../shared (skip without it, and without GL). llvmpipe gets a fixed thread
# count so that reruns are comparable byte for byte.
probekit_add_test_suites(render LIBS probekit::render PkgConfig::EPOXY GL_ENVIRONMENT LP_NUM_THREADS=2
                         DATA_NEEDS_GL)
foreach(t render_unit_tests render_gl_tests render_data_tests)
  if(TARGET ${t})
    target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/shaders)
  endif()
endforeach()

# A bad GL environment: Mesa told to offer OpenGL 3.3 at most, so the 4.5 core request fails
# and the error must quote the version the machine has and how to install Mesa.
if(TARGET render_gl_tests)
  add_test(NAME render.ContextFailure.GlVersionTooOld
           COMMAND render_gl_tests --gtest_filter=ContextFailure.*)
  set_tests_properties(render.ContextFailure.GlVersionTooOld PROPERTIES LABELS gl
    ENVIRONMENT "MESA_GL_VERSION_OVERRIDE=3.3;PROBEKIT_TEST_EXPECT_NO_GL45=1")
endif()

# Without a usable driver (Mesa pointed at an empty driver folder) every GL test must skip with
# the context's error, not fail: what CI on a machine without Mesa sees.
if(TARGET render_gl_tests)
  add_test(NAME render.GlTestsSkipWithoutADriver
           COMMAND render_gl_tests --gtest_filter=-ContextFailure.*)
  set_tests_properties(render.GlTestsSkipWithoutADriver PROPERTIES LABELS gl
    ENVIRONMENT "LIBGL_DRIVERS_PATH=${CMAKE_CURRENT_BINARY_DIR}/no-drivers-here"
    PASS_REGULAR_EXPRESSION "no OpenGL 4.5 core context: .*libegl-mesa0"
    FAIL_REGULAR_EXPRESSION "\\[  FAILED  \\]")
endif()
