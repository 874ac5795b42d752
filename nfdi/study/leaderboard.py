"""Former location of :mod:`nfdi.bench.leaderboard` (deprecated: kept until nfdi 0.2.0).

``nfdi.study.leaderboard`` *is* :mod:`nfdi.bench.leaderboard` (the same module object, private
names included); importing it by this name warns with a DeprecationWarning.
"""

import sys
import warnings

from nfdi.bench import leaderboard as _new

warnings.warn("nfdi.study.leaderboard is deprecated (kept until nfdi 0.2.0): import "
              "nfdi.bench.leaderboard", DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _new
