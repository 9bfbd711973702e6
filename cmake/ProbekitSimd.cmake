# probekit_simd_sources(<target> <sources...>)
# Adds AVX2/FMA/F16C kernel files (*_avx2.cpp) to <target>, compiled with those instruction sets
# only, and defines PROBEKIT_HAVE_AVX2_KERNELS for the target's portable code, which picks the
# kernels at run time from cpu_features(). Nothing is added when PROBEKIT_SIMD is off, when the
# target is not x86-64, or when the compiler has no known flag for AVX2; the portable paths
# then serve every call.
# The flags: GCC and Clang name each instruction set; MSVC (and clang-cl, which takes MSVC's
# options) has /arch:AVX2, which covers AVX2, FMA and F16C. The check compiles one intrinsic of
# each set with the flags, so a compiler that takes the flags but lacks the intrinsics is caught.
include(CheckCXXSourceCompiles)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT CMAKE_CXX_SIMULATE_ID STREQUAL "MSVC")
  set(PROBEKIT_AVX2_FLAGS -mavx2 -mfma -mf16c)
elseif(MSVC)
  set(PROBEKIT_AVX2_FLAGS /arch:AVX2)
else()
  set(PROBEKIT_AVX2_FLAGS "")
endif()
if(PROBEKIT_AVX2_FLAGS)
  string(REPLACE ";" " " _probekit_avx2_flag_string "${PROBEKIT_AVX2_FLAGS}")
  set(CMAKE_REQUIRED_FLAGS "${_probekit_avx2_flag_string}")
  check_cxx_source_compiles([[
#include <immintrin.h>
int main() {
  const __m256 a = _mm256_fmadd_ps(_mm256_set1_ps(1.0f), _mm256_set1_ps(2.0f), _mm256_set1_ps(3.0f));
  const __m256i b = _mm256_add_epi32(_mm256_castps_si256(a), _mm256_set1_epi32(1));
  const __m128i h = _mm256_cvtps_ph(_mm256_castsi256_ps(b), 0);
  return _mm_cvtsi128_si32(h) == 0;
}]] PROBEKIT_COMPILER_HAS_AVX2_INTRINSICS)
  unset(CMAKE_REQUIRED_FLAGS)
endif()
set(PROBEKIT_USE_AVX2 OFF)
if(PROBEKIT_SIMD AND PROBEKIT_COMPILER_HAS_AVX2_INTRINSICS AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(PROBEKIT_USE_AVX2 ON)
endif()

function(probekit_simd_sources target)
  if(NOT PROBEKIT_USE_AVX2)
    return()
  endif()
  target_sources(${target} PRIVATE ${ARGN})
  set_source_files_properties(${ARGN} TARGET_DIRECTORY ${target} PROPERTIES COMPILE_OPTIONS "${PROBEKIT_AVX2_FLAGS}")
  target_compile_definitions(${target} PRIVATE PROBEKIT_HAVE_AVX2_KERNELS=1)
endfunction()

# probekit_strict_fp(<sources...>)
# Sources whose batched paths promise the scalar reference's bits: the compiler may not fuse a
# multiply and an add into one FMA (GCC does that to intrinsics and, where the target has FMA,
# to scalar code; -ffp-contract=fast is its C++ default). MSVC contracts only under /fp:fast.
function(probekit_strict_fp)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS -ffp-contract=off)
  endif()
endfunction()
