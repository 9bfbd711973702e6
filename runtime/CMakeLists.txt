# probekit::runtime: the part a game links. C++ standard library only: no third-party
# header may appear in include/ or src/ here.
file(GLOB PROBEKIT_RUNTIME_SOURCES CONFIGURE_DEPENDS src/*.cpp)
file(GLOB PROBEKIT_RUNTIME_SIMD_SOURCES CONFIGURE_DEPENDS src/*_avx2.cpp)
list(REMOVE_ITEM PROBEKIT_RUNTIME_SOURCES ${PROBEKIT_RUNTIME_SIMD_SOURCES})

add_library(probekit_runtime STATIC ${PROBEKIT_RUNTIME_SOURCES})
add_library(probekit::runtime ALIAS probekit_runtime)
set_target_properties(probekit_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME probekit_runtime
                                                  POSITION_INDEPENDENT_CODE ON)
target_include_directories(probekit_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(probekit_runtime PUBLIC cxx_std_20)
target_compile_definitions(probekit_runtime PRIVATE
  PROBEKIT_VERSION_STRING="${PROJECT_VERSION}")
probekit_warnings(probekit_runtime)

# Kernels for x86-64 with AVX2, FMA and F16C live in *_avx2.cpp files compiled with those
# flags; the portable code picks them at run time (see src/cpu_features.cpp), so the library
# still runs on any x86-64 and builds on other architectures with PROBEKIT_SIMD=OFF.
if(PROBEKIT_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND PROBEKIT_RUNTIME_SIMD_SOURCES)
  target_sources(probekit_runtime PRIVATE ${PROBEKIT_RUNTIME_SIMD_SOURCES})
  set_source_files_properties(${PROBEKIT_RUNTIME_SIMD_SOURCES} PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-mf16c")
  target_compile_definitions(probekit_runtime PRIVATE PROBEKIT_HAVE_AVX2_KERNELS=1)
endif()

# The HDR codecs promise that their batched/AVX2 paths equal the scalar reference bit for bit,
# so neither side may let the compiler fuse a multiply and an add into one FMA (GCC does that
# to intrinsics and, with -march flags, to scalar code; -ffp-contract=fast is its C++ default).
# The world lookup's fast passes make the same promise to its general rule
# (world_lookup_kernels.h).
file(GLOB PROBEKIT_RUNTIME_HDR_SOURCES CONFIGURE_DEPENDS src/hdr_*.cpp src/half*.cpp src/tonemap*.cpp
     src/world_lookup*.cpp)
if(PROBEKIT_RUNTIME_HDR_SOURCES AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_property(SOURCE ${PROBEKIT_RUNTIME_HDR_SOURCES} APPEND PROPERTY COMPILE_OPTIONS "-ffp-contract=off")
endif()

# The world lookup's loops and functions start on 64-byte boundaries: without it its batch
# speed moved by up to 15 % with edits elsewhere in the same file (where a hot loop fell
# against the core's 64-byte fetch blocks), which made measured changes meaningless.
file(GLOB PROBEKIT_RUNTIME_LOOKUP_SOURCES CONFIGURE_DEPENDS src/world_lookup*.cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_property(SOURCE ${PROBEKIT_RUNTIME_LOOKUP_SOURCES} APPEND PROPERTY COMPILE_OPTIONS "-falign-loops=64;-falign-functions=64")
endif()
