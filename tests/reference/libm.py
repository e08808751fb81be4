"""The kernels' inlined ``hypot`` against libm's (which ``np.hypot`` calls)."""

import platform

import numpy as np


def glibc_at_least(major, minor):
    """Whether the C library is glibc of version ``major.minor`` or later."""
    lib, version = platform.libc_ver()
    if lib != "glibc" or not version:
        return False
    return tuple(int(v) for v in version.split(".")[:2]) >= (major, minor)


def assert_matches_libm_hypot(got, ref):
    """``got`` (the kernels' hypot) equals ``ref`` (``np.hypot``) to the bit on glibc
    2.35 and later, whose operations the kernels repeat; elsewhere libm rounds its own
    way, within an ulp. NaN where ``ref`` is NaN, in both cases."""
    got, ref = np.asarray(got, dtype=np.float64), np.asarray(ref, dtype=np.float64)
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    if glibc_at_least(2, 35):
        np.testing.assert_array_equal(got.view(np.int64), ref.view(np.int64))
    else:
        ok = ~np.isnan(ref)
        np.testing.assert_array_max_ulp(got[ok], ref[ok], maxulp=1)
