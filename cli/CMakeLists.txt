# The probekit program: one binary, thin subcommands over the libraries. Each cli/src/cmd_*.cpp
# registers its own subcommands (see command_registry.h), so adding a command touches no other file.
# Without the renderer (-DPROBEKIT_BUILD_RENDER=OFF) the commands that draw with it are left out.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB PROBEKIT_CLI_SOURCES CONFIGURE_DEPENDS src/*.cpp)
if(NOT TARGET probekit_render)
  list(FILTER PROBEKIT_CLI_SOURCES EXCLUDE REGEX "(cmd_render|cmd_play|race_inputs)\\.cpp$")
endif()
add_executable(probekit ${PROBEKIT_CLI_SOURCES})
target_link_libraries(probekit PRIVATE probekit::runtime probekit::io CLI11::CLI11)
target_link_libraries(probekit PRIVATE probekit::scene probekit::bake nlohmann_json::nlohmann_json)
if(TARGET probekit_render)
  target_link_libraries(probekit PRIVATE probekit::render)
  target_compile_definitions(probekit PRIVATE PROBEKIT_HAVE_RENDER=1)
endif()
set_target_properties(probekit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
probekit_warnings(probekit)
