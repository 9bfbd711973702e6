# The probekit program: one binary, thin subcommands over the libraries. Each cli/src/cmd_*.cpp
# registers its own subcommands (see command_registry.h), so adding a command touches no other file.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB PROBEKIT_CLI_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_executable(probekit ${PROBEKIT_CLI_SOURCES})
target_link_libraries(probekit PRIVATE probekit::runtime probekit::io CLI11::CLI11)
target_link_libraries(probekit PRIVATE probekit::scene probekit::bake nlohmann_json::nlohmann_json)
set_target_properties(probekit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
probekit_warnings(probekit)
