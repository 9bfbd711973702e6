# probekit::runtime: the part a game links. C++ standard library only: no third-party header may
# appear in include/ or src/ here. Four areas, each a folder of include/probekit/runtime/, src/
# and tests/, and each with a manual header (include/probekit/runtime/<area>.h):
#   core    math, errors, CPU features, binary16, bytes, version
#   sh      the L2 basis, projection, evaluation, rotation, windows, storage encodings, analytic
#           lights, cube-map and lat-long geometry
#   world   volumes, overrides, the volume index and lookup, time averaging, batch lighting,
#           GPU packing
#   format  the .probes reader/writer, CRC-32, whole-file I/O
set(PROBEKIT_RUNTIME_CORE_SOURCES
  src/core/assert.cpp src/core/cpu_features.cpp src/core/half.cpp src/core/version.cpp)
set(PROBEKIT_RUNTIME_SH_SOURCES
  src/sh/basis.cpp src/sh/cubemap.cpp src/sh/eval.cpp src/sh/latlong.cpp src/sh/lights.cpp
  src/sh/project.cpp src/sh/rotate.cpp src/sh/storage.cpp src/sh/window.cpp)
set(PROBEKIT_RUNTIME_WORLD_SOURCES
  src/world/batch_lighting.cpp src/world/gpu_pack.cpp src/world/index.cpp src/world/lookup.cpp
  src/world/overrides.cpp src/world/probe_world.cpp src/world/time_averaging.cpp src/world/visibility.cpp
  src/world/volume.cpp src/world/world_view.cpp)
set(PROBEKIT_RUNTIME_FORMAT_SOURCES
  src/format/crc32.cpp src/format/file_io.cpp src/format/probes_file.cpp)
# Kernels for x86-64 with AVX2, FMA and F16C, chosen at run time (cmake/ProbekitSimd.cmake).
set(PROBEKIT_RUNTIME_CORE_SIMD_SOURCES src/core/half_avx2.cpp)
set(PROBEKIT_RUNTIME_SH_SIMD_SOURCES src/sh/eval_avx2.cpp src/sh/project_avx2.cpp)
set(PROBEKIT_RUNTIME_WORLD_SIMD_SOURCES src/world/lookup_avx2.cpp)

add_library(probekit_runtime STATIC
  ${PROBEKIT_RUNTIME_CORE_SOURCES} ${PROBEKIT_RUNTIME_SH_SOURCES}
  ${PROBEKIT_RUNTIME_WORLD_SOURCES} ${PROBEKIT_RUNTIME_FORMAT_SOURCES})
add_library(probekit::runtime ALIAS probekit_runtime)
set_target_properties(probekit_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME probekit_runtime
                                                  POSITION_INDEPENDENT_CODE ON)
target_include_directories(probekit_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(probekit_runtime PUBLIC cxx_std_20)
# core/version.h's macros, from project(VERSION): generated, so they cannot drift from the
# CMake package version (installed by cmake/ProbekitInstall.cmake).
configure_file(src/core/version_config.h.in
               ${PROJECT_BINARY_DIR}/generated/include/probekit/runtime/core/version_config.h @ONLY)
probekit_warnings(probekit_runtime)
probekit_simd_sources(probekit_runtime ${PROBEKIT_RUNTIME_CORE_SIMD_SOURCES}
                      ${PROBEKIT_RUNTIME_SH_SIMD_SOURCES} ${PROBEKIT_RUNTIME_WORLD_SIMD_SOURCES})

# core's binary16 batches and the world lookup's fast passes promise the bits of their scalar
# references (world/lookup_kernels.h), so those folders build without FMA contraction.
probekit_strict_fp(${PROBEKIT_RUNTIME_CORE_SOURCES} ${PROBEKIT_RUNTIME_CORE_SIMD_SOURCES}
                   ${PROBEKIT_RUNTIME_WORLD_SOURCES} ${PROBEKIT_RUNTIME_WORLD_SIMD_SOURCES})

# The world folder's loops and functions start on 64-byte boundaries: without it the lookup's
# batch speed moved by up to 15 % with edits elsewhere in the same file (where a hot loop fell
# against the core's 64-byte fetch blocks), which made measured changes meaningless.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_property(SOURCE ${PROBEKIT_RUNTIME_WORLD_SOURCES} ${PROBEKIT_RUNTIME_WORLD_SIMD_SOURCES}
               APPEND PROPERTY COMPILE_OPTIONS -falign-loops=64 -falign-functions=64)
endif()
