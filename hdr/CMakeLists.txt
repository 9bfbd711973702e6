# probekit::hdr: HDR render-target pixel codecs (sRGB, LogLuv, RGBM, 7e3, R11G11B10F, RGB9E5,
# RGBE, Ward LogLuv, PS3Luv), exposure, luminance and tone mapping. Depends on runtime's core
# only (math, CPU features, binary16); C++ standard library only, like the runtime. The manual is
# include/probekit/hdr.h.
set(PROBEKIT_HDR_SOURCES
  src/7e3.cpp src/exposure.cpp src/formats.cpp src/logluv.cpp src/luminance.cpp src/ps3luv.cpp
  src/r11g11b10f.cpp src/rgb9e5.cpp src/rgbe.cpp src/rgbm.cpp src/srgb.cpp src/tonemap.cpp
  src/ward_logluv.cpp)
set(PROBEKIT_HDR_SIMD_SOURCES
  src/7e3_avx2.cpp src/logluv_avx2.cpp src/ps3luv_avx2.cpp src/r11g11b10f_avx2.cpp
  src/rgb9e5_avx2.cpp src/rgbe_avx2.cpp src/rgbm_avx2.cpp src/srgb_avx2.cpp src/ward_logluv_avx2.cpp)

add_library(probekit_hdr STATIC ${PROBEKIT_HDR_SOURCES})
add_library(probekit::hdr ALIAS probekit_hdr)
set_target_properties(probekit_hdr PROPERTIES EXPORT_NAME hdr OUTPUT_NAME probekit_hdr
                                              POSITION_INDEPENDENT_CODE ON)
target_include_directories(probekit_hdr PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(probekit_hdr PUBLIC probekit::runtime)
probekit_warnings(probekit_hdr)
probekit_simd_sources(probekit_hdr ${PROBEKIT_HDR_SIMD_SOURCES})

# The codecs promise that their batched/AVX2 paths equal the scalar reference bit for bit.
probekit_strict_fp(${PROBEKIT_HDR_SOURCES} ${PROBEKIT_HDR_SIMD_SOURCES})
