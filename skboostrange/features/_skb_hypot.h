/* hypot for the feature kernels (the segment features, the place features' centroid
   distances): skb_hypot for one pair, skb_hypot_n for arrays. */
#ifndef SKB_HYPOT_H
#define SKB_HYPOT_H
/* hypot(x, y) as glibc >= 2.35 computes it, inlined. hypot was the costliest call
   of the segment feature kernel (about half of its time, four calls per point): the libm
   call pays for a function call, errno and a branch the predictor misses half the
   time. Here, for x and y whose squares neither overflow nor underflow, the same
   operations in the same order: h = sqrt(x^2 + y^2), then one correction of h
   by the rounding error of its square, (h^2 - x^2 - y^2) / (2h), written in one
   of two forms chosen by whether h <= 2y (C. F. Borges, "An improved algorithm
   for hypot(a, b)", arXiv:1904.09481). Both forms are computed and one kept by a
   bit mask, so no branch depends on the data. Other arguments (huge, tiny, zero,
   inf, NaN, or y negligible against x) go to libm's hypot. The tests check it
   against libm bit for bit. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <stddef.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__GNUC__)
#define SKB_INLINE static inline __attribute__((always_inline))
#else
#define SKB_INLINE static inline
#endif
/* c ? a : b, without a branch */
SKB_INLINE double skb_pick(int c, double a, double b) {
    uint64_t ua, ub, m = (uint64_t)0 - (uint64_t)(c != 0), r;
    double out;
    memcpy(&ua, &a, 8);
    memcpy(&ub, &b, 8);
    r = (ua & m) | (ub & ~m);
    memcpy(&out, &r, 8);
    return out;
}
SKB_INLINE double skb_hypot(double x, double y) {
    const double a = fabs(x), b = fabs(y);
    /* NaN fails every comparison: it goes to libm */
    if (!(a <= 0x1p+511 && b <= 0x1p+511 && a >= 0x1p-511 && b >= 0x1p-511))
        return hypot(x, y);
#if defined(__SSE2__)
    const double ax = _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_set_sd(b)));
    const double ay = _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(a), _mm_set_sd(b)));
#else
    const double ax = a < b ? b : a, ay = a < b ? a : b;
#endif
    if (!(ay > ax * 0x1p-54))
        return hypot(x, y);
    const double h = sqrt(ax * ax + ay * ay);
    const double d1 = h - ay, d2 = h - ax;
    const double e1 = ax * (2.0 * d1 - ax) + (d1 - 2.0 * (ax - ay)) * d1;
    const double e2 = 2.0 * d2 * (ax - 2.0 * ay) + ((4.0 * d2 - ay) * ay + d2 * d2);
    return h - skb_pick(h <= 2.0 * ay, e1, e2) / (2.0 * h);
}
/* out[k] = skb_hypot(dx[k], dy[k]) for k < n. With SSE2, two at a time: the same
   operations on the two lanes of a register give each lane the scalar result, and
   the square root and the division, the slow part, then serve two points. A pair
   with an argument outside the common range is done one by one. */
static inline void skb_hypot_n(const double* dx, const double* dy, double* out,
                               ptrdiff_t n) {
    ptrdiff_t k = 0;
#if defined(__SSE2__)
    const __m128d sign = _mm_set1_pd(-0.0), large = _mm_set1_pd(0x1p+511);
    const __m128d tiny = _mm_set1_pd(0x1p-511), eps = _mm_set1_pd(0x1p-54);
    const __m128d two = _mm_set1_pd(2.0), four = _mm_set1_pd(4.0);
    for (; k + 2 <= n; k += 2) {
        const __m128d a = _mm_andnot_pd(sign, _mm_loadu_pd(dx + k));
        const __m128d b = _mm_andnot_pd(sign, _mm_loadu_pd(dy + k));
        const __m128d ax = _mm_max_pd(a, b), ay = _mm_min_pd(a, b);
        const __m128d ok = _mm_and_pd(
            _mm_and_pd(_mm_and_pd(_mm_cmple_pd(a, large), _mm_cmple_pd(b, large)),
                       _mm_and_pd(_mm_cmpge_pd(a, tiny), _mm_cmpge_pd(b, tiny))),
            _mm_cmpgt_pd(ay, _mm_mul_pd(ax, eps)));
        if (_mm_movemask_pd(ok) != 3) {
            out[k] = skb_hypot(dx[k], dy[k]);
            out[k + 1] = skb_hypot(dx[k + 1], dy[k + 1]);
            continue;
        }
        const __m128d h = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(ax, ax), _mm_mul_pd(ay, ay)));
        const __m128d d1 = _mm_sub_pd(h, ay), d2 = _mm_sub_pd(h, ax);
        const __m128d e1 = _mm_add_pd(
            _mm_mul_pd(ax, _mm_sub_pd(_mm_mul_pd(two, d1), ax)),
            _mm_mul_pd(_mm_sub_pd(d1, _mm_mul_pd(two, _mm_sub_pd(ax, ay))), d1));
        const __m128d e2 = _mm_add_pd(
            _mm_mul_pd(_mm_mul_pd(two, d2), _mm_sub_pd(ax, _mm_mul_pd(two, ay))),
            _mm_add_pd(_mm_mul_pd(_mm_sub_pd(_mm_mul_pd(four, d2), ay), ay),
                       _mm_mul_pd(d2, d2)));
        const __m128d c = _mm_cmple_pd(h, _mm_mul_pd(two, ay));
        const __m128d e = _mm_or_pd(_mm_and_pd(c, e1), _mm_andnot_pd(c, e2));
        _mm_storeu_pd(out + k, _mm_sub_pd(h, _mm_div_pd(e, _mm_mul_pd(two, h))));
    }
#endif
    for (; k < n; k++)
        out[k] = skb_hypot(dx[k], dy[k]);
}
#endif
