#pragma once
/// @file SEMAP_SIMD_CLONES: compile a hot loop for AVX2 and for the baseline
/// x86-64, and let the loader pick the one the CPU runs (GCC's
/// `target_clones`, resolved once through an ifunc). Elsewhere (Clang, other
/// architectures, non-ELF) it is empty and the loop is compiled once.
///
/// Both clones give the same numbers to the bit, provided the loop writes its
/// arithmetic out element-wise (GCC vector extensions or scalar code, no
/// reassociation): AVX2 does not include fused multiply-add, and semap builds
/// with `-ffp-contract=off`, so a * b + c rounds twice in either clone. Write
/// the loop over `double __attribute__((vector_size(32)))` packets: one AVX2
/// register, two SSE2 ones in the baseline. Keep such packets inside the
/// function (pass pointers, not packets, across calls): a 32-byte vector
/// passed by value changes the baseline ABI and GCC warns (-Wpsabi).
///
///     SEMAP_SIMD_CLONES
///     void axpy(double a, const double* x, double* y, size_t n);

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__ELF__)
#define SEMAP_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SEMAP_SIMD_CLONES
#endif
