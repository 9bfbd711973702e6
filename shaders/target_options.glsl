// The render-target encoding a program writes or reads (PK_TARGET_*, hdr_target.h); the passes
// replace this file per program (render/src/target_programs.cpp), so pk_encode_target and
// pk_decode_target fold to the one encoding. The embedded default: RGBA16F.
#define PK_TARGET_FORMAT PK_TARGET_RGBA16F
