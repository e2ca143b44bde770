// Helpers shared by the gather and pyramid kernels, inlined into each at embed time.
// Expects the build options to define:
//   SRC_T   element type read (uchar, ushort, float)
//   CN      channels (1, 3, 4)
//   BORDER  one of EWA_BORDER_*
// Each helper has a C++ twin of the same name in src/reference.cpp.
#include "ewa_shared.h"

// i mod p in [0, p) for p > 0 and |i| < 2^26, by a float quotient (an integer division costs
// tens of cycles on CPUs): the quotient is off by at most one, which the two corrections fix.
inline int ewa_mod(int i, int p) {
    int k = i - p * (int)floor((float)i / (float)p);
    k += k < 0 ? p : 0;
    k -= k >= p ? p : 0;
    return k;
}

// Maps texel index i into [0, n) according to the border mode, or -1 when the texel
// lies outside the image and the mode does not fetch it (CONSTANT, TRANSPARENT).
inline int ewa_border_index(int i, int n) {
#if BORDER == EWA_BORDER_REPLICATE
    return clamp(i, 0, n - 1);
#elif BORDER == EWA_BORDER_REFLECT
    int period = 2 * n;
    int k = ewa_mod(i, period);
    return k < n ? k : period - 1 - k;
#elif BORDER == EWA_BORDER_REFLECT_101
    if (n == 1) return 0;
    int period = 2 * n - 2;
    int k = ewa_mod(i, period);
    return k < n ? k : period - k;
#elif BORDER == EWA_BORDER_WRAP
    return ewa_mod(i, n);
#else
    return (i >= 0 && i < n) ? i : -1;
#endif
}

// Loads the CN channels of the pixel whose first element is base[idx].
inline float4 ewa_load(__global const SRC_T* base, int idx) {
#if CN == 1
    return (float4)(convert_float(base[idx]), 0.f, 0.f, 0.f);
#elif CN == 3
    return (float4)(convert_float3(vload3(0, base + idx)), 0.f);
#else
    return convert_float4(vload4(0, base + idx));
#endif
}
