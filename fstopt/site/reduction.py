"""Reduced site model: multi-point moment matching with the receiver loads as a block.

The receiver unit loads R (n × m, one column per receiver and direction) are
the block right-hand side. At an expansion frequency ω_k the dynamic matrix
A(ω) = K + iωC − ω²M is factorised once and the first moments of
X(ω) = A(ω)⁻¹ R about ω_k are computed by back-substitution,

    X_0 = A_k⁻¹ R,
    X_1 = −A_k⁻¹ A'_k X_0,                      A'_k = iC − 2ω_k M,
    X_j = −A_k⁻¹ (A'_k X_{j−1} − M X_{j−2}).

Their real and imaginary parts, orthonormalised with deflation, span a real
basis V; the Galerkin projection K_r = Vᵀ K V, M_r = Vᵀ M V, C_r = Vᵀ C V keeps
a real, symmetric second-order model that matches the moments at every ω_k
(Bai & Su's SOAR-type second-order Krylov reduction, here with complex
expansion points on the imaginary axis). By reciprocity the reduced transfer
from support s to receiver r is q_rᵀ A_r(ω)⁻¹ p_s with q = Vᵀ R, p = Vᵀ S.

Expansion frequencies are chosen greedily: after the initial points, the
relative residual ‖R − A(ω) V y(ω)‖ / ‖R‖ is evaluated at the midpoints
between points and at the range ends; at the worst one the full system is
factorised, which both checks the reduced support-to-receiver transfer against a
direct solve there and, if the error exceeds the tolerance, adds that point's
moments.

For fast evaluation the reduced model is put in modal form once
(:meth:`ReducedModel.diagonalise`): undamped modes of (K_r, M_r), the modes far
above the band kept only statically, the others with their full modal damping
diagonalised in state space; each frequency then costs one diagonal scaling
and a small matrix product.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy.linalg as sla

from .solvers import factorize


@dataclass
class ReducedModel:
    """A real second-order reduced model of the site with its support inputs and receiver outputs.

    Attributes
    ----------
    stiffness, damping, mass
        (r, r) reduced matrices Vᵀ K V, Vᵀ C V, Vᵀ M V.
    support_inputs
        (r, n_supports): Vᵀ S, S the unit vertical support loads (all lines).
    receiver_outputs
        (r, n_receivers): Vᵀ R, R the unit receiver loads.
    expansion_hz
        The expansion frequencies used.
    checks
        The direct solves made to check the model: frequency, relative error
        before enrichment, relative residual.
    basis
        (n_free, r) the projection basis V, if kept (None after loading from a
        cache without it).
    frequency_range_hz
        The range the expansion points were chosen to cover.
    """

    stiffness: np.ndarray
    damping: np.ndarray
    mass: np.ndarray
    support_inputs: np.ndarray
    receiver_outputs: np.ndarray
    expansion_hz: np.ndarray
    checks: pd.DataFrame
    frequency_range_hz: tuple
    basis: np.ndarray | None = field(default=None, repr=False)
    poles: np.ndarray | None = field(default=None, repr=False)
    modal_outputs: np.ndarray | None = field(default=None, repr=False)
    modal_inputs: np.ndarray | None = field(default=None, repr=False)
    kept: np.ndarray | None = field(default=None, repr=False)
    corrections: np.ndarray | None = field(default=None, repr=False)
    modal_error: float = float("nan")
    timings_s: dict = field(default_factory=dict)

    @property
    def size(self) -> int:
        return self.stiffness.shape[0]

    def dynamic_matrix(self, frequency_hz: float) -> np.ndarray:
        w = 2.0 * np.pi * frequency_hz
        return self.stiffness - w * w * self.mass + 1j * w * self.damping

    def displacement_dense(self, frequencies_hz, columns=None) -> np.ndarray:
        """Reduced displacement transfer by dense solves (slow; for checks).

        Returns
        -------
        numpy.ndarray
            (n_receivers, n_supports, n_frequencies) [m/N].
        """
        P = self.support_inputs if columns is None else self.support_inputs[:, columns]
        out = []
        for f in np.atleast_1d(frequencies_hz):
            y = np.linalg.solve(self.dynamic_matrix(f), P)
            out.append(self.receiver_outputs.T @ y)
        return np.stack(out, axis=-1)

    def diagonalise(self, *, mode_factors=(np.inf,), tolerance: float = 1e-4) -> None:
        """Modal form of the reduced model (done once).

        1. Undamped modes of (K_r, M_r) by a symmetric eigensolver (M-orthonormal Ψ).
        2. Modes above c·ω_hi enter quasi-statically, q pᵀ (1/ω_j² + ω²/ω_j⁴)
           (the mode-acceleration correction with its first inertia term; error
           of order (ω/ω_j)⁴ and (ω c_jj/ω_j²) of their share).
        3. The kept modes, with the full (non-proportional) modal damping
           Ψᵀ C_r Ψ, in state space ż = Z z, Z = [[0, I], [−Ω², −C_m]]:
           Z Φ = Φ Λ, so (sI − Z)⁻¹ = Φ (sI − Λ)⁻¹ Φ⁻¹.

        The first c in ``mode_factors`` whose result matches dense reduced
        solves at three frequencies within ``tolerance`` (relative to the peak)
        is kept. The default keeps every mode: on the seed site c = 2 and 4
        both missed 1e-4 (the Krylov basis puts most of its modes in the band),
        and each try costs an eigen-decomposition.
        """
        lo, hi = self.frequency_range_hz
        test = np.array([lo, 0.5 * (lo + hi), hi])
        ref = self.displacement_dense(test)
        scale = np.abs(ref).max()
        try:
            w2, psi = sla.eigh(self.stiffness, self.mass)
        except np.linalg.LinAlgError:
            self._diagonalise_qz()
            return
        w_hi = 2.0 * np.pi * hi
        P = psi.T @ self.support_inputs
        Q = psi.T @ self.receiver_outputs
        Cm = psi.T @ self.damping @ psi
        err = np.inf
        for c in mode_factors:
            keep = w2 <= (c * w_hi) ** 2
            k = int(keep.sum())
            Z = np.zeros((2 * k, 2 * k))
            Z[:k, k:] = np.eye(k)
            Z[k:, :k] = -np.diag(w2[keep])
            Z[k:, k:] = -Cm[np.ix_(keep, keep)]
            lam, phi = np.linalg.eig(Z)
            B = np.vstack([np.zeros((k, P.shape[1])), P[keep]])
            self.modal_inputs = np.linalg.solve(phi, B)
            self.modal_outputs = Q[keep].T @ phi[:k]
            self.poles = lam
            drop = ~keep
            if drop.any():
                static = (Q[drop].T / w2[drop][None, :]) @ P[drop]
                inertia = (Q[drop].T / (w2[drop] ** 2)[None, :]) @ P[drop]
            else:
                static = inertia = np.zeros((Q.shape[1], P.shape[1]))
            self.kept = None
            # displacement += static + ω² inertia = static − s² inertia
            self.corrections = np.stack([static, np.zeros_like(static), -inertia]).astype(complex)
            err = float(np.abs(self._modal(test, None) - ref).max() / scale)
            if err < tolerance:
                break
        if not err < max(tolerance, 1e-3):
            raise np.linalg.LinAlgError(f"modal form of the reduced model is inaccurate ({err:.1e})")
        self.modal_error = err

    def _diagonalise_qz(self) -> None:
        """Generalised state-space eigenproblem (QZ), for a singular reduced mass."""
        r = self.size
        Zr = np.zeros((r, r))
        A2 = np.block([[self.damping, self.mass], [self.mass, Zr]])
        B2 = np.block([[self.stiffness, Zr], [Zr, -self.mass]])
        lam, phi = sla.eig(-B2, A2)
        if not np.all(np.isfinite(lam)):
            raise np.linalg.LinAlgError("the reduced mass matrix is singular (massless subspace in the basis)")
        P2 = np.vstack([self.support_inputs, np.zeros_like(self.support_inputs)])
        self.modal_inputs = np.linalg.solve(A2 @ phi, P2)
        self.modal_outputs = self.receiver_outputs.T @ phi[:r]
        self.poles = lam
        self.kept, self.corrections = None, None

    def truncate(self, tolerance: float = 1e-4, factors=(1.5, 2.0, 3.0, 4.0, 6.0, 10.0)) -> float:
        """Keep only the poles that matter in the band; the others become a polynomial correction.

        A pole far above the band contributes r/(s − λ) = −(r/λ)(1 + s/λ + s²/λ² + ...):
        the poles with |λ| > c ω_hi are replaced by D₀ + s D₁ + s² D₂,
        D_j = −Σ r/λ^{j+1} (error O((ω/λ)³)). The smallest factor c whose
        evaluation stays within ``tolerance`` (relative to the peak) of the full
        modal form on 200 frequencies in the band is kept.

        Returns
        -------
        float
            The error of the truncated evaluation on the check grid.
        """
        if self.poles is None:
            self.diagonalise()
        lo, hi = self.frequency_range_hz
        test = np.linspace(lo, hi, 200)
        base = self.corrections
        self.kept = None
        full = self._modal(test, None)
        scale = np.abs(full).max()
        w_hi = 2.0 * np.pi * hi
        mag = np.abs(self.poles)
        err = 0.0
        for c in factors:
            kept = mag <= c * w_hi
            if kept.all():
                break
            far = ~kept
            L, Rt, lam = self.modal_outputs[:, far], self.modal_inputs[far], self.poles[far]
            corr = np.stack([-(L * (1.0 / lam ** (j + 1))[None, :]) @ Rt for j in range(3)])
            if base is not None:
                corr = corr + base
            self.kept, self.corrections = kept, corr
            err = float(np.abs(self._modal(test, None) - full).max() / scale)
            if err < tolerance:
                return err
        self.kept, self.corrections = None, base
        return 0.0

    def _modal_parts(self, columns):
        Rt = self.modal_inputs if columns is None else self.modal_inputs[:, columns]
        L = self.modal_outputs
        poles = self.poles
        if self.kept is not None:
            L, Rt, poles = L[:, self.kept], Rt[self.kept], poles[self.kept]
        D = None
        if self.corrections is not None:
            D = self.corrections if columns is None else self.corrections[:, :, columns]
        return L, Rt, poles, D

    def _modal(self, freqs, columns) -> np.ndarray:
        L, Rt, poles, D = self._modal_parts(columns)
        freqs = np.atleast_1d(np.asarray(freqs, dtype=float))
        m, n_s = L.shape[0], Rt.shape[1]
        out = np.empty((m, n_s, freqs.size), dtype=np.complex128)
        # Large evaluations run the product in single precision (relative error ~1e-7,
        # far below what a decibel level can show) at twice the speed.
        big = m * n_s * poles.size * freqs.size > 1e9
        dt = np.complex64 if big else np.complex128
        Lc, Rc = L.astype(dt), Rt.astype(dt)
        chunk = max(1, int(4e6 // max(1, L.size)))
        for start in range(0, freqs.size, chunk):
            f = freqs[start:start + chunk]
            g = (1.0 / (2j * np.pi * f[:, None] - poles[None, :])).astype(dt)  # (nf, P)
            tmp = (Lc[None, :, :] * g[:, None, :]).reshape(f.size * m, -1)  # one GEMM for the chunk
            out[:, :, start:start + chunk] = np.moveaxis((tmp @ Rc).reshape(f.size, m, n_s), 0, -1)
        if D is not None:
            s = 2j * np.pi * freqs
            out += D[0][..., None] + D[1][..., None] * s + D[2][..., None] * s**2
        return out

    def response(self, frequencies_hz, forces, columns=None) -> np.ndarray:
        """Receiver displacements for support force spectra, without forming the transfer tensor.

        Parameters
        ----------
        frequencies_hz
            (n_f,) frequencies [Hz].
        forces
            (n_supports, n_f) complex force amplitudes [N] on the ``columns`` supports.

        Returns
        -------
        numpy.ndarray
            (n_receivers, n_f) displacement amplitudes [m]. Cost per frequency:
            poles × (supports + receivers), against poles × supports × receivers
            for the transfer tensor.
        """
        if self.poles is None:
            self.diagonalise()
        L, Rt, poles, D = self._modal_parts(columns)
        freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
        F = np.asarray(forces, dtype=np.complex128)
        s = 2j * np.pi * freqs
        q = (Rt @ F) / (s[None, :] - poles[:, None])  # (P, n_f)
        out = L @ q
        if D is not None:
            out += D[0] @ F + (D[1] @ F) * s + (D[2] @ F) * s**2
        return out

    def displacement(self, frequencies_hz, columns=None) -> np.ndarray:
        """Displacement transfer (n_receivers, n_supports, n_frequencies) [m/N] from the modal form."""
        if self.poles is None:
            self.diagonalise()
        return self._modal(frequencies_hz, columns)

    # -- persistence --------------------------------------------------------
    def to_arrays(self) -> dict:
        out = {
            "stiffness": self.stiffness, "damping": self.damping, "mass": self.mass,
            "support_inputs": self.support_inputs, "receiver_outputs": self.receiver_outputs,
            "expansion_hz": self.expansion_hz, "frequency_range_hz": np.asarray(self.frequency_range_hz),
            "check_frequency_hz": self.checks["frequency_hz"].to_numpy(float),
            "check_error": self.checks["relative_error"].to_numpy(float),
            "check_residual": self.checks["relative_residual"].to_numpy(float),
        }
        if self.poles is not None:
            out.update(poles=self.poles, modal_inputs=self.modal_inputs, modal_outputs=self.modal_outputs)
        if self.kept is not None:
            out.update(kept=self.kept, corrections=self.corrections)
        return out

    @classmethod
    def from_arrays(cls, d) -> "ReducedModel":
        checks = pd.DataFrame({
            "frequency_hz": d["check_frequency_hz"], "relative_error": d["check_error"],
            "relative_residual": d["check_residual"],
        })
        out = cls(
            stiffness=d["stiffness"], damping=d["damping"], mass=d["mass"], support_inputs=d["support_inputs"],
            receiver_outputs=d["receiver_outputs"], expansion_hz=d["expansion_hz"], checks=checks,
            frequency_range_hz=tuple(float(v) for v in d["frequency_range_hz"]),
        )
        if "poles" in d:
            out.poles, out.modal_inputs, out.modal_outputs = d["poles"], d["modal_inputs"], d["modal_outputs"]
        if "kept" in d:
            out.kept, out.corrections = d["kept"], d["corrections"]
        return out


class _Basis:
    """A growing orthonormal real basis, kept as a list of column blocks, with
    incrementally projected matrices.

    Blocks avoid copying the whole basis each time it grows (n × r doubles: a
    few GB on a large site). A new block is orthogonalised against the basis by
    classical Gram-Schmidt (a second pass only where the first lost more than
    half of a column's norm, "twice is enough"), then orthonormalised within
    itself through its Gram matrix (twice, CholeskyQR2), which also deflates
    directions already in the span.
    """

    def __init__(self, K, M, C, deflation: float = 1e-7):
        self.K, self.M, self.C = K, M, C
        self.n = K.shape[0]
        self.blocks: list[np.ndarray] = []
        self.Kr = np.zeros((0, 0))
        self.Mr = np.zeros((0, 0))
        self.Cr = np.zeros((0, 0))
        self.deflation = deflation

    @property
    def size(self) -> int:
        return sum(b.shape[1] for b in self.blocks)

    def vt(self, X) -> np.ndarray:
        """Vᵀ X."""
        if not self.blocks:
            return np.zeros((0,) + X.shape[1:], dtype=X.dtype)
        return np.vstack([b.T @ X for b in self.blocks])

    def v(self, Y) -> np.ndarray:
        """V Y."""
        out = np.zeros((self.n,) + Y.shape[1:], dtype=np.result_type(Y.dtype, np.float64))
        i = 0
        for b in self.blocks:
            out += b @ Y[i:i + b.shape[1]]
            i += b.shape[1]
        return out

    def matrix(self) -> np.ndarray:
        return np.hstack(self.blocks) if self.blocks else np.zeros((self.n, 0))

    def _orthogonalise(self, W):
        if not self.blocks:
            return W
        before = np.linalg.norm(W, axis=0)
        W -= self.v(self.vt(W))
        after = np.linalg.norm(W, axis=0)
        again = after < 0.5 * before
        if again.any():
            Wa = W[:, again]
            Wa -= self.v(self.vt(Wa))
            W[:, again] = Wa
        return W

    def extend(self, W: np.ndarray) -> int:
        """Add the span of the columns of W; returns the number of vectors kept."""
        W = np.array(W, dtype=float, order="F")
        n0 = np.linalg.norm(W, axis=0)
        keep = n0 > 0
        W = W[:, keep] / n0[keep]
        W = self._orthogonalise(W)
        W = W[:, np.linalg.norm(W, axis=0) > self.deflation]
        if W.shape[1] == 0:
            return 0
        # Orthonormalise the block through its Gram matrix, twice (CholeskyQR2: stable for
        # condition numbers up to ~1e8; Householder QR of such tall blocks was 5x slower
        # here). The columns had unit norm before the projection, so singular values below
        # the deflation tolerance are directions already in the span.
        sig, Q = np.linalg.eigh(W.T @ W)
        good = sig > self.deflation**2
        U = W @ (Q[:, good] / np.sqrt(sig[good]))
        if sig[good].min() < 1e-12 * sig.max():
            # An ill-conditioned block can lose orthogonality to the basis: restore it.
            U = self._orthogonalise(U)
        sig2, Q2 = np.linalg.eigh(U.T @ U)
        U = U @ (Q2 / np.sqrt(sig2))
        self._project(U)
        self.blocks.append(np.asfortranarray(U))
        return U.shape[1]

    def _project(self, U):
        out = []
        for A, Ar in ((self.K, self.Kr), (self.M, self.Mr), (self.C, self.Cr)):
            AU = A @ U
            new = U.T @ AU
            new = 0.5 * (new + new.T)
            if self.blocks:
                old = self.vt(AU)
                new = np.block([[Ar, old], [old.T, new]])
            out.append(new)
        self.Kr, self.Mr, self.Cr = out


def _moments(fac, K, M, C, R, w: float, n: int, X0=None) -> list[np.ndarray]:
    """X_0 = A⁻¹ R and the next n − 1 moments about ω (X_0 reused if given)."""
    X = [fac.solve(R) if X0 is None else X0]
    for j in range(1, n):
        rhs = 1j * (C @ X[-1]) - 2.0 * w * (M @ X[-1])
        if j >= 2:
            rhs = rhs - M @ X[-2]
        X.append(-fac.solve(rhs))
    return X


class _ShiftedSolver:
    """Factorisations of A(ω) = K + iωC − ω²M at successive frequencies.

    With the MKL binding the symbolic analysis (ordering) of the first
    frequency is reused: the pattern of A does not depend on ω.
    """

    def __init__(self, K, M, C, *, backend: str, single: bool):
        self.K, self.M, self.C = K, M, C
        self.backend, self.single = backend, single
        self._fac = None

    def at(self, f_hz: float):
        from .solvers import Factorization, default_backend

        w = 2.0 * np.pi * f_hz
        A = (self.K - w * w * self.M + 1j * w * self.C).tocsr()
        chosen = default_backend(True) if self.backend == "auto" else self.backend
        if chosen == "mkl":
            from .pardiso import Pardiso

            if self._fac is None:
                self._fac = Factorization("mkl", Pardiso(A, single=self.single), A.shape[0], True)
            else:
                self._fac._impl.refactor(A)
            return self._fac
        self.release()
        self._fac = factorize(A, backend=self.backend, single=self.single)
        return self._fac

    def release(self):
        if self._fac is not None:
            self._fac.release()
            self._fac = None


def _residual(K, M, C, R, basis: "_Basis", red: ReducedModel, f: float) -> float:
    w = 2.0 * np.pi * f
    y = np.linalg.solve(red.dynamic_matrix(f), red.receiver_outputs)
    U = basis.v(y)
    res = R - (K @ U - w * w * (M @ U) + 1j * w * (C @ U))
    return float(np.linalg.norm(res) / np.linalg.norm(R))


def _transfer_error(H_red: np.ndarray, H_dir: np.ndarray) -> float:
    """Largest relative error over receivers of the transfer from all supports, (n_s, m) arrays."""
    num = np.linalg.norm(H_red - H_dir, axis=0)
    den = np.linalg.norm(H_dir, axis=0)
    return float(np.max(num / np.maximum(den, 1e-300)))


def reduce_matrices(K, M, C, receiver_loads, support_loads, frequency_range_hz, *, moments: int = 2,
                    initial_points: int = 3, max_points: int = 8, tolerance: float = 0.01,
                    backend: str = "auto", single: bool = False, keep_basis: bool = True,
                    progress: bool = False) -> ReducedModel:
    """Reduce K, M, C for the given receiver and support loads over a frequency range.

    Parameters
    ----------
    K, M, C
        Sparse symmetric matrices (free dofs).
    receiver_loads, support_loads
        Sparse (n, m) and (n, n_s) unit load vectors.
    frequency_range_hz
        (f_lo, f_hi): the band the model must reproduce.
    moments
        Moments matched per expansion frequency.
    initial_points, max_points
        Expansion frequencies to start with, and at most.
    tolerance
        Relative error of the transfer at a check frequency below which the
        greedy enrichment stops.
    backend, single
        Sparse solver backend, and single-precision factorisation (half the
        memory, but measured to lose the small far-field components that the
        support transfers are made of: errors of 5-30 % against 1e-4 in double
        precision on a test site; not recommended).
    keep_basis
        Keep V in the result.

    Returns
    -------
    ReducedModel
    """
    t0 = time.perf_counter()
    R = np.asarray(receiver_loads.toarray(), dtype=float)
    S = support_loads.tocsc()
    lo, hi = map(float, frequency_range_hz)
    basis = _Basis(K, M, C)
    points: list[float] = []
    timings = {"factorisation": 0.0, "moments": 0.0, "orthogonalisation": 0.0, "checks": 0.0}
    solver = _ShiftedSolver(K, M, C, backend=backend, single=single)

    def factor(f):
        t = time.perf_counter()
        fac = solver.at(f)
        timings["factorisation"] += time.perf_counter() - t
        return fac

    def enrich(f, fac, X0=None):
        w = 2.0 * np.pi * f
        t = time.perf_counter()
        X = _moments(fac, K, M, C, R, w, moments, X0)
        timings["moments"] += time.perf_counter() - t
        t = time.perf_counter()
        added = basis.extend(np.hstack([np.hstack([x.real, x.imag]) for x in X]))
        del X
        timings["orthogonalisation"] += time.perf_counter() - t
        points.append(f)
        if progress:
            print(f"  expansion at {f:7.2f} Hz: +{added} vectors, basis {basis.size}", flush=True)

    def current() -> ReducedModel:
        return ReducedModel(
            stiffness=basis.Kr, damping=basis.Cr, mass=basis.Mr,
            support_inputs=np.vstack([np.asarray(S.T @ b).T for b in basis.blocks]),
            receiver_outputs=basis.vt(R), expansion_hz=np.asarray(sorted(points)), checks=pd.DataFrame(),
            frequency_range_hz=(lo, hi),
        )

    checks = []
    known: dict[float, float] = {}  # residual at candidate frequencies, refreshed near new points
    try:
        for f in lo + (hi - lo) * (np.arange(initial_points) + 0.5) / initial_points:
            enrich(float(f), factor(float(f)))
        red = current()
        while len(points) < max_points or not checks:
            pts = np.sort(np.asarray(points))
            cand = np.unique(np.concatenate([[lo, hi], 0.5 * (pts[1:] + pts[:-1])]))
            cand = cand[np.min(np.abs(cand[:, None] - pts[None, :]), axis=1) > 1e-6 * hi]
            if cand.size == 0:
                break
            t = time.perf_counter()
            # The basis only grows, so residuals elsewhere can only have fallen a little;
            # recompute the new candidates and those next to the last point added.
            last = points[-1]
            near = np.argsort(np.abs(cand - last))[:2]
            for i, f in enumerate(cand):
                if f not in known or i in near:
                    known[float(f)] = _residual(K, M, C, R, basis, red, float(f))
            res = np.array([known[float(f)] for f in cand])
            f_star = float(cand[np.argmax(res)])
            fac = factor(f_star)
            X0 = fac.solve(R)
            # The check: the support-to-receiver transfer, reduced against direct, at f_star.
            H_dir = np.asarray(S.T @ X0)
            y = np.linalg.solve(red.dynamic_matrix(f_star), red.receiver_outputs)
            err = _transfer_error(red.support_inputs.T @ y, H_dir)
            timings["checks"] += time.perf_counter() - t
            checks.append({"frequency_hz": f_star, "relative_error": err, "relative_residual": float(res.max())})
            if progress:
                print(f"  check at {f_star:7.2f} Hz: relative error {err:.2e}, residual {res.max():.2e}", flush=True)
            if err < tolerance or len(points) >= max_points:
                break
            enrich(f_star, fac, X0)
            del X0
            red = current()
    finally:
        solver.release()
    red = current()
    red.checks = pd.DataFrame(checks, columns=["frequency_hz", "relative_error", "relative_residual"])
    t = time.perf_counter()
    red.diagonalise()
    red.truncate()
    timings["diagonalisation"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    red.timings_s = timings
    if keep_basis:
        red.basis = basis.matrix()
    return red


def reduction_range_hz(site) -> tuple[float, float]:
    """The band a site's reduced models are built for: reduction.min_frequency to a sixth-octave
    above the mesh frequency (at least an octave and a sixth above the lower end)."""
    s = site.reduction
    return float(s.min_frequency), 2.0 ** (1.0 / 6.0) * max(site.mesh.max_frequency, s.min_frequency * 2.0)


def reduce_site(model, *, progress: bool = False) -> ReducedModel:
    """The reduced model of a site, from the cache if present, else built and cached."""
    from .cache import load_reduced, save_reduced

    cached = load_reduced(model)
    if cached is not None:
        if progress:
            print(f"site {model.site_hash}: reduced model read from the cache ({cached.size} unknowns)")
        return cached
    s = model.site.reduction
    f_lo, f_hi = reduction_range_hz(model.site)
    if progress:
        print(f"site {model.site_hash}: reducing {model.n_dofs} unknowns over {s.min_frequency:g}-{f_hi:.1f} Hz")
    m = model.matrices
    red = reduce_matrices(
        m.stiffness, m.mass, m.damping, model.receiver_loads, model.support_loads, (f_lo, f_hi),
        moments=s.moments, initial_points=s.initial_points, max_points=s.max_points, tolerance=s.tolerance,
        progress=progress,
    )
    save_reduced(model, red)
    return red
