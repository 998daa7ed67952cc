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
(REFERENCE §4). The FFT inside compiled code is numpy.fft's, which numba
compiles through rocket-fft (PocketFFT/DUCC0, the FFT of scipy.fft).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class SinePlan:
    """Precomputed table of the paired sine transforms for N fasteners.

    Attributes
    ----------
    n : int
        Number of fasteners N (transform length); the FFT has length N.
    phase : complex128 array (N + 1,)
        e^{−iπs/(2N)}, s = 0..N.
    """

    n: int
    phase: np.ndarray

    @property
    def fft_length(self) -> int:
        return self.n


def sine_plan(n_fasteners: int) -> SinePlan:
    """Table for :func:`forward_pair` and :func:`adjoint_pair` with N = ``n_fasteners``."""
    n = int(n_fasteners)
    if n < 1:
        raise ValueError(f"need at least one fastener, got {n}")
    return SinePlan(n, np.exp(-1j * np.pi * np.arange(n + 1) / (2 * n)))


@njit(cache=True, fastmath={"contract"})
def adjoint_pair(f0, f1, out0, out1, buf, phase):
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
    x = np.fft.fft(buf[:n])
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
def forward_pair(a0, a1, g0, g1, buf, phase):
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
    x = np.fft.fft(buf[:n])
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
