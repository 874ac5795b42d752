"""Former location of :mod:`nfdi.bench.tuning` (deprecated: kept until nfdi 0.2.0).

``nfdi.study.tuning`` *is* :mod:`nfdi.bench.tuning` (the same module object, private
names included); importing it by this name warns with a DeprecationWarning.
"""

import sys
import warnings

from nfdi.bench import tuning as _new

warnings.warn("nfdi.study.tuning is deprecated (kept until nfdi 0.2.0): import "
              "nfdi.bench.tuning", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _new
