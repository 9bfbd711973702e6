// The render-target encodings' numbers, shared by C++ (render/src/hdr_target.cpp) and GLSL
// (hdr_target.glsl): the argument of pk_encode_target / pk_decode_target. Each is the value of
// probekit::HdrFormat (hdr/formats.h) for that encoding, so there is one numbering; the C++
// side static_asserts every one. Formats that are not render targets here (Ward LogLuv32,
// RGB9E5, RGBE) have no number.
#ifndef PK_HDR_TARGET_H
#define PK_HDR_TARGET_H

#define PK_TARGET_SRGB8 0
#define PK_TARGET_RGBM 1
#define PK_TARGET_RGBM_GAMMA 2
#define PK_TARGET_LOGLUV 3
#define PK_TARGET_PS3LUV 5
#define PK_TARGET_7E3 6
#define PK_TARGET_R11G11B10F 7
#define PK_TARGET_RGBA16F 9

#endif
