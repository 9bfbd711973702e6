# Install the runtime library, its headers, the CLI and a CMake package config so that
#   find_package(probekit) + target_link_libraries(app probekit::runtime probekit::hdr)
# works in a separate project.
include(CMakePackageConfigHelpers)

install(TARGETS probekit_runtime probekit_hdr EXPORT probekitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY runtime/include/ hdr/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/generated/include/probekit/runtime/core/version_config.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/probekit/runtime/core)
if(TARGET probekit)
  install(TARGETS probekit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

install(EXPORT probekitTargets NAMESPACE probekit:: FILE probekitTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/probekit)
configure_package_config_file(cmake/probekitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/probekitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/probekit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/probekitConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/probekitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/probekitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/probekit)
