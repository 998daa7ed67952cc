"""Driving the compiled loop: chunks, a progress bar, and clear stops on divergence."""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from .assembly import CoupledSystem
from .loop import Recorder, accelerations, run_chunk

#: Steps per call into compiled code; the progress bar moves between calls.
CHUNK_STEPS = 2000


class SimulationDiverged(SimulationError):
    """The integration blew up: the message names the step, the time and the state."""


def initial_accelerations(system: CoupledSystem, x0: np.ndarray, v0: np.ndarray) -> np.ndarray:
    """A₀ = M⁻¹ F(0, X₀, V₀) from the loop's own force evaluation."""
    f, _ = system.forces(0.0, x0, v0)
    a = np.zeros_like(f)
    accelerations(f, a, system.T, system.Veh)
    return a


def integrate(system: CoupledSystem, x0: np.ndarray, v0: np.ndarray, dt: float, n_steps: int, recorder: Recorder,
              psi: float = 0.5, phi: float = 0.5, divergence_m: float = 0.2, progress: bool = False,
              description: str = "track dynamics"):
    """Run ``n_steps`` Zhai steps from (x0, v0), recording every ``recorder.stride`` steps.

    Parameters
    ----------
    system : CoupledSystem
    x0, v0 : ndarray (n_total,)
        Initial state (static equilibrium, zero velocity for a normal run).
    dt : float
        Time step [s] (checked beforehand).
    n_steps : int
        A multiple of ``recorder.stride``.
    recorder : Recorder
        Output buffers for n_steps / stride samples.
    divergence_m : float
        A rail displacement under a wheel beyond this, or a vehicle DOF moving this far
        from its initial (static) value, stops the run.
    progress : bool
        Show a tqdm bar.

    Returns
    -------
    (X, V, A) : final state.

    Raises
    ------
    SimulationDiverged
    """
    stride = recorder.stride
    if n_steps % stride:
        raise ValueError(f"n_steps {n_steps} is not a multiple of the output stride {stride}")
    x = np.ascontiguousarray(x0, dtype=float).copy()
    v = np.ascontiguousarray(v0, dtype=float).copy()
    a = initial_accelerations(system, x, v)
    a_prev = np.zeros_like(a)
    x_ref = x.copy()
    f = np.zeros_like(a)
    work = system.work()
    chunk = max(stride, (CHUNK_STEPS // stride) * stride)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_steps * dt, unit="s", desc=description, bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s "
                   "simulated [{elapsed}<{remaining}]")
    done = 0
    try:
        while done < n_steps:
            n = min(chunk, n_steps - done)
            status, step, index, value = run_chunk(done, n, dt, psi, phi, x, v, a, a_prev, f, system.T, system.Veh,
                                                   system.Irr, work, recorder, done // stride,
                                                   divergence_m, x_ref)
            if status != 0:
                raise SimulationDiverged(_divergence_message(system, status, step, index, value, dt, divergence_m))
            done += n
            if bar is not None:
                bar.update(n * dt)
    finally:
        if bar is not None:
            bar.close()
    return x, v, a


def _divergence_message(system, status, step, index, value, dt, limit) -> str:
    t = (step + 1) * dt
    names = system.dof_names()
    if status == 1:
        what = f"DOF {names[index]!r} became {value!r}"
    elif status == 2:
        what = f"the rail under wheelset {index} moved {value:.4g} m (limit {limit:g} m)"
    else:
        what = (f"vehicle DOF {system.vehicle.dof_names[index]!r} moved {value:.4g} from its static position "
                f"(limit {limit:g})")
    return (f"the train-track integration diverged at step {step} (t = {t:.6g} s): {what}. "
            f"Check solver.time_step ({dt:g} s) and the inputs' stiffnesses and masses.")
