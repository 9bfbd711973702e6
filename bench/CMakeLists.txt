# Google Benchmark programs: one per area, never part of the test run.
# Results go to docs/benchmarks.md with date and machine.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE probekit::runtime probekit::hdr benchmark::benchmark benchmark::benchmark_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
  probekit_warnings_relaxed(${name})
endforeach()

# The baker benchmark traces the Cornell box from ../shared with Embree and oneTBB.
if(TARGET bake_bench)
  find_package(TBB REQUIRED)
  target_link_libraries(bake_bench PRIVATE probekit::bake probekit::scene TBB::tbb)
  target_compile_definitions(bake_bench PRIVATE PROBEKIT_SHARED_DIR="${PROBEKIT_SHARED_DIR}")
endif()
