// JNDMESH_AVX2_CLONE: a function (a loop over lights that vectorizes) also gets an AVX2 version, picked at
// load time where the CPU has it (GNU ifunc, glibc on Linux x86-64): the same IEEE operations in the same
// order and no FMA, so the same values as the portable loop, on twice the lanes. Left out under
// AddressSanitizer (ifunc resolvers run before it).
#pragma once

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define JNDMESH_NO_CLONES 1
#endif
#endif
#if defined(__x86_64__) && defined(__linux__) && defined(__GLIBC__) && defined(__GNUC__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(JNDMESH_NO_CLONES)
#define JNDMESH_AVX2_CLONE __attribute__((target_clones("avx2", "default")))
#else
#define JNDMESH_AVX2_CLONE
#endif
