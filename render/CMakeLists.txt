# probekit::render: the OpenGL 4.5 core renderer (headless through EGL, surfaceless platform).
# GL and EGL are loaded by libepoxy (Debian libepoxy-dev); nothing links libGL or libEGL
# directly, so the library loads on machines without them and reports what is missing.
# The GLSL files of shaders/ are embedded at build time (cmake/ProbekitEmbed.cmake), so an
# installed program needs no shader folder; shaders/blocks.h is also compiled as C++ here.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY IMPORTED_TARGET GLOBAL epoxy)
if(NOT EPOXY_FOUND)
  message(FATAL_ERROR "probekit::render needs libepoxy (Debian: apt-get install libepoxy-dev, or run "
                      "scripts/setup.sh); configure with -DPROBEKIT_BUILD_RENDER=OFF to build without the renderer")
endif()
pkg_check_modules(GLFW IMPORTED_TARGET GLOBAL glfw3)
if(NOT GLFW_FOUND)
  message(FATAL_ERROR "probekit::render needs GLFW 3 for `probekit play` (Debian: apt-get install libglfw3-dev, or "
                      "run scripts/setup.sh)")
endif()
include(ProbekitEmbed)

file(GLOB PROBEKIT_RENDER_SOURCES CONFIGURE_DEPENDS src/*.cpp)
file(GLOB PROBEKIT_SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.vert
     ${PROJECT_SOURCE_DIR}/shaders/*.frag ${PROJECT_SOURCE_DIR}/shaders/*.comp ${PROJECT_SOURCE_DIR}/shaders/*.glsl
     ${PROJECT_SOURCE_DIR}/shaders/*.h)
add_library(probekit_render STATIC ${PROBEKIT_RENDER_SOURCES})
add_library(probekit::render ALIAS probekit_render)
probekit_embed_files(probekit_render NAMESPACE probekit::render FUNCTION embedded_shader_files
                     BASE_DIR ${PROJECT_SOURCE_DIR}/shaders HEADER probekit/render/shader.h
                     FILES ${PROBEKIT_SHADER_FILES})
target_include_directories(probekit_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(probekit_render PUBLIC probekit::runtime probekit::hdr probekit::io probekit::scene
                                      PRIVATE PkgConfig::EPOXY PkgConfig::GLFW ${CMAKE_DL_LIBS})
probekit_warnings(probekit_render)
