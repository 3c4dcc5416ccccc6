"""Plots people read reflectance from, as ``brdfkit plot`` draws them.

Each function computes the plotted data and returns it as a dict of NumPy arrays; given
``path`` (``.png`` or ``.svg``) it also draws the figure there, atomically, with the same
look as the CLI (embedded DejaVu Sans, one colour per source).
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

from . import _brdfkit
from ._brdfkit import Brdf, Fit, SampleSet

__all__ = ["lobe", "slice", "albedo", "fit", "cost"]

Source = Union[Brdf, SampleSet]
PathLike = Union[str, Any]


def lobe(
    sources: Union[Source, Sequence[Source]],
    theta_i: Sequence[float] = (30.0,),
    perpendicular: bool = False,
    quantity: str = "fr",
    radial: str = "linear",
    decades: float = 3.0,
    channels: str = "lum",
    steps: int = 361,
    tolerance: float = 2.0,
    title: Optional[str] = None,
    path: Optional[PathLike] = None,
    size: tuple[int, int] = (1200, 900),
) -> dict[str, Any]:
    """Polar lobes, one panel per ``theta_i`` (degrees): curves for BRDFs, points for sample sets
    within ``tolerance`` degrees of the panel's θi and the plane. ``quantity`` "fr" or "fr-cos",
    ``radial`` "linear" or "log" (``decades`` below the peak), ``channels`` "lum", "r", "g", "b"
    or "rgb". Returns ``{"title", "labels", "panels": [{"theta_i_deg", "series": [{"label",
    "plane", "channel", "measured", "theta_o_deg", "values"}]}]}``."""
    return _brdfkit.plot_lobe(
        sources, list(theta_i), perpendicular, quantity, radial, decades, channels, steps, tolerance, title, path, size
    )


def slice(
    brdf: Brdf,
    resolution: int = 90,
    phi_d: float = 90.0,
    channel: str = "lum",
    log: bool = True,
    decades: float = 5.0,
    title: Optional[str] = None,
    path: Optional[PathLike] = None,
    size: tuple[int, int] = (1200, 900),
) -> dict[str, Any]:
    """The (θh, θd) slice at ``phi_d`` degrees as a heat map: ``values`` (n, n) indexed
    ``[θd, θh]`` (0 below the horizon), ``theta_h_deg``, ``theta_d_deg``, ``below_horizon``,
    the colour ``range``."""
    return _brdfkit.plot_slice(brdf, resolution, phi_d, channel, log, decades, title, path, size)


def albedo(
    brdfs: Union[Brdf, Sequence[Brdf]],
    theta_o: Optional[Sequence[float]] = None,
    phi_o: float = 0.0,
    samples: int = 16384,
    channels: str = "lum",
    seed: int = 1,
    title: Optional[str] = None,
    path: Optional[PathLike] = None,
    size: tuple[int, int] = (1200, 900),
) -> dict[str, Any]:
    """Directional albedo against θo (degrees; default 0…89 and 89.9) by importance sampling:
    ``{"title", "samples", "curves": [{"label", "channel", "theta_o_deg", "albedo",
    "std_error"}]}``."""
    return _brdfkit.plot_albedo(
        brdfs, None if theta_o is None else list(theta_o), phi_o, samples, channels, seed, title, path, size
    )


def fit(
    fit: Union[Fit, Brdf],
    samples: SampleSet,
    theta_i: Optional[Sequence[float]] = None,
    channel: str = "lum",
    bins: int = 41,
    tolerance: float = 2.0,
    title: Optional[str] = None,
    path: Optional[PathLike] = None,
    size: tuple[int, int] = (1200, 900),
) -> dict[str, Any]:
    """A fit against its data: lobe panels (measured points, fitted curve) and the histogram of
    log10(f_fit / f_measured): ``{"title", "lobes", "residuals": {"edges", "counts", "median",
    "rms", "used", "skipped", "clipped"}}``."""
    return _brdfkit.plot_fit(
        fit, samples, None if theta_i is None else list(theta_i), channel, bins, tolerance, title, path, size
    )


def cost(
    rows: Union[PathLike, Sequence[dict[str, Any]]],
    x: str = "cheap_ns_per_eval",
    y: str = "max_rel_error",
    group: Optional[str] = "choice",
    title: Optional[str] = None,
    path: Optional[PathLike] = None,
    size: tuple[int, int] = (1200, 900),
) -> dict[str, Any]:
    """Error against time on log axes from rows of JSON (a list of dicts or a JSON file such
    as a bake sweep or ``brdfkit cost --json``): ``{"x", "y", "labels", "group", "groups",
    "dropped"}``."""
    return _brdfkit.plot_cost(rows, x, y, group, title, path, size)
