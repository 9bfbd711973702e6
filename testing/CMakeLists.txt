# Helpers shared by every test suite: where ../shared is, temporary folders.
add_library(probekit_testing INTERFACE)
target_include_directories(probekit_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(probekit_testing INTERFACE
  PROBEKIT_SHARED_DIR="${PROBEKIT_SHARED_DIR}"
  PROBEKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Under AddressSanitizer only: a library that the asan test preset preloads so that dlclose
# unloads nothing (see keep_loaded/keep_libraries_loaded.cpp). Built without sanitizers, since
# it is preloaded into programs built without them too (sh, ffmpeg).
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  add_library(probekit_keep_loaded MODULE keep_loaded/keep_libraries_loaded.cpp)
  target_compile_options(probekit_keep_loaded PRIVATE -fno-sanitize=all)
  target_link_options(probekit_keep_loaded PRIVATE -fno-sanitize=all)
endif()
