"""Former location of :mod:`nfdi.bench.report` (deprecated: kept until nfdi 0.2.0).

``nfdi.study.bench_report`` *is* :mod:`nfdi.bench.report` (the same module object, private
names included); importing it by this name warns with a DeprecationWarning.
"""

import sys
import warnings

from nfdi.bench import report as _new

warnings.warn("nfdi.study.bench_report is deprecated (kept until nfdi 0.2.0): import "
              "nfdi.bench.report", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _new
