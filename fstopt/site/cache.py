"""On-disk cache of reduced site models, keyed by the site hash.

The hash covers the resolved site inputs, the track layout the site carries and
the fstopt version (:func:`fstopt.site.model.site_hash`), so every case and
worker of a sweep over FST parameters that leave the layout unchanged reads the
same file. Files are written to a temporary name in the same folder and moved
into place with ``os.replace``: a reader sees either nothing or a whole file.

Folder: the ``cache_dir`` argument, else ``$FSTOPT_CACHE``, else
``.fstopt-cache`` in the working directory. ``cache_dir=False`` disables it.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .reduction import ReducedModel


def cache_folder(cache_dir=None) -> Path | None:
    """The cache folder in force (None if caching is disabled)."""
    if cache_dir is False:
        return None
    if cache_dir is None:
        cache_dir = os.environ.get("FSTOPT_CACHE") or Path.cwd() / ".fstopt-cache"
    return Path(cache_dir)


def _stem(model, suffix) -> str:
    return f"site-{model.site_hash}" if not suffix else f"site-{model.site_hash}-{suffix}"


def reduced_path(model, suffix: str | None = None) -> Path | None:
    """File of the reduced model; ``suffix`` names a further reduced model of the same site
    (e.g. ``supports-line0``), kept beside the default one under its own name."""
    folder = cache_folder(model._cache_dir)
    return None if folder is None else folder / f"{_stem(model, suffix)}.npz"


def basis_path(model, suffix: str | None = None) -> Path | None:
    folder = cache_folder(model._cache_dir)
    return None if folder is None else folder / f"{_stem(model, suffix)}-basis.npy"


def _atomic(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save_reduced(model, reduced: ReducedModel, *, with_basis: bool = True, suffix: str | None = None) -> Path | None:
    """Write ``reduced`` (and its basis, as float32) under the model's hash (and ``suffix``)."""
    path = reduced_path(model, suffix)
    if path is None:
        return None
    arrays = reduced.to_arrays()
    _atomic(path, lambda fh: np.savez(fh, **arrays))
    if with_basis and reduced.basis is not None:
        bpath = basis_path(model, suffix)
        _atomic(bpath, lambda fh: np.save(fh, np.asarray(reduced.basis, dtype=np.float32)))
    return path


def load_reduced(model, suffix: str | None = None) -> ReducedModel | None:
    """The cached reduced model of ``model`` (or its ``suffix`` model), or None. The basis is memory-mapped if present."""
    path = reduced_path(model, suffix)
    if path is None or not path.is_file():
        return None
    with np.load(path) as data:
        reduced = ReducedModel.from_arrays({k: data[k] for k in data.files})
    bpath = basis_path(model, suffix)
    if bpath is not None and bpath.is_file():
        reduced.basis = np.load(bpath, mmap_mode="r")
    return reduced
