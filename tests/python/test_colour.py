"""brdfkit's colour pipeline against colour-science 0.4.7, all within 1e-4 (absolute, on
values of order 1):

- every Cornell spectrum → XYZ (CIE 1931 2°, D65, 400–700 nm / 10 nm, white Y = 1) → linear
  sRGB (IEC 61966-2-1 matrix, no adaptation), from the Python module (`brdfkit.colour` and
  the Cornell reader's RGB through `brdfkit.load(...).samples()`);
- the spectral normal-incidence F0 of gold, silver, copper and aluminium: R(λ) from the n, k
  tables (the textbook ((n−1)² + k²)/((n+1)² + k²), the one formula written here) through
  colour-science, against `brdfkit probe conductor` (the CLI stays covered here), the
  compiled-in presets and the module's `brdfkit.colour.conductor`;
- the sRGB transfer functions (`brdfkit probe srgb` and `brdfkit.colour.srgb_encode`/`decode`,
  the 8-bit codes).
"""
import numpy as np
import pytest

import brdfkit
from conftest import brdfkit_json, data_glob, data_ids, record, shared_data

colour = pytest.importorskip("colour", reason="colour-science is in tests/python/requirements.txt")

TOL = 1e-4
SHAPE = colour.SpectralShape(400, 700, 10)
CMFS = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().align(SHAPE)
D65 = colour.SDS_ILLUMINANTS["D65"].copy().align(SHAPE)
SRGB = colour.RGB_COLOURSPACES["sRGB"]


def reference_xyz(spectra, wavelengths):
    """colour-science's XYZ of reflectance spectra (rows) on `wavelengths`, scaled to Y(white) = 1."""
    assert np.allclose(wavelengths, SHAPE.wavelengths), wavelengths
    return colour.msds_to_XYZ(np.asarray(spectra, dtype=float), CMFS, D65, method="Integration", shape=SHAPE) / 100.0


def reference_rgb(xyz):
    return colour.XYZ_to_RGB(xyz, SRGB, illuminant=None, chromatic_adaptation_transform=None, apply_cctf_encoding=False)


CORNELL = data_glob("cornell", "*.brdf")


@pytest.mark.parametrize("path", CORNELL, ids=data_ids(CORNELL))
def test_cornell_spectra_to_linear_srgb(path):
    if path is None:
        shared_data("cornell/*.brdf")
    samples = brdfkit.load(path).samples()
    wavelengths, spectra = samples.spectral
    ours_xyz = brdfkit.colour.spectrum_to_xyz(wavelengths, spectra)
    xyz = reference_xyz(spectra, wavelengths)
    rgb = reference_rgb(xyz)
    n = len(spectra)
    record(f"colour-science XYZ, Cornell {path.stem}", f"`brdfkit.colour.spectrum_to_xyz` of `{path.name}` vs colour.msds_to_XYZ (D65, 400–700/10)",
           n, TOL, float(np.max(np.abs(ours_xyz - xyz))), metric="absolute")
    record(f"colour-science linear sRGB, Cornell {path.stem}", f"Cornell reader's RGB of `{path.name}` (module) vs colour.XYZ_to_RGB (sRGB, no adaptation)",
           n, TOL, float(np.max(np.abs(samples.value - rgb))), metric="absolute")


def read_nk(path):
    """The tabulated n k rows of a refractiveindex.info file (λ µm, n, k)."""
    rows, inside = [], False
    for line in path.read_text().splitlines():
        if line.strip().startswith("data:"):
            inside = True
            continue
        if inside:
            parts = line.split()
            if len(parts) == 3:
                try:
                    rows.append([float(x) for x in parts])
                    continue
                except ValueError:
                    pass
            if rows:
                break
    return np.array(rows)


@pytest.mark.parametrize("metal", ["gold", "silver", "copper", "aluminium"])
def test_conductor_f0(metal):
    shared = shared_data("spectral/*_nk_*.yml")
    ours = brdfkit_json("probe", "conductor", metal, "--spectral-dir", shared / "spectral")
    nk = read_nk(shared / "spectral" / ours["file"].split("/")[-1])
    lam = np.array(ours["wavelengths_nm"]) * 1e-3
    n = np.interp(lam, nk[:, 0], nk[:, 1])
    k = np.interp(lam, nk[:, 0], nk[:, 2])
    refl = ((n - 1) ** 2 + k**2) / ((n + 1) ** 2 + k**2)
    f0 = reference_rgb(reference_xyz(refl[None, :], ours["wavelengths_nm"])[0])
    err_r = float(np.max(np.abs(np.array(ours["reflectance"]) - refl)))
    err_f0 = float(np.max(np.abs(np.array(ours["f0_linear_srgb"]) - f0)))
    err_preset = float(np.max(np.abs(np.array(ours["preset"]["f0"]) - f0)))
    err_module = float(np.max(np.abs(np.array(brdfkit.colour.conductor(shared / "spectral" / ours["file"].split("/")[-1])["f0"]) - f0)))
    err_preset = max(err_preset, err_module)
    record(f"colour-science conductor R(λ) {metal}", f"R(λ) at normal incidence from `{ours['file'].split('/')[-1]}` vs ((n−1)²+k²)/((n+1)²+k²)", len(lam), TOL, err_r, metric="absolute")
    record(f"colour-science conductor F0 {metal}", "F0 in linear sRGB (run time and compiled-in preset) vs colour-science", 3, TOL, max(err_f0, err_preset), metric="absolute")


def test_srgb_transfer_functions():
    ours = brdfkit_json("probe", "srgb", "--count", "4097")
    x = np.array(ours["x"])
    enc = colour.models.eotf_inverse_sRGB(x)
    dec = colour.models.eotf_sRGB(x)
    codes = np.round(enc * 255).astype(int)
    enc_err = max(float(np.max(np.abs(np.array(ours["encode"]) - enc))), float(np.max(np.abs(brdfkit.colour.srgb_encode(x) - enc))))
    dec_err = max(float(np.max(np.abs(np.array(ours["decode"]) - dec))), float(np.max(np.abs(brdfkit.colour.srgb_decode(x) - dec))))
    record("colour-science sRGB encode", "spectral::srgb_encode (CLI probe and module) vs colour.models.eotf_inverse_sRGB on [0, 1]", len(x), TOL, enc_err, metric="absolute")
    record("colour-science sRGB decode", "spectral::srgb_decode (CLI probe and module) vs colour.models.eotf_sRGB on [0, 1]", len(x), TOL, dec_err, metric="absolute")
    record("colour-science sRGB 8-bit codes", "srgb_encode_u8 vs round(255 eotf_inverse_sRGB) (code differences)", len(x), 0, float(np.max(np.abs(np.array(ours["encode_u8"]) - codes))), metric="absolute")
    dec8 = colour.models.eotf_sRGB(np.arange(256) / 255.0)
    record("colour-science sRGB 8-bit decode", "srgb_decode_u8 vs eotf_sRGB(code/255) on 0…255", 256, TOL, float(np.max(np.abs(np.array(ours["decode_u8"]) - dec8))), metric="absolute")


def test_the_colour_check_catches_a_wrong_conversion():
    """An Illuminant E conversion is not the D65 one the reference uses: the check fails."""
    shared_data("cornell/*.brdf")
    wavelengths, spectra = brdfkit.load(CORNELL[0]).samples().spectral
    xyz = reference_xyz(spectra, wavelengths)
    assert np.max(np.abs(brdfkit.colour.spectrum_to_xyz(wavelengths, spectra, illuminant="E") - xyz)) > 10 * TOL
    assert np.max(np.abs(brdfkit.colour.spectrum_to_xyz(wavelengths, spectra) - xyz)) < TOL
