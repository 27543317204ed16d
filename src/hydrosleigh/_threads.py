"""The lock around numba's parallel kernels.

numba's default "workqueue" threading layer aborts the process when a parallel kernel is
entered from two Python threads at once (dask's threaded scheduler can do that); every call
of a ``parallel=True`` kernel holds :data:`ONE_AT_A_TIME`. The number of threads is numba's
(``numba.set_num_threads``, ``NUMBA_NUM_THREADS``).
"""

from __future__ import annotations

import threading

ONE_AT_A_TIME = threading.Lock()
"""Held by every call of a parallel numba kernel."""
