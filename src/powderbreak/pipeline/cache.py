"""Cache keys of stage results: a hash of everything a result depends on. The cache itself
(:class:`~powderbreak.cache.ResultCache`) sits below the layers, in :mod:`powderbreak.cache`."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math

import numpy as np

from .._version import __version__
from ..cache import (MAGIC, ResultCache, code_fingerprint, default_cache_dir,  # noqa: F401
                     file_digest)


def _canonical(obj):
    """A JSON-able, order-stable form of parameters, options and arrays."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {"__type__": type(obj).__name__}
        for f in dataclasses.fields(obj):
            if f.name != "sources":   # provenance text does not change results
                out[f.name] = _canonical(getattr(obj, f.name))
        return out
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items())}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return {"__array__": hashlib.sha256(np.ascontiguousarray(obj).tobytes()).hexdigest(),
                "shape": list(obj.shape), "dtype": str(obj.dtype)}
    if isinstance(obj, float):
        return repr(obj) if not math.isfinite(obj) else float.hex(obj)
    if isinstance(obj, (np.floating, np.integer)):
        return _canonical(obj.item())
    return obj


def cache_key(stage, params, options, radii, upstream_keys) -> str:
    """SHA-256 over the stage's name and version, the package version and source code, the
    parameter groups the stage reads (``Stage.reads``), its options, the radii and the keys of
    the upstream results it consumes: stages that do not read a varied parameter keep their
    key, so sweeps share them."""
    read = {}
    opts = _canonical(options)
    if dataclasses.is_dataclass(options):
        for f in dataclasses.fields(options):
            value = getattr(options, f.name)
            if f.metadata.get("file") and value:
                opts[f.name] = {"path": str(value), "sha256": file_digest(value)}
    for entry in getattr(stage, "reads", ()):
        group, _, name = entry.partition(".")
        value = getattr(params, group)
        read[entry] = _canonical(getattr(value, name) if name else value)
    payload = {"stage": stage.name, "version": stage.version, "package": __version__,
               "code": code_fingerprint(),
               "params": read, "options": opts,
               "radii": _canonical(np.asarray(radii, float)), "upstream": sorted(upstream_keys)}
    blob = json.dumps(payload, sort_keys=True, separators=(",", ":")).encode()
    return hashlib.sha256(blob).hexdigest()[:32]
