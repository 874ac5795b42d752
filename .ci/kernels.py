"""Print one line: numpy's version, the SIMD groups its loops dispatch to, the BLAS loaded.

CI prints it before and after changing the kernels (``NPY_DISABLE_CPU_FEATURES``, another
numpy/scipy release), so that a pass that changed nothing shows it in the log.
"""

import numpy
import scipy.linalg  # noqa: F401 (loads scipy's own OpenBLAS, listed below)
from threadpoolctl import threadpool_info

try:
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
except ImportError:  # numpy < 2
    from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__

on = [group for group in __cpu_dispatch__ if __cpu_features__.get(group)]
blas = sorted({f"{lib['internal_api']} {lib['version']} ({lib['filepath'].rsplit('/', 1)[-1]})"
               for lib in threadpool_info() if lib["user_api"] == "blas"})
print(f"kernels: numpy {numpy.__version__}, SIMD dispatch {' '.join(on) or 'none (baseline)'}; "
      f"BLAS {'; '.join(blas)}")
