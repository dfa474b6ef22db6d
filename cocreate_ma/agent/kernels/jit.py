"""The one way the kernels are compiled: numba without fastmath, cached on disk.

Without fastmath numba emits no fused multiply-add and never reorders a sum,
so a kernel computes the same IEEE 754 operations in the same order on every
CPU. ``cache=True`` keeps the compiled code beside the module, so a new
process loads it instead of compiling again.
"""

from __future__ import annotations

import numba

__all__ = ["inline", "jit"]

jit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
#: For the scalar helpers, inlined into the loops that call them.
inline = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy", inline="always")
