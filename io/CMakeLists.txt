# probekit::io: image reading and writing (OpenEXR, stb) and JSON, for the tools and tests.
# Never linked by a game: the runtime stays free of these dependencies.
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)

file(GLOB PROBEKIT_IO_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(probekit_io STATIC ${PROBEKIT_IO_SOURCES})
add_library(probekit::io ALIAS probekit_io)
target_include_directories(probekit_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(probekit_io SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(probekit_io PUBLIC probekit::runtime probekit::hdr nlohmann_json::nlohmann_json
                                  PRIVATE OpenEXR::OpenEXR)
probekit_warnings(probekit_io)
