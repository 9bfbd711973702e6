# scene tests. Unit tests build glTF files in memory; some of them encode PNG and JPEG textures
# with stb_image_write (compiled into probekit::io), and the volume tests write JSON with
# nlohmann-json. Data tests read ../shared and Debian's assimp-testmodels (both optional).
# The compression tests make their files with the encoders of meshoptimizer, Draco and libwebp.
# probekit::io comes before Draco on the link line: Debian's libdraco.so exports a stb_image of
# its own (stbi_load_from_memory and the rest), and a program that names draco before io would
# bind the scene's PNG and JPEG decoding to that copy instead of io's (ImageDecode tests catch it).
find_package(nlohmann_json REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(draco REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
probekit_add_test_suites(scene LIBS probekit::scene probekit::io nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer
                         draco::draco PkgConfig::WEBP)
foreach(t scene_unit_tests scene_data_tests)
  if(TARGET ${t})
    target_include_directories(${t} SYSTEM PRIVATE ${STB_INCLUDE_DIR})
  endif()
endforeach()
