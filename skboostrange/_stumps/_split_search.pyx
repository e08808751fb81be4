# Split search of the stump engine: the best threshold of every feature.
#
# Exact mode scans rows presorted once per fit (see _presort.pyx); histogram mode scans
# per-bin sums of the binned columns (see _binning.pyx). Both come in a halfline form
# (the heaviest region {x > thr} or {x <= thr} for one or more weight columns) and a
# SAMME form (the two-leaf stump that classifies the most weight correctly, each leaf
# predicting its heaviest class). Every search is one pass of running sums per feature.
# Features are independent, so the outer loop runs in OpenMP threads; each feature is
# handled by one thread from start to end, which makes the result independent of the
# number of threads.

from cython.parallel cimport parallel, prange
from libc.math cimport INFINITY, NAN, fabs, isfinite
from libc.stdint cimport int8_t, int32_t, uint8_t, uint16_t
from libc.stdlib cimport free, malloc

ctypedef Py_ssize_t intp


cdef inline double _midpoint(double a, double b) noexcept nogil:
    # A threshold strictly between a < b such that a <= thr < b holds in floating point.
    cdef double m = a + (b - a) * 0.5
    if m >= b:
        m = a
    return m


cdef struct _Best1:
    double gain
    intp pos
    uint8_t right


cdef inline _Best1 _no_best() noexcept nogil:
    cdef _Best1 b
    b.gain = -INFINITY
    b.pos = -1
    b.right = 0
    return b


cdef inline void _update(_Best1* b, double l, double tt, double tol, intp p) noexcept nogil:
    cdef double r = tt - l
    if r > b.gain + tol:
        b.gain = r
        b.pos = p
        b.right = 1
    if l > b.gain + tol:
        b.gain = l
        b.pos = p
        b.right = 0


cdef inline double _nan_mass(const int32_t* o, intp nv, intp n_act,
                             const double* v) noexcept nogil:
    cdef double nm = 0.0
    cdef intp p
    for p in range(nv, n_act):
        nm = nm + v[o[p]]
    return nm


def halfline_gains_1(const int32_t[:, ::1] order, const uint8_t[:, ::1] boundary,
                     const int32_t[::1] n_valid, const double[::1] v, double total,
                     int n_threads, double[::1] gain_right, double[::1] gain_left,
                     double[::1] nan_mass):
    """The best summed weight of {x > thr} and of {x <= thr} per feature, no positions.

    Without positions the inner loop is a running sum with a running min and max (the
    best right region is ``total - min``, the best left one ``max``), which the
    compiler keeps in registers without branches on the bests; ``locate_1`` finds the
    threshold afterwards, for the features that need one. -inf where a feature has no
    threshold. Four features with equal valid counts are scanned together.
    """
    cdef intp d = order.shape[0], n_act = order.shape[1]
    cdef intp n_groups = (d + 3) // 4
    cdef intp g, j, j0, p, nv, q
    cdef double l0, l1, l2, l3, mn0, mn1, mn2, mn3, mx0, mx1, mx2, mx3
    cdef double nm0, nm1, nm2, nm3
    cdef const int32_t* o0
    cdef const int32_t* o1
    cdef const int32_t* o2
    cdef const int32_t* o3
    cdef const uint8_t* d0
    cdef const uint8_t* d1
    cdef const uint8_t* d2
    cdef const uint8_t* d3
    cdef const double* pv = &v[0]
    for g in prange(n_groups, nogil=True, num_threads=n_threads, schedule="dynamic"):
        j0 = 4 * g
        if (j0 + 3 < d and n_valid[j0] == n_valid[j0 + 1] and
                n_valid[j0] == n_valid[j0 + 2] and n_valid[j0] == n_valid[j0 + 3]):
            nv = n_valid[j0]
            o0 = &order[j0, 0]
            o1 = &order[j0 + 1, 0]
            o2 = &order[j0 + 2, 0]
            o3 = &order[j0 + 3, 0]
            d0 = &boundary[j0, 0]
            d1 = &boundary[j0 + 1, 0]
            d2 = &boundary[j0 + 2, 0]
            d3 = &boundary[j0 + 3, 0]
            l0 = 0.0
            l1 = 0.0
            l2 = 0.0
            l3 = 0.0
            mn0 = INFINITY
            mn1 = INFINITY
            mn2 = INFINITY
            mn3 = INFINITY
            mx0 = -INFINITY
            mx1 = -INFINITY
            mx2 = -INFINITY
            mx3 = -INFINITY
            for p in range(nv - 1):
                l0 = l0 + pv[o0[p]]
                l1 = l1 + pv[o1[p]]
                l2 = l2 + pv[o2[p]]
                l3 = l3 + pv[o3[p]]
                if d0[p]:
                    mn0 = l0 if l0 < mn0 else mn0
                    mx0 = l0 if l0 > mx0 else mx0
                if d1[p]:
                    mn1 = l1 if l1 < mn1 else mn1
                    mx1 = l1 if l1 > mx1 else mx1
                if d2[p]:
                    mn2 = l2 if l2 < mn2 else mn2
                    mx2 = l2 if l2 > mx2 else mx2
                if d3[p]:
                    mn3 = l3 if l3 < mn3 else mn3
                    mx3 = l3 if l3 > mx3 else mx3
            nm0 = _nan_mass(o0, nv, n_act, pv)
            nm1 = _nan_mass(o1, nv, n_act, pv)
            nm2 = _nan_mass(o2, nv, n_act, pv)
            nm3 = _nan_mass(o3, nv, n_act, pv)
            _gains_out(j0, nm0, mn0, mx0, total, gain_right, gain_left, nan_mass)
            _gains_out(j0 + 1, nm1, mn1, mx1, total, gain_right, gain_left, nan_mass)
            _gains_out(j0 + 2, nm2, mn2, mx2, total, gain_right, gain_left, nan_mass)
            _gains_out(j0 + 3, nm3, mn3, mx3, total, gain_right, gain_left, nan_mass)
        else:
            for q in range(4):
                j = j0 + q
                if j >= d:
                    break
                nv = n_valid[j]
                o0 = &order[j, 0]
                d0 = &boundary[j, 0]
                l0 = 0.0
                mn0 = INFINITY
                mx0 = -INFINITY
                for p in range(nv - 1):
                    l0 = l0 + pv[o0[p]]
                    if d0[p]:
                        mn0 = l0 if l0 < mn0 else mn0
                        mx0 = l0 if l0 > mx0 else mx0
                nm0 = _nan_mass(o0, nv, n_act, pv)
                _gains_out(j, nm0, mn0, mx0, total, gain_right, gain_left, nan_mass)


cdef extern from *:
    """
    /* The running sums of the four-column halfline pass, in AVX2 where the compiler
       and the processor have it: the four weight columns of a row are one vector, and
       four features are scanned together (four independent chains of additions, each
       column summed in the same order as by a scalar pass, so the partial sums are the
       same bit for bit; their minima and maxima are exact). The scalar fallback is
       skb_gains_4_scalar. */
    #include <string.h>
    #include <math.h>
    #include <stdint.h>
    #include <stddef.h>
    #if defined(__GNUC__) && defined(__x86_64__)
    #include <immintrin.h>
    #define SKB_AHEAD 32
    static int skb_have_avx2(void) {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2");
    }
    #define SKB_PREFETCH(I)                                                      \\
        _mm_prefetch((const char*)(pv + 4 * (ptrdiff_t)o##I[p + SKB_AHEAD]), _MM_HINT_T0);
    #define SKB_STEP(I) {                                                        \\
        l##I = _mm256_add_pd(l##I, _mm256_loadu_pd(pv + 4 * (ptrdiff_t)o##I[p])); \\
        if (b##I[p]) {                                                           \\
            lo##I = _mm256_min_pd(l##I, lo##I);                                  \\
            hi##I = _mm256_max_pd(l##I, hi##I);                                  \\
        }                                                                        \\
    }
    #define SKB_START(I)                                                         \\
        const int32_t* o##I = o[I]; const uint8_t* b##I = bd[I];                 \\
        __m256d l##I = _mm256_setzero_pd(), lo##I = pinf, hi##I = ninf;
    #define SKB_STORE(I)                                                         \\
        _mm256_storeu_pd(lo + 4 * I, lo##I); _mm256_storeu_pd(hi + 4 * I, hi##I);
    /* features o[0..3] with nv valid rows each: lowest / highest partial sum at a
       boundary per column, into lo[4 q + k] / hi[4 q + k] */
    __attribute__((target("avx2")))
    static void skb_gains_4x4_avx2(const int32_t* const* o, const uint8_t* const* bd,
                                   ptrdiff_t nv, const double* pv, double* lo, double* hi) {
        const __m256d pinf = _mm256_set1_pd(INFINITY), ninf = _mm256_set1_pd(-INFINITY);
        SKB_START(0) SKB_START(1) SKB_START(2) SKB_START(3)
        ptrdiff_t p = 0;
        /* the rows are read in random order: ask for them a few steps ahead */
        for (; p < nv - 1 - SKB_AHEAD; p++) {
            SKB_PREFETCH(0) SKB_PREFETCH(1) SKB_PREFETCH(2) SKB_PREFETCH(3)
            SKB_STEP(0) SKB_STEP(1) SKB_STEP(2) SKB_STEP(3)
        }
        for (; p < nv - 1; p++) { SKB_STEP(0) SKB_STEP(1) SKB_STEP(2) SKB_STEP(3) }
        SKB_STORE(0) SKB_STORE(1) SKB_STORE(2) SKB_STORE(3)
    }
    __attribute__((target("avx2")))
    static void skb_gains_4x1_avx2(const int32_t* const* o, const uint8_t* const* bd,
                                   ptrdiff_t nv, const double* pv, double* lo, double* hi) {
        const __m256d pinf = _mm256_set1_pd(INFINITY), ninf = _mm256_set1_pd(-INFINITY);
        SKB_START(0)
        ptrdiff_t p = 0;
        for (; p < nv - 1 - SKB_AHEAD; p++) { SKB_PREFETCH(0) SKB_STEP(0) }
        for (; p < nv - 1; p++) { SKB_STEP(0) }
        SKB_STORE(0)
    }
    /* one group of the interleaved layout of halfline_gains_1_grouped: o4[4 p + q] is
       the row at sorted position p of the group's feature q and b4[4 p + q] is -1 where
       position p is a boundary, else 0; the four running sums are the lanes of one
       vector and the rows' weights are gathered. Each lane adds in the order of the
       scalar pass and min/max take the same operand as its ternaries, so the results
       are the same bit for bit. A step whose four positions are all boundaries (every
       step of a feature without ties) skips the masks; grouping features of similar tie
       counts keeps that branch predictable. */
    #define SKB_LOAD_I32(P) _mm_loadu_si128((const __m128i*)(P))
    #define SKB_LOAD_U16(P) _mm_cvtepu16_epi32(_mm_loadl_epi64((const __m128i*)(P)))
    /* the same pass for indices of 32 and of 16 bits (rows < 65,536: the order of a
       group then takes 8 bytes a step instead of 16, and the pass reads 40 % less) */
    #define SKB_DEFINE_GAINS_1X4(NAME, T, LOAD)                                  \
    __attribute__((target("avx2")))                                              \
    static void NAME(const T* o4, const int8_t* b4, ptrdiff_t nv,               \
                     const double* pv, double* lo, double* hi) {                 \
        const __m256d pinf = _mm256_set1_pd(INFINITY);                           \
        const __m256d ninf = _mm256_set1_pd(-INFINITY);                          \
        __m256d l = _mm256_setzero_pd(), mn = pinf, mx = ninf;                   \
        for (ptrdiff_t p = 0; p < nv - 1; p++) {                                 \
            const __m128i idx = LOAD(o4 + 4 * p);                                \
            l = _mm256_add_pd(l, _mm256_i32gather_pd(pv, idx, 8));               \
            int32_t bb;                                                          \
            memcpy(&bb, b4 + 4 * p, 4);                                          \
            if (bb == -1) {                                                      \
                mn = _mm256_min_pd(l, mn);                                       \
                mx = _mm256_max_pd(l, mx);                                       \
            } else {                                                             \
                const __m256d m = _mm256_castsi256_pd(                           \
                    _mm256_cvtepi8_epi64(_mm_cvtsi32_si128(bb)));                \
                mn = _mm256_min_pd(_mm256_blendv_pd(pinf, l, m), mn);            \
                mx = _mm256_max_pd(_mm256_blendv_pd(ninf, l, m), mx);            \
            }                                                                    \
        }                                                                        \
        _mm256_storeu_pd(lo, mn);                                                \
        _mm256_storeu_pd(hi, mx);                                                \
    }
    SKB_DEFINE_GAINS_1X4(skb_gains_1x4_avx2, int32_t, SKB_LOAD_I32)
    SKB_DEFINE_GAINS_1X4(skb_gains_1x4_u16_avx2, uint16_t, SKB_LOAD_U16)
    #else
    static int skb_have_avx2(void) { return 0; }
    static void skb_gains_1x4_avx2(const int32_t* o4, const int8_t* b4, ptrdiff_t nv,
                                   const double* pv, double* lo, double* hi) {}
    static void skb_gains_1x4_u16_avx2(const uint16_t* o4, const int8_t* b4,
                                       ptrdiff_t nv, const double* pv, double* lo,
                                       double* hi) {}
    static void skb_gains_4x4_avx2(const int32_t* const* o, const uint8_t* const* bd,
                                   ptrdiff_t nv, const double* pv, double* lo, double* hi) {}
    static void skb_gains_4x1_avx2(const int32_t* const* o, const uint8_t* const* bd,
                                   ptrdiff_t nv, const double* pv, double* lo, double* hi) {}
    #endif
    /* the same pass without vectors, one feature */
    static void skb_gains_4_scalar(const int32_t* o, const uint8_t* bd, ptrdiff_t nv,
                                   const double* pv, double* lo, double* hi) {
        double l[4] = {0.0, 0.0, 0.0, 0.0};
        double a[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
        double b[4] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY};
        for (ptrdiff_t p = 0; p < nv - 1; p++) {
            const double* row = pv + 4 * (ptrdiff_t)o[p];
            for (int k = 0; k < 4; k++) l[k] += row[k];
            if (bd[p]) {
                for (int k = 0; k < 4; k++) {
                    a[k] = l[k] < a[k] ? l[k] : a[k];
                    b[k] = l[k] > b[k] ? l[k] : b[k];
                }
            }
        }
        memcpy(lo, a, sizeof a);
        memcpy(hi, b, sizeof b);
    }
    """
    int skb_have_avx2() noexcept nogil
    void skb_gains_4x4_avx2(const int32_t** o, const uint8_t** bd, intp nv,
                            const double* pv, double* lo, double* hi) noexcept nogil
    void skb_gains_4x1_avx2(const int32_t** o, const uint8_t** bd, intp nv,
                            const double* pv, double* lo, double* hi) noexcept nogil
    void skb_gains_4_scalar(const int32_t* o, const uint8_t* bd, intp nv,
                            const double* pv, double* lo, double* hi) noexcept nogil
    void skb_gains_1x4_avx2(const int32_t* o4, const int8_t* b4, intp nv,
                            const double* pv, double* lo, double* hi) noexcept nogil
    void skb_gains_1x4_u16_avx2(const uint16_t* o4, const int8_t* b4, intp nv,
                                const double* pv, double* lo, double* hi) noexcept nogil


#: whether the four-column pass can run in AVX2 (decided once, at import)
HAVE_AVX2 = bool(skb_have_avx2())
cdef bint _avx2 = HAVE_AVX2


def _use_avx2(bint on):
    """Run the four-column pass in AVX2 (when available) or in scalar code; returns the
    previous choice. The results are the same either way."""
    global _avx2
    previous = _avx2
    _avx2 = on and HAVE_AVX2
    return previous


def avx2_active():
    """Whether the AVX2 passes run (HAVE_AVX2 unless turned off by ``_use_avx2``)."""
    return bool(_avx2)


cdef inline void _nan_mass_4(const int32_t* o, intp nv, intp n_act, const double* pv,
                             double* nm) noexcept nogil:
    cdef intp p
    cdef double l0 = 0.0, l1 = 0.0, l2 = 0.0, l3 = 0.0
    cdef const double* row
    for p in range(nv, n_act):
        row = pv + 4 * o[p]
        l0 = l0 + row[0]
        l1 = l1 + row[1]
        l2 = l2 + row[2]
        l3 = l3 + row[3]
    nm[0] = l0
    nm[1] = l1
    nm[2] = l2
    nm[3] = l3


cdef void _gains_4_group(const int32_t[:, ::1] order, const uint8_t[:, ::1] boundary,
                         const int32_t[::1] n_valid, const double* pv, intp j0,
                         double* low, double* high, double* nan_mass) noexcept nogil:
    # features j0 .. j0 + 3 (fewer at the end): rows j of low / high / nan_mass
    cdef intp d = order.shape[0], n_act = order.shape[1]
    cdef intp j, q, m = min(4, d - j0)
    cdef const int32_t* o[4]
    cdef const uint8_t* bd[4]
    for q in range(m):
        o[q] = &order[j0 + q, 0]
        bd[q] = &boundary[j0 + q, 0]
    if (_avx2 and m == 4 and n_valid[j0] == n_valid[j0 + 1]
            and n_valid[j0] == n_valid[j0 + 2] and n_valid[j0] == n_valid[j0 + 3]):
        skb_gains_4x4_avx2(o, bd, n_valid[j0], pv, low + 4 * j0, high + 4 * j0)
    else:
        for q in range(m):
            j = j0 + q
            if _avx2:
                skb_gains_4x1_avx2(&o[q], &bd[q], n_valid[j], pv, low + 4 * j,
                                   high + 4 * j)
            else:
                skb_gains_4_scalar(o[q], bd[q], n_valid[j], pv, low + 4 * j, high + 4 * j)
    for q in range(m):
        _nan_mass_4(o[q], n_valid[j0 + q], n_act, pv, nan_mass + 4 * (j0 + q))


cdef void _gains_4_pass(const int32_t[:, ::1] order, const uint8_t[:, ::1] boundary,
                        const int32_t[::1] n_valid, const double* pv, int n_threads,
                        double* low, double* high, double* nan_mass) noexcept nogil:
    cdef intp g, n_groups = (order.shape[0] + 3) // 4
    if n_threads <= 1:
        for g in range(n_groups):
            _gains_4_group(order, boundary, n_valid, pv, 4 * g, low, high, nan_mass)
    else:
        for g in prange(n_groups, num_threads=n_threads, schedule="dynamic"):
            _gains_4_group(order, boundary, n_valid, pv, 4 * g, low, high, nan_mass)


ctypedef fused order4_t:
    int32_t
    uint16_t


cdef void _gains_1_grouped_one(const order4_t[:, :, ::1] order4,
                               const int8_t[:, :, ::1] bd4,
                               const int32_t[:, ::1] group_features,
                               const int32_t[::1] group_nv, const int32_t[:, ::1] order,
                               const double* pv, double total, intp g,
                               double[::1] gain_right, double[::1] gain_left,
                               double[::1] nan_mass) noexcept nogil:
    cdef double lo[4]
    cdef double hi[4]
    cdef intp q, j, nv = group_nv[g], n_act = order.shape[1]
    if order4_t is uint16_t:
        skb_gains_1x4_u16_avx2(&order4[g, 0, 0], &bd4[g, 0, 0], nv, pv, lo, hi)
    else:
        skb_gains_1x4_avx2(&order4[g, 0, 0], &bd4[g, 0, 0], nv, pv, lo, hi)
    for q in range(4):
        j = group_features[g, q]
        _gains_out(j, _nan_mass(&order[j, 0], nv, n_act, pv), lo[q], hi[q], total,
                   gain_right, gain_left, nan_mass)


def halfline_gains_1_grouped(const order4_t[:, :, ::1] order4, const int8_t[:, :, ::1] bd4,
                             const int32_t[:, ::1] group_features,
                             const int32_t[::1] group_nv, const int32_t[:, ::1] order,
                             const double[::1] v, double total, int n_threads,
                             double[::1] gain_right, double[::1] gain_left,
                             double[::1] nan_mass):
    """halfline_gains_1 on the interleaved layout of ``interleave_presort``, in AVX2.

    Group ``g`` holds the features ``group_features[g]`` (all with ``group_nv[g]``
    valid rows; a feature may fill two lanes of a short group, which writes the same
    result twice). The gains, bit for bit those of halfline_gains_1, go to the
    features' own rows of the outputs. Needs ``HAVE_AVX2``.
    """
    cdef intp g, n_groups = order4.shape[0]
    cdef const double* pv = &v[0]
    if not HAVE_AVX2:
        raise RuntimeError("halfline_gains_1_grouped needs AVX2.")
    if n_groups == 0:
        return
    with nogil:
        if n_threads <= 1:
            for g in range(n_groups):
                _gains_1_grouped_one(order4, bd4, group_features, group_nv, order, pv,
                                     total, g, gain_right, gain_left, nan_mass)
        else:
            for g in prange(n_groups, num_threads=n_threads, schedule="dynamic"):
                _gains_1_grouped_one(order4, bd4, group_features, group_nv, order, pv,
                                     total, g, gain_right, gain_left, nan_mass)


def halfline_gains_4(const int32_t[:, ::1] order, const uint8_t[:, ::1] boundary,
                     const int32_t[::1] n_valid, const double[:, ::1] v4, int n_threads,
                     double[:, ::1] low, double[:, ::1] high, double[:, ::1] nan_mass):
    """halfline_gains_1 for four weight columns at once (``v4`` of shape (n, 4)).

    The four weights of a row share a cache line and their running sums are
    independent, so one pass costs far less than four; four features with the same
    valid count are scanned together (in AVX2 where available, see ``HAVE_AVX2``),
    each column summed in the order of a feature scanned alone, so the results are
    those of halfline_gains_1 bit for bit. Per feature and column: the lowest and
    highest partial sum at a threshold (+inf / -inf without threshold) and the NaN
    rows' summed weight.
    """
    with nogil:
        _gains_4_pass(order, boundary, n_valid, &v4[0, 0], n_threads, &low[0, 0],
                      &high[0, 0], &nan_mass[0, 0])


cdef inline void _gains_out(intp j, double nm, double mn, double mx, double total,
                            double[::1] gain_right, double[::1] gain_left,
                            double[::1] nan_mass) noexcept nogil:
    nan_mass[j] = nm
    if mx == -INFINITY:  # no boundary: no threshold
        gain_right[j] = -INFINITY
        gain_left[j] = -INFINITY
    else:
        gain_right[j] = total - nm - mn
        gain_left[j] = mx


cdef inline _Best1 _locate(const int32_t* o, const uint8_t* bd, intp nv, const double* pv,
                          double tt, double tol) noexcept nogil:
    # the best region of one feature by the tie rule of locate_1
    cdef _Best1 b = _no_best()
    cdef double l = 0.0
    cdef intp p
    for p in range(nv - 1):
        l = l + pv[o[p]]
        if bd[p]:
            _update(&b, l, tt, tol, p)
    return b


def locate_1(const double[:, ::1] xs, const int32_t[:, ::1] order,
             const uint8_t[:, ::1] boundary, const int32_t[::1] n_valid,
             const double[::1] v, double total, double tol, intp j):
    """The threshold of feature j's best region by the engine's tie rule: scanning the
    thresholds upwards, a region replaces the best so far only when it beats it by
    more than ``tol``, and {x > thr} is tried before {x <= thr} (so the lowest
    threshold wins ties, right before left).

    Returns (gain without the NaN mass, threshold, right); gain -inf when none.
    """
    cdef intp nv = n_valid[j], n_act = xs.shape[1]
    cdef const int32_t* o = &order[j, 0]
    cdef _Best1 b
    with nogil:
        b = _locate(o, &boundary[j, 0], nv, &v[0], total - _nan_mass(o, nv, n_act, &v[0]),
                    tol)
    if b.pos < 0:
        return -INFINITY, NAN, False
    return b.gain, _midpoint(xs[j, b.pos], xs[j, b.pos + 1]), bool(b.right)


cdef inline bint _heavier_right(const int32_t* o, intp nv, intp pos, const double* mass,
                                bint absolute) noexcept nogil:
    # the sorted valid rows p >= pos against p < pos: does the upper part weigh more?
    # (``absolute``: the weights are the absolute values of ``mass``)
    cdef double left = 0.0, right = 0.0
    cdef intp p
    for p in range(pos):
        left = left + (fabs(mass[o[p]]) if absolute else mass[o[p]])
    for p in range(pos, nv):
        right = right + (fabs(mass[o[p]]) if absolute else mass[o[p]])
    return right > left


def heavier_exact(const double[:, ::1] xs, const int32_t[:, ::1] order,
                  const int32_t[::1] n_valid, const intp[::1] features,
                  const double[::1] thresholds, const double[::1] mass, uint8_t[::1] out):
    """Per (feature, threshold): does {x > thr} weigh more than {x <= thr} (NaN rows
    left out)? The masses are summed in sorted order, as the fused round sums them."""
    cdef intp t, j, nv, lo, hi, mid
    cdef double thr
    with nogil:
        for t in range(features.shape[0]):
            j = features[t]
            thr = thresholds[t]
            nv = n_valid[j]
            lo = 0  # first sorted position with x > thr (binary search)
            hi = nv
            while lo < hi:
                mid = (lo + hi) // 2
                if xs[j, mid] <= thr:
                    lo = mid + 1
                else:
                    hi = mid
            out[t] = _heavier_right(&order[j, 0], nv, lo, &mass[0], False)


cdef inline double _np_max(double a, double b) noexcept nogil:
    # numpy.maximum for numbers that are not NaN
    return a if a >= b else b


cdef void _winner(const double[:, ::1] xs, const int32_t[:, ::1] order,
                  const uint8_t[:, ::1] boundary, const int32_t[::1] n_valid,
                  const double* v, const double* gain, double total, double tol,
                  double pick_tol, intp* best, double* thr, uint8_t* right,
                  uint8_t* heavier, uint8_t* nan_right, const double* nan_mass,
                  uint8_t* sides) noexcept nogil:
    # one column of a fused round: the feature best_index picks, its region, the side
    # of NaN as best_region_stump chooses it, and the side of every row
    cdef intp d = xs.shape[0], n_act = xs.shape[1], j, p, nv, pos
    cdef double top = -INFINITY
    cdef bint found = False
    cdef _Best1 b
    cdef const int32_t* o
    for j in range(d):
        if isfinite(gain[j]) and (not found or gain[j] > top):
            top = gain[j]
            found = True
    best[0] = -1
    if not found:
        return
    for j in range(d):
        if gain[j] >= top - pick_tol:
            break
    best[0] = j
    o = &order[j, 0]
    nv = n_valid[j]
    b = _locate(o, &boundary[j, 0], nv, v, total - _nan_mass(o, nv, n_act, v), tol)
    pos = b.pos
    thr[0] = _midpoint(xs[j, pos], xs[j, pos + 1])
    right[0] = b.right
    heavier[0] = _heavier_right(o, nv, pos + 1, v, True)
    if nan_mass[j] != 0.0:
        nan_right[0] = (nan_mass[j] > 0.0) == b.right
    else:
        nan_right[0] = heavier[0]
    for p in range(nv):
        sides[o[p]] = p > pos
    for p in range(nv, n_act):
        sides[o[p]] = nan_right[0]


def halfline_columns_exact(const double[:, ::1] xs, const int32_t[:, ::1] order,
                           const uint8_t[:, ::1] boundary, const int32_t[::1] n_valid,
                           const double[:, ::1] V, const double[::1] totals,
                           const double[::1] tols, const double[::1] pick_tols,
                           int n_threads, double[:, ::1] gain, double[:, ::1] nan_mass,
                           intp[::1] best, double[::1] thr, uint8_t[::1] right,
                           uint8_t[::1] heavier, uint8_t[::1] nan_right,
                           uint8_t[:, ::1] sides):
    """m halfline queries (the rows of ``V``, shape (m, n)) and their winners, fused.

    Every four columns share one pass (``halfline_gains_4``); the gains per column and
    feature (``gain``, ``nan_mass``: shape (m, d)) are those of ``StumpSearch.halfline``
    bit for bit. With ``pick_tols`` (one per column; empty: gains only), each column's
    winner follows: ``best`` (``best_index`` of the gains within ``pick_tols``, -1 if
    none), its threshold and side (``locate_1`` with ``tols``), ``heavier`` (does
    {x > thr} hold more of ``|v|``, as ``heavier_exact``), the NaN side as
    ``best_region_stump`` chooses it and the side of every row (``sides``, zeros
    initially: rows without weight stay 0).
    """
    cdef intp m = V.shape[0], n = V.shape[1], d = order.shape[0]
    cdef intp k0, k, c, i, j, width
    cdef double h, mk, tk
    cdef double* v4
    cdef double* lo
    cdef double* hi
    cdef double* nm
    cdef bint locate = pick_tols.shape[0] > 0
    with nogil:
        v4 = <double*> malloc((4 * n + 12 * d) * sizeof(double))
        lo = v4 + 4 * n
        hi = lo + 4 * d
        nm = hi + 4 * d
        for k0 in range(0, m, 4):
            width = min(4, m - k0)
            for i in range(n):
                for c in range(4):
                    v4[4 * i + c] = V[k0 + c, i] if c < width else 0.0
            _gains_4_pass(order, boundary, n_valid, v4, n_threads, lo, hi, nm)
            for c in range(width):
                k = k0 + c
                tk = totals[k]
                for j in range(d):
                    h = hi[4 * j + c]
                    mk = nm[4 * j + c]
                    nan_mass[k, j] = mk
                    if h == -INFINITY:  # no threshold
                        gain[k, j] = -INFINITY
                    else:
                        gain[k, j] = _np_max(tk - mk - lo[4 * j + c], h) + _np_max(mk, 0.0)
        free(v4)
        if locate:
            for k in range(m):
                _winner(xs, order, boundary, n_valid, &V[k, 0], &gain[k, 0], totals[k],
                        tols[k], pick_tols[k], &best[k], &thr[k], &right[k], &heavier[k],
                        &nan_right[k], &nan_mass[k, 0], &sides[k, 0])


def halfline_hist_1(const uint8_t[:, ::1] binned, const int32_t[::1] rows, bint all_rows,
                    const double[:, ::1] edges, const uint8_t[:, ::1] nonempty,
                    const int32_t[::1] last_bin, const double[::1] v, double tol,
                    int n_threads, double[::1] gain, double[::1] thr, uint8_t[::1] right,
                    double[::1] nan_mass, double[:, ::1] hist, bint rebuild,
                    double scale, const int32_t[::1] changed, const double[::1] delta):
    """halfline_hist for a single weight column, keeping the per-bin sums in ``hist``.

    ``rebuild``: ``hist[j]`` becomes the per-bin sums of ``v`` over the rows (all of
    them, or ``rows``). Otherwise ``hist`` holds the sums of an earlier query ``u``
    and this one is ``v = scale * u`` except on the rows ``changed``, where it is
    ``scale * u + delta``: the sums are scaled and only those rows are added. A
    boosting round reweights its misclassified rows by one factor and the others by
    another, so after the first round only the smaller of the two groups is read
    (``_binning.scaled_rows`` takes the factor of the larger one; the binned rows are
    the cost of a round).

    Two interleaved histograms (even and odd rows) halve the stalls of consecutive rows
    falling into the same bin.
    """
    cdef intp d = binned.shape[0], n = binned.shape[1], n_act = rows.shape[0]
    cdef intp n_ch = changed.shape[0]
    cdef intp j, q, b, last
    cdef const uint8_t* col
    cdef double* H
    cdef double* H2
    cdef double l, tt
    cdef _Best1 bst
    with nogil, parallel(num_threads=n_threads):
        H2 = <double*> malloc(256 * sizeof(double))
        for j in prange(d, schedule="dynamic"):
            col = &binned[j, 0]
            H = &hist[j, 0]
            for q in range(256):
                H2[q] = 0.0
            if rebuild:
                for q in range(256):
                    H[q] = 0.0
                if all_rows:
                    for q in range(0, n - 1, 2):
                        H[col[q]] += v[q]
                        H2[col[q + 1]] += v[q + 1]
                    if n % 2:
                        H[col[n - 1]] += v[n - 1]
                else:
                    for q in range(n_act):
                        H[col[rows[q]]] += v[rows[q]]
            else:
                for q in range(256):
                    H[q] = H[q] * scale
                for q in range(0, n_ch - 1, 2):
                    H[col[changed[q]]] += delta[q]
                    H2[col[changed[q + 1]]] += delta[q + 1]
                if n_ch % 2:
                    H[col[changed[n_ch - 1]]] += delta[n_ch - 1]
            for b in range(256):
                H[b] += H2[b]
            last = last_bin[j]
            tt = 0.0
            for b in range(last + 1):
                tt = tt + H[b]
            bst = _no_best()
            l = 0.0
            for b in range(last):
                l = l + H[b]
                if nonempty[j, b]:
                    _update(&bst, l, tt, tol, b)
            nan_mass[j] = H[255]
            if bst.pos < 0:
                gain[j] = -INFINITY
                thr[j] = NAN
                right[j] = 0
            else:
                gain[j] = bst.gain + (H[255] if H[255] > 0 else 0.0)
                thr[j] = edges[j, bst.pos]
                right[j] = bst.right
        free(H2)


cdef inline void _histogram(const uint8_t[:, ::1] binned, const int32_t[::1] rows,
                            intp j, const double[:, ::1] v, double* H) noexcept nogil:
    # per-bin sums of the K weight columns of feature j's rows: H[b * K + k]
    cdef intp K = v.shape[1], q, k, b
    cdef int32_t i
    for q in range(256 * K):
        H[q] = 0.0
    for q in range(rows.shape[0]):
        i = rows[q]
        b = binned[j, i]
        for k in range(K):
            H[b * K + k] += v[i, k]


cdef inline intp _hist_start(const uint8_t[:, ::1] binned, const int32_t[::1] rows,
                             const int32_t[::1] last_bin, intp j,
                             const double[:, ::1] v, double* H) noexcept nogil:
    # Feature j's workspace: the per-bin sums H[b * K + k] (256 K values), then the
    # running sums L = H + 256 K (set to 0) and the totals of the value bins
    # T = L + K. Returns the last value bin.
    cdef intp K = v.shape[1], last = last_bin[j], k, b
    cdef double tk
    _histogram(binned, rows, j, v, H)
    for k in range(K):
        tk = 0.0
        for b in range(last + 1):
            tk = tk + H[b * K + k]
        H[256 * K + k] = 0.0
        H[257 * K + k] = tk
    return last


def halfline_hist(const uint8_t[:, ::1] binned, const int32_t[::1] rows,
                  const double[:, ::1] edges, const uint8_t[:, ::1] nonempty,
                  const int32_t[::1] last_bin, const double[:, ::1] v,
                  const double[::1] tol, int n_threads,
                  double[:, ::1] gain, double[:, ::1] thr, uint8_t[:, ::1] right,
                  double[:, ::1] nan_mass):
    """Histogram version of halfline_exact: thresholds are bin edges; bin 255 is NaN."""
    cdef intp d = binned.shape[0], K = v.shape[1]
    cdef intp j, b, k, last
    cdef double nm
    cdef double* H
    cdef double* L
    cdef double* T
    cdef _Best1* best
    with nogil, parallel(num_threads=n_threads):
        H = <double*> malloc((256 + 2) * K * sizeof(double))
        L = H + 256 * K
        T = L + K
        best = <_Best1*> malloc(K * sizeof(_Best1))
        for j in prange(d, schedule="dynamic"):
            last = _hist_start(binned, rows, last_bin, j, v, H)
            for k in range(K):
                best[k] = _no_best()
            for b in range(last):
                for k in range(K):
                    L[k] += H[b * K + k]
                if nonempty[j, b]:
                    for k in range(K):
                        _update(&best[k], L[k], T[k], tol[k], b)
            for k in range(K):
                nm = H[255 * K + k]
                nan_mass[j, k] = nm
                if best[k].pos < 0:
                    gain[j, k] = -INFINITY
                    thr[j, k] = NAN
                    right[j, k] = 0
                else:
                    gain[j, k] = best[k].gain + (nm if nm > 0 else 0.0)
                    thr[j, k] = edges[j, best[k].pos]
                    right[j, k] = best[k].right
        free(H)
        free(best)


cdef inline void _samme_update(_Best1* best, intp K, const double* L, const double* T,
                               const double* N, double tol, intp pos) noexcept nogil:
    # The correctly classified weight of the best two-leaf stump at this threshold, each
    # leaf predicting its heaviest class, with the NaN rows sent left and then right:
    # each replaces the best so far when better by more than tol (``right`` holds the
    # side of NaN).
    cdef intp k
    cdef double l, r, ml = -INFINITY, mr = -INFINITY, mln = -INFINITY, mrn = -INFINITY
    for k in range(K):
        l = L[k]
        r = T[k] - l
        if l > ml:
            ml = l
        if r > mr:
            mr = r
        if l + N[k] > mln:
            mln = l + N[k]
        if r + N[k] > mrn:
            mrn = r + N[k]
    if mln + mr > best.gain + tol:
        best.gain = mln + mr
        best.pos = pos
        best.right = 0
    if ml + mrn > best.gain + tol:
        best.gain = ml + mrn
        best.pos = pos
        best.right = 1


cdef inline void _samme_out(_Best1 best, double threshold, double* gain, double* thr,
                            uint8_t* nan_right) noexcept nogil:
    if best.pos < 0:
        gain[0] = -INFINITY
        thr[0] = NAN
        nan_right[0] = 0
    else:
        gain[0] = best.gain
        thr[0] = threshold
        nan_right[0] = best.right


def samme_exact(const double[:, ::1] xs, const int32_t[:, ::1] order,
                const int32_t[::1] n_valid, const double[:, ::1] v,
                const double[::1] total, double tol, int n_threads,
                double[::1] gain, double[::1] thr, uint8_t[::1] nan_right):
    """Best two-leaf stump per feature for class weights v (n, K) >= 0."""
    cdef intp d = xs.shape[0], n_act = xs.shape[1], K = v.shape[1]
    cdef intp j, p, k, nv
    cdef int32_t i
    cdef _Best1 best
    cdef double* L
    cdef double* T
    cdef double* N
    with nogil, parallel(num_threads=n_threads):
        L = <double*> malloc(3 * K * sizeof(double))
        T = L + K
        N = L + 2 * K
        for j in prange(d, schedule="dynamic"):
            nv = n_valid[j]
            for k in range(K):
                L[k] = 0.0
                N[k] = 0.0
            for p in range(nv, n_act):
                i = order[j, p]
                for k in range(K):
                    N[k] += v[i, k]
            for k in range(K):
                T[k] = total[k] - N[k]
            best = _no_best()
            for p in range(nv - 1):
                i = order[j, p]
                for k in range(K):
                    L[k] += v[i, k]
                if xs[j, p] != xs[j, p + 1]:
                    _samme_update(&best, K, L, T, N, tol, p)
            _samme_out(best, _midpoint(xs[j, best.pos], xs[j, best.pos + 1])
                       if best.pos >= 0 else NAN, &gain[j], &thr[j], &nan_right[j])
        free(L)


def samme_hist(const uint8_t[:, ::1] binned, const int32_t[::1] rows,
               const double[:, ::1] edges, const uint8_t[:, ::1] nonempty,
               const int32_t[::1] last_bin, const double[:, ::1] v,
               double tol, int n_threads,
               double[::1] gain, double[::1] thr, uint8_t[::1] nan_right):
    """Histogram version of samme_exact."""
    cdef intp d = binned.shape[0], K = v.shape[1]
    cdef intp j, b, k, last
    cdef _Best1 best
    cdef double* H
    cdef double* L
    cdef double* T
    cdef double* N
    with nogil, parallel(num_threads=n_threads):
        H = <double*> malloc((256 + 3) * K * sizeof(double))
        L = H + 256 * K
        T = L + K
        N = L + 2 * K
        for j in prange(d, schedule="dynamic"):
            last = _hist_start(binned, rows, last_bin, j, v, H)
            for k in range(K):
                N[k] = H[255 * K + k]
            best = _no_best()
            for b in range(last):
                for k in range(K):
                    L[k] += H[b * K + k]
                if nonempty[j, b]:
                    _samme_update(&best, K, L, T, N, tol, b)
            _samme_out(best, edges[j, best.pos] if best.pos >= 0 else NAN, &gain[j],
                       &thr[j], &nan_right[j])
        free(H)
