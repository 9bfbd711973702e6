# probekit::scene: the scene model a baker ray-traces (flattened world-space triangle meshes,
# materials with decoded textures, punctual lights, cameras, authored probe volumes) and its
# glTF 2.0 importer. A tool library, never linked by a game.
#
# tinygltf (Debian libtinygltf-dev) is compiled from its header in exactly one source file
# (src/tinygltf_impl.cpp) with its own image and file-system code switched off: every byte it
# sees comes through our resource reader, and images are decoded by src/image_decode.cpp with
# the stb_image functions that probekit::io already compiles.
#
# Compressed glTF files are decoded with Debian's libraries, linked privately (the scene library
# is a tool library; nothing of them reaches runtime or an installed target):
# EXT_meshopt_compression with libmeshoptimizer-dev (CMake package meshoptimizer),
# KHR_draco_mesh_compression with libdraco-dev (CMake package draco) and EXT_texture_webp with
# libwebp-dev (pkg-config module libwebp: Debian 12's libwebp ships no CMake package). Debian's
# libdraco.so exports its own stb_image: a program must have probekit::io (whose stb_image the
# scene's image decoding is written against) before draco on its link line, as CMake orders it
# when draco comes to a program through this library only.
find_package(nlohmann_json REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(draco REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)

file(GLOB PROBEKIT_SCENE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(probekit_scene STATIC ${PROBEKIT_SCENE_SOURCES})
add_library(probekit::scene ALIAS probekit_scene)
target_include_directories(probekit_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(probekit_scene SYSTEM PRIVATE ${STB_INCLUDE_DIR} ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(probekit_scene PUBLIC probekit::runtime probekit::io
                                     PRIVATE nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer draco::draco
                                             PkgConfig::WEBP)
probekit_warnings(probekit_scene)
