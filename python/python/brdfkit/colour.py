"""Colour as brdfkit computes it: spectra to CIE 1931 XYZ and linear sRGB under an
illuminant (D65 or E), conductor F0 and complex index from an n,k file, and the sRGB
transfer functions."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from . import _brdfkit

__all__ = ["spectrum_to_xyz", "spectrum_to_srgb", "xyz_to_srgb", "srgb_encode", "srgb_decode", "conductor"]


def spectrum_to_xyz(
    wavelengths: npt.ArrayLike, values: npt.ArrayLike, illuminant: str = "D65", bands: bool = True
) -> npt.NDArray[np.float64]:
    """CIE 1931 XYZ of spectra ``values`` (..., B) sampled at ``wavelengths`` (B,) nm: summed
    over 400–700 nm every 10 nm (interpolated linearly there) against the illuminant and the
    colour-matching functions, white Y = 1; with ``bands=False`` over the given wavelengths."""
    return _brdfkit.spectrum_to_xyz(wavelengths, values, illuminant, bands)


def xyz_to_srgb(xyz: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Linear sRGB (IEC 61966-2-1 primaries, D65 white) of XYZ rows (..., 3)."""
    return _brdfkit.xyz_to_srgb(xyz)


def spectrum_to_srgb(
    wavelengths: npt.ArrayLike, values: npt.ArrayLike, illuminant: str = "D65", bands: bool = True
) -> npt.NDArray[np.float64]:
    """Linear sRGB of spectra: :func:`spectrum_to_xyz` then :func:`xyz_to_srgb` (the Cornell
    reader's conversion)."""
    return xyz_to_srgb(spectrum_to_xyz(wavelengths, values, illuminant, bands))


def srgb_encode(linear: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The sRGB transfer function, linear → encoded, elementwise."""
    return _brdfkit.srgb_encode(linear)


def srgb_decode(encoded: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The inverse sRGB transfer function, encoded → linear, elementwise."""
    return _brdfkit.srgb_decode(encoded)


def conductor(source: str | Any, illuminant: str = "D65") -> dict[str, Any]:
    """A conductor from a refractiveindex.info n,k YAML file, or a compiled-in preset name
    (gold, silver, copper, aluminium): ``{"f0", "eta", "kappa"}`` per RGB channel."""
    return _brdfkit.conductor(source, illuminant)
