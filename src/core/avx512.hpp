#pragma once
// Whether the AVX-512 paths of the hot loops are compiled: where the compiler
// targets a CPU with the foundation, byte-and-word and vector-length parts.
// Elsewhere their scalar counterparts run, with the same bits.
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#define SINTERDEM_LANES_AVX512 1
#include <immintrin.h>
#else
#define SINTERDEM_LANES_AVX512 0
#endif
