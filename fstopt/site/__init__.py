"""Site model: 3D finite elements of tunnel, layered soil and building.

Forces at the track supports → accelerations on the building floors:

* :func:`build_site` — mesh, matrices, boundaries, supports, receivers, reduced model;
* :func:`transfer_functions` — accelerance (receiver, support, frequency), reduced or direct;
* :func:`receiver_response` — receiver accelerations from support forces (FFT);
* :func:`reduced_response` — the same straight from the reduced model (fastest);
* :func:`newmark_response` — the same by Newmark integration of the full model;
* :func:`slab_in_site_response` — the same with the slabs on their springs on the flexible invert;
* :func:`export_vtk` — mesh, materials and fields for ParaView.

Submodules are imported on first use so that reading inputs stays fast.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "build_site": ".model",
    "SiteModel": ".model",
    "transfer_functions": ".transfer",
    "receiver_response": ".response",
    "fft_frequencies": ".response",
    "reduced_response": ".response",
    "newmark_response": ".timedomain",
    "slab_in_site_response": ".coupling",
    "coupled_support_forces": ".coupling",
    "support_model": ".coupling",
    "ReducedModel": ".reduction",
    "reduce_matrices": ".reduction",
    "export_vtk": ".export",
    "rayleigh_coefficients": ".damping",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        module = importlib.import_module(_EXPORTS[name], __name__)
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
