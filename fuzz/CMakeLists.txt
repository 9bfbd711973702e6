# libFuzzer targets (PROBEKIT_BUILD_FUZZ, off by default), one per reader of untrusted bytes.
# libFuzzer ships with clang, so this folder needs a clang build of its own, for example
# (fuzz/run.sh does all of this, seeds included):
#   cmake -S . -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DPROBEKIT_BUILD_FUZZ=ON \
#         -DPROBEKIT_BUILD_TESTS=OFF -DPROBEKIT_BUILD_BENCH=OFF -DPROBEKIT_BUILD_RENDER=OFF -DPROBEKIT_SIMD=OFF
#   cmake --build build/fuzz --target probes_reader_fuzz
#   build/fuzz/fuzz/probes_reader_fuzz -max_total_time=60 corpus/
# With -DPROBEKIT_BUILD_TOOLS=OFF only the runtime's target is built.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PROBEKIT_BUILD_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

set(PROBEKIT_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# The libraries are the code under test: instrument them for coverage and for the sanitizers.
# (OpenEXR, Embree and TBB are system libraries and stay uninstrumented; stb_image and tinygltf
# are compiled inside io and scene, so they are covered.)
foreach(lib probekit_runtime probekit_hdr probekit_io probekit_scene probekit_bake)
  if(TARGET ${lib})
    target_compile_options(${lib} PRIVATE ${PROBEKIT_FUZZ_FLAGS})
  endif()
endforeach()

function(probekit_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${PROBEKIT_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

probekit_add_fuzzer(probes_reader_fuzz probekit::runtime)
if(TARGET probekit_io)
  find_path(PROBEKIT_FUZZ_STB_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
  probekit_add_fuzzer(exr_reader_fuzz probekit::io)
  probekit_add_fuzzer(hdr_reader_fuzz probekit::io)
  # Compares with stb_image's own decoder, whose implementation probekit::io compiles.
  target_include_directories(hdr_reader_fuzz SYSTEM PRIVATE ${PROBEKIT_FUZZ_STB_DIR})
  probekit_add_fuzzer(image_decode_fuzz probekit::scene)
  target_include_directories(image_decode_fuzz SYSTEM PRIVATE ${PROBEKIT_FUZZ_STB_DIR})
  # Its seeds are made with the encoders of meshoptimizer, Draco and libwebp; io before Draco,
  # whose shared library exports a stb_image of its own (scene/tests/CMakeLists.txt).
  find_package(meshoptimizer REQUIRED)
  find_package(draco REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
  probekit_add_fuzzer(gltf_import_fuzz probekit::scene probekit::io meshoptimizer::meshoptimizer draco::draco PkgConfig::WEBP)
  probekit_add_fuzzer(shard_part_fuzz probekit::bake)
  probekit_add_fuzzer(json_readers_fuzz probekit::io probekit::scene probekit::bake)
endif()
