# A stand-alone project that uses an installed probekit the way an engine would.
cmake_minimum_required(VERSION 3.25)
project(probekit_consumer LANGUAGES CXX)
find_package(probekit REQUIRED)

# One translation unit per manual header, each including that header alone: every manual must
# compile on its own from the installed headers (a header that leans on another's includes
# would break a user who includes only it).
set(manuals probekit/runtime.h probekit/runtime/core.h probekit/runtime/sh.h probekit/runtime/world.h
            probekit/runtime/format.h probekit/hdr.h)
set(manual_sources "")
foreach(header IN LISTS manuals)
  string(MAKE_C_IDENTIFIER "${header}" name)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/manuals/${name}.cpp)
  file(WRITE ${source}.in "#include \"${header}\"\n")
  configure_file(${source}.in ${source} COPYONLY)
  list(APPEND manual_sources ${source})
endforeach()

add_executable(consumer main.cpp ${manual_sources})
target_link_libraries(consumer PRIVATE probekit::runtime probekit::hdr)
