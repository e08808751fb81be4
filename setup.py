"""Build the compiled kernels: every ``.pyx`` file below ``skboostrange``.

OpenMP is used when the compiler accepts ``-fopenmp`` (set ``SKBOOSTRANGE_NO_OPENMP=1``
to build without it; the kernels are then single-threaded but give the same results).
"""

import os
from pathlib import Path

import numpy as np
from Cython.Build import cythonize
from setuptools import Extension, setup

HERE = Path(__file__).parent
use_openmp = os.environ.get("SKBOOSTRANGE_NO_OPENMP", "0") in ("", "0")
omp = ["-fopenmp"] if use_openmp else []

extensions = []
for pyx in sorted((HERE / "skboostrange").rglob("*.pyx")):
    rel = pyx.relative_to(HERE)
    name = ".".join(rel.with_suffix("").parts)
    extensions.append(
        Extension(
            name,
            [str(rel)],
            include_dirs=[np.get_include()],
            # no fused multiply-adds: a kernel's sums and products round as written,
            # whatever -march the build is given, so features match the shipped models'
            extra_compile_args=["-O3", "-ffp-contract=off"] + omp,
            extra_link_args=omp,
            define_macros=[("NPY_NO_DEPRECATED_API", "NPY_1_9_API_VERSION")],
        )
    )

setup(
    ext_modules=cythonize(
        extensions,
        compiler_directives={
            "language_level": 3,
            "boundscheck": False,
            "wraparound": False,
            "cdivision": True,
            "initializedcheck": False,
        },
    )
)
