# scene tests. Unit tests build glTF files in memory; some of them encode PNG and JPEG textures
# with stb_image_write (compiled into probekit::io), and the volume tests write JSON with
# nlohmann-json. Data tests read ../shared and Debian's assimp-testmodels (both optional).
# The compression tests make their files with the encoders of meshoptimizer, Draco and libwebp.
find_package(nlohmann_json REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(draco REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
probekit_add_test_suites(scene LIBS probekit::scene nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer
                         draco::draco PkgConfig::WEBP)
foreach(t scene_unit_tests scene_data_tests)
  if(TARGET ${t})
    target_include_directories(${t} SYSTEM PRIVATE ${STB_INCLUDE_DIR})
  endif()
endforeach()
