"""Rail modes ↔ fastener forces by discrete sine transforms, in compiled code.

With the rail simply supported over L = N d and the fasteners at
x_j = (j + ½) d, the sine modes sampled at the fasteners are a discrete sine
transform: Φ_jk = sin(kπ x_j / L) = sin(πk(j + ½)/N). Modes beyond N alias
onto the first N (sin(π(2Np ± s)(j + ½)/N) = (−1)^p sin(πs(j + ½)/N)), so any
number of modes first *folds* onto N coefficients and then

    forward   g_j = Σ_{s=1..N} a_s sin(πs(j + ½)/N)     (modal → fasteners)
    adjoint   b_s = Σ_{j=0..N−1} f_j sin(πs(j + ½)/N)   (fasteners → modal)

each cost one complex FFT of length N for the two rails together (Makhoul's
reordering of the DCT, the two real sequences riding in the real and
imaginary parts). This replaces two
dense N × N_modes products per step, the dominant cost of a long modal track
(REFERENCE §4). numba has no FFT, so a mixed-radix Stockham FFT is written
here (radices 4, 2, 3, 5 specialised, any other prime by a direct DFT).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit


def factorize(n: int) -> list[int]:
    """Radices of the FFT of length ``n``: 4s first, then 2, 3, 5, then the other primes."""
    if n < 1:
        raise ValueError(f"FFT length must be ≥ 1, got {n}")
    out = []
    while n % 4 == 0:
        out.append(4)
        n //= 4
    for p in (2, 3, 5):
        while n % p == 0:
            out.append(p)
            n //= p
    p = 7
    while n > 1:
        while n % p == 0:
            out.append(p)
            n //= p
        p += 2
    return out


def largest_prime_factor(n: int) -> int:
    """The largest prime factor of ``n`` (1 for n = 1)."""
    f = factorize(n)
    return max([p for p in f if p != 4] + [2 if 4 in f else 1])


@dataclass(frozen=True)
class SinePlan:
    """Precomputed tables of the paired sine transforms for N fasteners.

    Attributes
    ----------
    n : int
        Number of fasteners N (transform length); the FFT has length N.
    factors : int64 array
        Radices of the FFT stages.
    twiddles : complex128 array
        Stage twiddles, concatenated; ``offsets`` gives each stage's start.
    offsets : int64 array
    phase : complex128 array (N + 1,)
        e^{−iπs/(2N)}, s = 0..N.
    """

    n: int
    factors: np.ndarray
    twiddles: np.ndarray
    offsets: np.ndarray
    phase: np.ndarray

    @property
    def fft_length(self) -> int:
        return self.n


def sine_plan(n_fasteners: int) -> SinePlan:
    """Tables for :func:`forward_pair` and :func:`adjoint_pair` with N = ``n_fasteners``."""
    n = int(n_fasteners)
    if n < 1:
        raise ValueError(f"need at least one fastener, got {n}")
    length = n  # Makhoul's algorithm: one N-point complex FFT per pair of real transforms
    factors = factorize(length)
    tw, offsets = [], []
    n_cur, pos = length, 0
    for p in factors:
        m = n_cur // p
        u = np.arange(p)[:, None]
        k = np.arange(m)[None, :]
        table = np.exp(-2j * np.pi * (u * k) / n_cur).ravel()  # index u * m + k
        offsets.append(pos)
        tw.append(table)
        pos += table.size
        n_cur = m
    phase = np.exp(-1j * np.pi * np.arange(n + 1) / (2 * n))
    return SinePlan(n, np.array(factors, dtype=np.int64), np.concatenate(tw) if tw else np.zeros(0, complex),
                    np.array(offsets, dtype=np.int64), phase)


@njit(cache=True)
def fft_inplace(x, work, factors, twiddles, offsets):
    """Forward DFT X_k = Σ x_n e^{−2πikn/len} of ``x`` in place (``work`` is scratch of the same size)."""
    n_cur = x.size
    s = 1
    src = x
    dst = work
    c3 = -0.8660254037844386  # −sin(2π/3)
    c5a = math.cos(2 * math.pi / 5)
    c5b = math.cos(4 * math.pi / 5)
    s5a = -math.sin(2 * math.pi / 5)
    s5b = -math.sin(4 * math.pi / 5)
    for stage in range(factors.size):
        p = factors[stage]
        m = n_cur // p
        off = offsets[stage]
        if p == 4:
            for k in range(m):
                w1 = twiddles[off + m + k]
                w2 = twiddles[off + 2 * m + k]
                w3 = twiddles[off + 3 * m + k]
                for q in range(s):
                    a0 = src[q + s * k]
                    a1 = src[q + s * (k + m)]
                    a2 = src[q + s * (k + 2 * m)]
                    a3 = src[q + s * (k + 3 * m)]
                    t0 = a0 + a2
                    t1 = a0 - a2
                    t2 = a1 + a3
                    d = a1 - a3
                    t3 = complex(d.imag, -d.real)  # −i (a1 − a3)
                    base = q + s * 4 * k
                    dst[base] = t0 + t2
                    dst[base + s] = (t1 + t3) * w1
                    dst[base + 2 * s] = (t0 - t2) * w2
                    dst[base + 3 * s] = (t1 - t3) * w3
        elif p == 2:
            for k in range(m):
                w1 = twiddles[off + m + k]
                for q in range(s):
                    a0 = src[q + s * k]
                    a1 = src[q + s * (k + m)]
                    base = q + s * 2 * k
                    dst[base] = a0 + a1
                    dst[base + s] = (a0 - a1) * w1
        elif p == 3:
            for k in range(m):
                w1 = twiddles[off + m + k]
                w2 = twiddles[off + 2 * m + k]
                for q in range(s):
                    a0 = src[q + s * k]
                    a1 = src[q + s * (k + m)]
                    a2 = src[q + s * (k + 2 * m)]
                    t1 = a1 + a2
                    t2 = a0 - 0.5 * t1
                    d = a1 - a2
                    t3 = complex(-c3 * d.imag, c3 * d.real)  # i c3 (a1 − a2)... with c3 = −sin(2π/3)
                    base = q + s * 3 * k
                    dst[base] = a0 + t1
                    dst[base + s] = (t2 + t3) * w1
                    dst[base + 2 * s] = (t2 - t3) * w2
        elif p == 5:
            for k in range(m):
                w1 = twiddles[off + m + k]
                w2 = twiddles[off + 2 * m + k]
                w3 = twiddles[off + 3 * m + k]
                w4 = twiddles[off + 4 * m + k]
                for q in range(s):
                    a0 = src[q + s * k]
                    a1 = src[q + s * (k + m)]
                    a2 = src[q + s * (k + 2 * m)]
                    a3 = src[q + s * (k + 3 * m)]
                    a4 = src[q + s * (k + 4 * m)]
                    b1 = a1 + a4
                    b2 = a2 + a3
                    d1 = a1 - a4
                    d2 = a2 - a3
                    r1 = a0 + c5a * b1 + c5b * b2
                    r2 = a0 + c5b * b1 + c5a * b2
                    e1 = s5a * d1 + s5b * d2
                    e2 = s5b * d1 - s5a * d2
                    i1 = complex(-e1.imag, e1.real)  # i e1
                    i2 = complex(-e2.imag, e2.real)
                    base = q + s * 5 * k
                    dst[base] = a0 + b1 + b2
                    dst[base + s] = (r1 + i1) * w1
                    dst[base + 2 * s] = (r2 + i2) * w2
                    dst[base + 3 * s] = (r2 - i2) * w3
                    dst[base + 4 * s] = (r1 - i1) * w4
        else:
            root = np.empty(p, dtype=np.complex128)
            for r in range(p):
                ang = -2.0 * math.pi * r / p
                root[r] = complex(math.cos(ang), math.sin(ang))
            for k in range(m):
                for q in range(s):
                    base = q + s * p * k
                    for u in range(p):
                        acc = 0.0 + 0.0j
                        for r in range(p):
                            acc += src[q + s * (k + r * m)] * root[(r * u) % p]
                        dst[base + u * s] = acc * twiddles[off + u * m + k]
        n_cur = m
        s *= p
        tmp = src
        src = dst
        dst = tmp
    if src is not x:
        x[:] = src


@njit(cache=True, fastmath={"contract"})
def adjoint_pair(f0, f1, out0, out1, buf, work, factors, twiddles, offsets, phase):
    """out_r[s−1] = Σ_j f_r[j] sin(πs(j + ½)/N), s = 1..N, for two real sequences at once.

    sin(πs(2j+1)/2N) = (−1)^j cos(π(N−s)(2j+1)/2N): a DCT-II of (−1)^j f_j read backwards,
    by Makhoul's reordering v_m = y_{2m}, v_{N−1−m} = y_{2m+1} and one N-point FFT
    (C_k = Re(e^{−iπk/2N} V_k)); the two real inputs ride in one complex FFT.
    """
    n = f0.size
    half = (n + 1) // 2
    for m in range(half):
        buf[m] = complex(f0[2 * m], f1[2 * m])  # (−1)^(2m) = 1
    for m in range(n // 2):
        buf[n - 1 - m] = complex(-f0[2 * m + 1], -f1[2 * m + 1])
    x = buf[:n]
    fft_inplace(x, work[:n], factors, twiddles, offsets)
    # split V_k into the two real inputs' transforms, V0 = (V_k + conj V_{N−k})/2 and
    # V1 = (V_k − conj V_{N−k})/2i, and take Re(e^{−iπk/2N} V): written out in real arithmetic
    # (k = 0 pairs with itself), C_k is b_{N−k}
    out0[n - 1] = x[0].real
    out1[n - 1] = x[0].imag
    for k in range(1, n):
        a = x[k].real
        b = x[k].imag
        c = x[n - k].real
        d = x[n - k].imag
        p = phase[k].real
        q = phase[k].imag
        out0[n - k - 1] = 0.5 * (p * (a + c) - q * (b - d))
        out1[n - k - 1] = 0.5 * (p * (b + d) + q * (a - c))


@njit(cache=True, fastmath={"contract"})
def forward_pair(a0, a1, g0, g1, buf, work, factors, twiddles, offsets, phase):
    """g_r[j] = Σ_{s=1..N} a_r[s−1] sin(πs(j + ½)/N), j = 0..N−1, for two real coefficient sets.

    The transpose of :func:`adjoint_pair`: a DCT-III of d_c = a_{N−c}, as Pᵀ Re(FFT(e^{−iπc/2N} d)),
    the real part taken through the Hermitian part of the input so that two sets share one FFT:
    with u_c = e^{−iπc/2N} d_c and conj(e^{−iπ(N−c)/2N}) = i e^{−iπc/2N}, the input is
    h0 + i h1, h_r = (u_c + conj u_{N−c})/2 = ½ e^{−iπc/2N} (d_c + i d_{N−c}).
    """
    n = a0.size
    buf[0] = complex(a0[n - 1], a1[n - 1])  # c = 0: d_0 = a_{N−1}, its own partner, phase 1
    for c in range(1, n):
        ph = phase[c]
        # d_c = a[N−1−c], d_{N−c} = a[c−1]
        buf[c] = 0.5 * ph * complex(a0[n - 1 - c] - a1[c - 1], a0[c - 1] + a1[n - 1 - c])
    x = buf[:n]
    fft_inplace(x, work[:n], factors, twiddles, offsets)
    half = (n + 1) // 2
    for m in range(half):
        g0[2 * m] = x[m].real  # (−1)^(2m) = 1
        g1[2 * m] = x[m].imag
    for m in range(n // 2):
        g0[2 * m + 1] = -x[n - 1 - m].real
        g1[2 * m + 1] = -x[n - 1 - m].imag


def fold_tables(n_modes: int, n_fasteners: int) -> tuple[np.ndarray, np.ndarray]:
    """For each mode k = 1..n_modes: the folded index s − 1 (−1 if the mode vanishes at every fastener) and the sign."""
    k = np.arange(1, n_modes + 1)
    two_n = 2 * n_fasteners
    p, r = np.divmod(k, two_n)
    sign = np.where(p % 2 == 0, 1.0, -1.0)
    s = np.where(r <= n_fasteners, r, two_n - r)
    index = np.where(r == 0, -1, s - 1).astype(np.int64)
    sign = np.where(r == 0, 0.0, sign)
    return index, sign


@njit(cache=True)
def fold(q, index, sign, out):
    """Folded coefficients: out[s] = Σ_{k: index_k = s} sign_k q_k (``out`` is zeroed first)."""
    out[:] = 0.0
    for k in range(q.size):
        i = index[k]
        if i >= 0:
            out[i] += sign[k] * q[k]


@njit(cache=True)
def unfold_add(b, index, sign, scale, out):
    """out_k += scale · sign_k · b[index_k] for every mode k."""
    for k in range(out.size):
        i = index[k]
        if i >= 0:
            out[k] += scale * sign[k] * b[i]
