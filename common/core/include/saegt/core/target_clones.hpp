#pragma once
/// @file
/// SAEGT_TARGET_CLONES marks a hot function to be compiled twice, for x86-64-v3 (AVX2, POPCNT,
/// BMI2) and for the baseline x86-64, the dynamic loader choosing one at start-up (GCC's
/// ifunc-based target_clones). The project is built with -ffp-contract=off, so both clones compute
/// the same bits. With other compilers or on other targets it expands to nothing: one baseline
/// build.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__ELF__)
#define SAEGT_TARGET_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SAEGT_TARGET_CLONES
#endif
