# probekit::render: the OpenGL 4.5 core renderer (headless through EGL, surfaceless platform).
# GL and EGL are loaded by libepoxy (Debian libepoxy-dev); nothing links libGL or libEGL
# directly, so the library loads on machines without them and reports what is missing.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY IMPORTED_TARGET GLOBAL epoxy)
if(NOT EPOXY_FOUND)
  message(FATAL_ERROR "probekit::render needs libepoxy (Debian: apt-get install libepoxy-dev, or run "
                      "scripts/setup.sh); configure with -DPROBEKIT_BUILD_RENDER=OFF to build without the renderer")
endif()

file(GLOB PROBEKIT_RENDER_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(probekit_render STATIC ${PROBEKIT_RENDER_SOURCES})
add_library(probekit::render ALIAS probekit_render)
target_include_directories(probekit_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(probekit_render PUBLIC probekit::runtime probekit::hdr probekit::io probekit::scene
                                      PRIVATE PkgConfig::EPOXY ${CMAKE_DL_LIBS})
probekit_warnings(probekit_render)
