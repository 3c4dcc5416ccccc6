"""Lookup tables for real-time shaders, as ``brdfkit bake`` makes them.

Every bake returns ``(array, manifest)``: the texels as a float32 array of shape
``(height, width, channels)``, row 0 first, and the manifest (a dict: axes, texel-centre
mapping, encoding, model, settings, bake time) that ``brdfkit bake`` writes beside the
texture. :func:`save` writes both as the CLI does.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from . import _brdfkit
from ._brdfkit import Brdf

__all__ = ["dfg", "albedo", "slice", "toon", "normal_map", "cone_map", "save", "lookup"]

Baked = tuple[npt.NDArray[np.float32], dict[str, Any]]


def dfg(model: str = "ggx", size: int = 128, samples: int = 1024, multiscatter: bool = False) -> Baked:
    """The split-sum DFG table of a GGX or Beckmann specular lobe: u = cos θv, v = perceptual
    roughness (α = r²), channels (scale, bias), and E = scale + bias with ``multiscatter``."""
    return _brdfkit.bake_dfg_table(model, size, samples, multiscatter)


def albedo(d: str = "ggx", g: str = "smith", size: int = 32, samples: int = 1024) -> Baked:
    """Directional albedo of a microfacet lobe: u = cos θo, v = perceptual roughness; ``d``
    beckmann, ggx or gaussian, ``g`` smith, smith-separable, smith-rational or vcavity."""
    return _brdfkit.bake_albedo_table(d, g, size, samples)


def slice(
    brdf: Brdf, width: int = 256, height: int = 256, phi_d: float = 90.0, encoding: str = "linear"
) -> Baked:
    """The (θh, θd) slice of any BRDF at difference azimuth ``phi_d`` (degrees), RGB;
    ``encoding`` "linear" or "log" (ln(1 + f))."""
    return _brdfkit.bake_slice_table(brdf, width, height, phi_d, encoding)


def toon(
    ramp: str = "diffuse", tones: int = 3, threshold: float = 0.95, smooth: float = 0.0, width: int = 256
) -> Baked:
    """A toon ramp: "diffuse" (``tones`` bands of N·L) or "specular" (one band above
    ``threshold`` of N·H), edges softened by ``smooth``."""
    return _brdfkit.bake_toon_ramp(ramp, tones, threshold, smooth, width)


def normal_map(
    height: npt.ArrayLike, strength: float = 1.0, method: str = "lecture", encoding: str = "rgb", wrap: bool = False
) -> Baked:
    """A tangent-space normal map from a 2-D height array in [0, 1] (row 0 the top): ``method``
    "lecture" or "central" differences, ``encoding`` "rgb" or "xy", ``wrap`` for tiling."""
    return _brdfkit.bake_normal_map_from(height, strength, method, encoding, wrap)


def cone_map(height: npt.ArrayLike, wrap: bool = False) -> Baked:
    """A relaxed cone map from a 2-D height array in [0, 1]: depth = 1 − height and the cone
    ratio per texel."""
    return _brdfkit.bake_cone_map_from(height, wrap)


def save(
    array: npt.ArrayLike, path: str | Any, manifest: dict[str, Any], half: bool = False, bits: int = 16
) -> dict[str, Any]:
    """Writes a baked array and its manifest as ``brdfkit bake -o`` does: ``.exr`` (float32, or
    float16 with ``half``) or ``.png`` (``bits`` 8 or 16), and the manifest beside it
    (``FILE.json``), both atomically. Returns the manifest as written."""
    return _brdfkit.bake_save(array, path, manifest, half, bits)


def lookup(array: npt.ArrayLike, uv: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Looks a baked array up at normalized ``(u, v)`` points (M, 2) as a GPU does with linear
    filtering and clamp-to-edge (texel centres at (i + 0.5)/N): returns (M, channels)."""
    return _brdfkit.bake_lookup(array, uv)
