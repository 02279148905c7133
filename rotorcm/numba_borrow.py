"""Borrowed views of arrays inside numba kernels: no reference counting in hot loops.

Every array bound to a new name in a jitted function (an ``inline="always"`` call, a call
into another jitted function) costs a pair of *atomic* NRT reference-count updates
(``NRT_incref`` / ``NRT_decref``). In the simulator's Dormand–Prince step loop these were
about 30 % of the samples of ``perf record`` (issue 3). A borrowed view has no meminfo, so
those calls return at once; the data, shape and strides are the owner's.

Contract: a borrowed view is valid only while its owner is alive. Borrow the *arguments* of
the function that does the work (the caller holds them until the call returns) and never a
local array whose last use comes before the view's. Only C-contiguous arrays can be borrowed
(checked when the kernel is compiled).

Example
-------
>>> import numpy as np
>>> from numba import njit
>>> @njit
... def total(a):                # ``a`` is owned by the caller for the whole call
...     a = borrow(a)
...     s = 0.0
...     for i in range(a.shape[0]):
...         s += a[i]
...     return s
>>> total(np.arange(4.0))
6.0
"""

from __future__ import annotations

import numpy as np
from numba import carray, types
from numba.core.errors import TypingError
from numba.extending import intrinsic, overload

__all__ = ["borrow"]


def borrow(a: np.ndarray) -> np.ndarray:
    """Borrowed view of a C-contiguous array (pure Python: the array itself)."""
    return a


@intrinsic
def _data_pointer(typingctx, address, like):
    """``address`` (integer) as a pointer to ``like``'s dtype; no ownership is taken."""
    sig = types.CPointer(like.dtype)(address, like)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(signature.return_type))

    return sig, codegen


@overload(borrow, jit_options={"cache": True})  # type: ignore[typeddict-unknown-key]
def _borrow_impl(a):
    if not isinstance(a, types.Array) or a.layout != "C":
        raise TypingError(f"borrow() needs a C-contiguous array, got {a}")

    def impl(a):
        return carray(_data_pointer(a.ctypes.data, a), a.shape)

    return impl
