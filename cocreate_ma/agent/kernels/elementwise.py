"""exp, log and what is built on them, with the same bits on every x86-64 CPU.

numpy's ``exp`` and ``log`` take an AVX-512 path where the CPU has one, and
the C library's (behind ``math.*`` and numpy's other paths) has a variant for
CPUs with fused multiply-add; the two disagree in last bits. :func:`exp` and
:func:`log` are fdlibm's algorithms written out with ``+ - * /`` only, each
rounded as IEEE 754 requires, and are within one unit in the last place of
the exact value. The common range runs in one branch-free loop that numba
vectorises (lanes are independent, so the vector width does not matter);
the rest (huge, tiny, subnormal, NaN) takes the scalar form.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numpy as np
from numba.core import types
from numba.extending import intrinsic

from cocreate_ma.agent.kernels.jit import inline, jit

__all__ = ["X", "exp", "log", "log1p", "logaddexp", "logsumexp", "power", "tanh"]

#: A float or an array of floats: what the element-wise functions take and give back.
X = TypeVar("X", float, np.ndarray)

_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e00
_EXP_HI = 709.782712893383973096
_EXP_LO = -745.13321910194110842
_P1 = 1.66666666666666019037e-01
_P2 = -2.77777777770155933842e-03
_P3 = 6.61375632143793436117e-05
_P4 = -1.65339022054652515390e-06
_P5 = 4.13813679705723846039e-08
_LG1 = 6.666666666666735130e-01
_LG2 = 3.999999999940941908e-01
_LG3 = 2.857142874366239149e-01
_LG4 = 2.222219843214978396e-01
_LG5 = 1.818357216161805012e-01
_LG6 = 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
_SQRT2 = 1.41421356237309504880
#: 2**k for k in [-1074, 1023], exact: ``_POW2[k + 1074]``.
_POW2 = np.array([math.ldexp(1.0, k) for k in range(-1074, 1024)])
_OFF = 1074
_LN2 = 6.93147180559945286227e-01  # log(2), correctly rounded


@inline
def _log_core(f: float, k: float) -> float:
    """log((1 + f) 2**k) for 1 + f in [sqrt(2)/2, sqrt(2)] (fdlibm's e_log)."""
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
    t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
    r = t2 + t1
    hfsq = 0.5 * f * f
    return k * _LN2_HI - ((hfsq - (s * (hfsq + r) + k * _LN2_LO)) - f)


@inline
def _exp_core(x: float, kf: float) -> float:
    """e**(x - kf ln 2) for |x - kf ln 2| <= ln(2)/2 (fdlibm's e_exp)."""
    hi = x - kf * _LN2_HI
    lo = kf * _LN2_LO
    r = hi - lo
    t = r * r
    c = r - t * (_P1 + t * (_P2 + t * (_P3 + t * (_P4 + t * _P5))))
    return 1.0 - ((lo - (r * c) / (2.0 - c)) - hi)


@inline
def _exp1(x: float, pow2: np.ndarray) -> float:
    if not x < _EXP_HI:
        return x if x != x else math.inf
    if x < _EXP_LO:
        return 0.0
    k = int(_INV_LN2 * x + (0.5 if x >= 0.0 else -0.5))
    y = _exp_core(x, float(k))
    # y * 2**k, rounded once (the first factor of each split product is exact).
    if k > 1023:
        return float((y * 2.0) * pow2[1023 + _OFF])
    if k < -1021:
        return float((y * pow2[k + 1000 + _OFF]) * pow2[-1000 + _OFF])
    return float(y * pow2[k + _OFF])


@inline
def _log1(x: float, bits: np.uint64, pow2: np.ndarray) -> float:
    e = int((bits >> np.uint64(52)) & np.uint64(0x7FF))
    if e == 0 or e == 0x7FF or x <= 0.0:
        if x != x or x < 0.0:
            return math.nan
        if x == 0.0:
            return -math.inf
        if x == math.inf:
            return math.inf
        # Subnormal (rare): frexp splits it exactly.
        m, e2 = math.frexp(x)
        m = m * 2.0
        k = e2 - 1
    else:
        k = e - 1023
        m = x * pow2[-k + _OFF]
    if m > _SQRT2:
        m = m * 0.5
        k += 1
    return _log_core(m - 1.0, float(k))


_SHIFT = 6755399441055744.0  # 1.5 * 2**52: adding it rounds to an integer in the low bits
_SHIFT_BITS = 0x4338000000000000
_MANT = 0x000FFFFFFFFFFFFF
_SQRT2_MANT = 0x6A09E667F3BCD  # mantissa bits of sqrt(2)
_ONE_BITS = 0x3FF0000000000000
_TWO52_BITS = 0x4330000000000000  # 2**52: an integer below 2**52 added to its bits is exact
_TWO52 = 4503599627370496.0


def _bits_intrinsic(typingctx: object, x: types.Type) -> tuple[object, object]:
    """The int64 with the bits of float64 ``x``."""

    def codegen(context: Any, builder: Any, signature: object, args: Any) -> Any:
        return builder.bitcast(args[0], context.get_value_type(types.int64))

    return types.int64(types.float64), codegen


def _float_intrinsic(typingctx: object, b: types.Type) -> tuple[object, object]:
    """The float64 with the bits of int64 ``b``."""

    def codegen(context: Any, builder: Any, signature: object, args: Any) -> Any:
        return builder.bitcast(args[0], context.get_value_type(types.float64))

    return types.float64(types.int64), codegen


# Called from compiled code only, as plain functions of one argument.
_bits: Callable[[float], int] = cast(Any, intrinsic(_bits_intrinsic))
_float: Callable[[int], float] = cast(Any, intrinsic(_float_intrinsic))


@jit
def _exp_flat(x: np.ndarray, out: np.ndarray, pow2: np.ndarray) -> None:
    # One branch-free pass over the common range, so that it vectorises; the
    # rest (huge, tiny, NaN) is redone by the scalar form.
    n = x.size
    special = 0
    for i in range(n):
        xi = x[i]
        inside = (xi > -708.0) & (xi < 709.0)
        xc = xi if inside else 0.0
        t = xc * _INV_LN2 + _SHIFT
        y = _exp_core(xc, t - _SHIFT)
        out[i] = y * _float((_bits(t) - _SHIFT_BITS + 1023) << 52)
        special += int(not inside)
    if special == 0:
        return
    for i in range(n):
        xi = x[i]
        if not ((xi > -708.0) & (xi < 709.0)):
            out[i] = _exp1(xi, pow2)


@jit
def _log_flat(x: np.ndarray, out: np.ndarray, pow2: np.ndarray) -> None:
    # As _exp_flat: positive normal numbers branch-free, the rest scalar (and
    # only if there is any: the first pass counts them).
    n = x.size
    special = 0
    for i in range(n):
        b = _bits(x[i])
        mant = b & _MANT
        up = int(mant > _SQRT2_MANT)
        f = _float(mant | (_ONE_BITS - (up << 52))) - 1.0
        # The exponent as a float through its bits (exact), not an int64
        # conversion, which x86 vectorises only with AVX-512.
        k = _float(((b >> 52) & 0x7FF) + up + _TWO52_BITS) - (_TWO52 + 1023.0)
        out[i] = _log_core(f, k)
        e = (b >> 52) & 0xFFF  # with the sign bit
        special += int((e == 0) | (e >= 0x7FF))
    if special == 0:
        return
    for i in range(n):
        b = _bits(x[i])
        e = (b >> 52) & 0xFFF
        if (e == 0) | (e >= 0x7FF):
            out[i] = _log1(x[i], np.uint64(b), pow2)


@jit
def _exp_scalar(x: float) -> float:
    return _exp1(x, _POW2)


@jit
def _log_scalar(x: float) -> float:
    return _log1(x, np.uint64(_bits(x)), _POW2)


def _as_c(x: float | np.ndarray) -> np.ndarray:
    if type(x) is np.ndarray and x.dtype == np.float64 and x.flags.c_contiguous:
        return x
    return np.array(x, dtype=np.float64, copy=None, order="C")


def _unary(kernel: Any, x: float | np.ndarray) -> float | np.ndarray:
    """Apply a flat array kernel to ``x`` of any shape; a float for a scalar."""
    a = _as_c(x)
    out = np.empty(a.shape)
    kernel(a.reshape(-1), out.reshape(-1), _POW2)
    return float(out[()]) if out.ndim == 0 else out


def exp(x: X) -> X:
    """``e**x``, element-wise; a float for a Python or numpy scalar."""
    if isinstance(x, float | int):
        value: object = _exp_scalar(float(x))
        return cast(X, value)
    return cast(X, _unary(_exp_flat, x))


def log(x: X) -> X:
    """Natural logarithm, element-wise (``-inf`` at 0, NaN below); a float for a scalar."""
    if isinstance(x, float | int):
        value: object = _log_scalar(float(x))
        return cast(X, value)
    return cast(X, _unary(_log_flat, x))


@inline
def _log1p1(y: float, pow2: np.ndarray) -> float:
    # Goldberg: log(u) * (u - 1 - y) correction, exact where u rounds to 1.
    u = 1.0 + y
    if u == 1.0:
        return y
    return _log1(u, np.uint64(_bits(u)), pow2) - ((u - 1.0) - y) / u


@inline
def _logaddexp1(a: float, b: float, pow2: np.ndarray) -> float:
    if a == b:  # equal infinities among them: their difference is no number
        return a + _LN2
    if a != a or b != b:
        return math.nan
    top = a if a > b else b
    return top + _log1p1(_exp1(-abs(a - b), pow2), pow2)


@jit
def _logaddexp_scalar(a: float, b: float) -> float:
    return _logaddexp1(a, b, _POW2)


@jit
def _log1p_flat(x: np.ndarray, out: np.ndarray, pow2: np.ndarray) -> None:
    for i in range(x.size):
        out[i] = _log1p1(x[i], pow2)


@jit
def _tanh_flat(x: np.ndarray, out: np.ndarray, pow2: np.ndarray) -> None:
    for i in range(x.size):
        xi = x[i]
        t = abs(xi)
        if t > 20.0:
            r = 1.0
        else:
            u = _exp1(2.0 * t, pow2)
            # expm1(2t) after Kahan, then tanh = expm1(2t) / (expm1(2t) + 2).
            em1 = (
                2.0 * t if u == 1.0 else (u - 1.0) * (2.0 * t) / _log1(u, np.uint64(_bits(u)), pow2)
            )
            r = em1 / (em1 + 2.0)
        out[i] = -r if xi < 0.0 else (r if xi > 0.0 else xi)


@jit
def _logaddexp_flat(a: np.ndarray, b: np.ndarray, out: np.ndarray, pow2: np.ndarray) -> None:
    for i in range(a.size):
        out[i] = _logaddexp1(a[i], b[i], pow2)


@jit
def _logsumexp_rows(x: np.ndarray, out: np.ndarray, pow2: np.ndarray) -> None:
    for r in range(x.shape[0]):
        top = -math.inf
        for j in range(x.shape[1]):
            if x[r, j] > top or x[r, j] != x[r, j]:
                top = x[r, j]
        if not (top > -math.inf and top < math.inf):
            out[r] = top
            continue
        s = 0.0
        for j in range(x.shape[1]):
            s += _exp1(x[r, j] - top, pow2)
        out[r] = top + _log1(s, np.uint64(_bits(s)), pow2)


def log1p(x: X) -> X:
    """``log(1 + x)``, accurate for small ``x`` (Goldberg's correction)."""
    return cast(X, _unary(_log1p_flat, x))


def tanh(x: X) -> X:
    """Hyperbolic tangent from :func:`exp` (through expm1, so accurate near 0)."""
    return cast(X, _unary(_tanh_flat, x))


def logaddexp(a: X, b: X | float) -> X:
    """``log(e**a + e**b)``, element-wise with broadcasting, as ``numpy.logaddexp``."""
    if isinstance(a, float | int) and isinstance(b, float | int):
        value: object = _logaddexp_scalar(float(a), float(b))
        return cast(X, value)
    x, y = _as_c(a), _as_c(b)
    if x.shape != y.shape:
        if y.ndim == 0:
            y = np.full(x.shape, float(y))
        elif x.ndim == 0:
            x = np.full(y.shape, float(x))
        else:
            x, y = (_as_c(v) for v in np.broadcast_arrays(x, y))
    out = np.empty(x.shape)
    _logaddexp_flat(x.reshape(-1), y.reshape(-1), out.reshape(-1), _POW2)
    return cast(X, float(out[()]) if out.ndim == 0 else out)


def logsumexp(x: np.ndarray, axis: int | None = None) -> np.ndarray | float:
    """``log Σ e**x`` over ``axis`` (0 or 1 of a 2-D array; None: all), summed in order.

    ``-inf`` where there is no mass; NaN where an entry is NaN.
    """
    a = _as_c(x)
    if axis is None:
        out = np.empty(1)
        _logsumexp_rows(a.reshape(1, -1), out, _POW2)
        return float(out[0])
    if a.ndim != 2 or axis not in (0, 1, -1):
        raise ValueError(f"logsumexp: axis {axis} of a {a.ndim}-D array is not supported")
    rows = np.ascontiguousarray(a if axis in (1, -1) else a.T)
    res = np.empty(rows.shape[0])
    _logsumexp_rows(rows, res, _POW2)
    return res


def power(x: X, p: float) -> X:
    """``x**p`` for ``x > 0``, as ``exp(p log x)``."""
    if isinstance(x, float | int):
        value: object = exp(p * log(float(x)))
        return cast(X, value)
    return cast(X, exp(p * log(np.asarray(x, dtype=np.float64))))
