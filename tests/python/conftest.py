"""Shared pieces of the cross-check suite: where the binary and the data are, how to run
`brdfkit`, random directions, the error metric, and the results file.

The suite never re-implements brdfkit: every brdfkit number comes from the Python module
(`import brdfkit`, built from python/ into the venv) or the release binary (`BRDFKIT_BIN`,
default target/release/brdfkit); test_module.py shows the two agree to the bit. Each check records (what, points, tolerance, measured max error) into
`BRDFKIT_XCHECK_JSON` (default out/cross-checks.json), the source of docs/cross-checks.md.

Measured data (Cornell, RGL-EPFL, spectral n,k tables) are not in the repository:
`BRDFKIT_SHARED_DATA` names their folder (measurements/README.md). A test that needs them
calls `shared_data(...)` (or takes its files from `data_glob`): without them it is skipped,
or failed when `CI=true` or `BRDFKIT_REQUIRE_DATA=1`, the same rule as tests/common/mod.rs.
Each data skip is appended to `BRDFKIT_SKIP_LOG` (one `python::NODEID<TAB>reason` line),
which scripts/test counts.
"""
import json
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("BRDFKIT_BIN", REPO / "target" / "release" / "brdfkit"))
_SHARED_VAR = os.environ.get("BRDFKIT_SHARED_DATA", "").strip()
SHARED = Path(_SHARED_VAR) if _SHARED_VAR else None
DATA_SKIP = "measured data missing: "
HINT = "point BRDFKIT_SHARED_DATA at the folder with cornell/, rgl/, nbrdf/, spectral/ (measurements/README.md)"
RESULTS = Path(os.environ.get("BRDFKIT_XCHECK_JSON", REPO / "out" / "cross-checks.json"))

_results = []


def pytest_sessionstart(session):
    if not BIN.is_file():
        pytest.exit(f"brdfkit binary not found at {BIN} (cargo build --release, or set BRDFKIT_BIN)", 2)


def data_required():
    """Why the measured data are required (CI=true or BRDFKIT_REQUIRE_DATA=1), or None."""
    asked = os.environ.get("BRDFKIT_REQUIRE_DATA", "").strip().lower()
    if asked not in ("", "0", "false", "no"):
        return "BRDFKIT_REQUIRE_DATA is set"
    if os.environ.get("CI", "").strip().lower() in ("true", "1"):
        return "CI is set"
    return None


def missing_data(needs, shared=None):
    """Why the data folder lacks something in `needs` (paths or glob patterns relative to
    it), or None when everything is there."""
    shared = SHARED if shared is None else shared
    if shared is None:
        return "BRDFKIT_SHARED_DATA is not set"
    if not shared.is_dir():
        return f"BRDFKIT_SHARED_DATA={shared} is not a folder"
    for n in needs:
        if not any(shared.glob(n)):
            return f"BRDFKIT_SHARED_DATA={shared} has no {n}"
    return None


def shared_data(*needs):
    """The data folder if it holds every `needs`; otherwise fails the test when the data are
    required, else skips it (the reason starts with DATA_SKIP, which the skip log counts)."""
    reason = missing_data(needs)
    if reason is None:
        return SHARED
    why = data_required()
    if why:
        pytest.fail(f"measured data required ({why}) but {reason}: {HINT}", pytrace=False)
    pytest.skip(f"{DATA_SKIP}{reason}; {HINT}")


def data_glob(folder, pattern):
    """The data files `folder/pattern` (sorted) for parametrizing; `[None]` when there are
    none, and the test then calls `shared_data(folder + "/" + pattern)`, which skips or fails."""
    if missing_data([f"{folder}/{pattern}"]) is not None:
        return [None]
    return sorted((SHARED / folder).glob(pattern))


def data_ids(paths):
    return [p.stem if p is not None else "no-data" for p in paths]


def pytest_runtest_logreport(report):
    """Appends every test skipped for missing data to BRDFKIT_SKIP_LOG (once per test)."""
    log = os.environ.get("BRDFKIT_SKIP_LOG")
    if not log or not report.skipped or report.when not in ("setup", "call"):
        return
    reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
    reason = reason.removeprefix("Skipped: ")
    if reason.startswith(DATA_SKIP):
        Path(log).parent.mkdir(parents=True, exist_ok=True)
        with open(log, "a") as f:
            f.write(f"python::{report.nodeid}\t{reason}\n")


def pytest_sessionfinish(session, exitstatus):
    if not _results:
        return
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    # Merge with an earlier partial run (e.g. one file re-run) keyed by check name.
    old = {}
    if RESULTS.exists():
        try:
            old = {r["check"]: r for r in json.loads(RESULTS.read_text())}
        except (ValueError, KeyError, TypeError):
            old = {}
    for r in _results:
        old[r["check"]] = r
    tmp = RESULTS.with_suffix(".tmp")
    tmp.write_text(json.dumps(sorted(old.values(), key=lambda r: r["check"]), indent=1) + "\n")
    tmp.replace(RESULTS)


def record(check, compared, points, tolerance, max_error, metric="relative", note=""):
    """Adds one row of the cross-check table and asserts the error is within tolerance."""
    _results.append({
        "check": check,
        "compared": compared,
        "points": int(points),
        "tolerance": float(tolerance),
        "max_error": float(max_error),
        "metric": metric,
        "note": note,
        "passed": bool(max_error <= tolerance),
    })
    assert max_error <= tolerance, f"{check}: max {metric} error {max_error:.3e} > tolerance {tolerance:.1e} ({compared})"


def brdfkit(*args, input=None, check=True):
    """Runs the binary; returns the CompletedProcess (text)."""
    r = subprocess.run([str(BIN), *map(str, args)], input=input, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"brdfkit {' '.join(map(str, args))} exited {r.returncode}: {r.stderr.strip()}")
    return r


def brdfkit_json(*args, input=None):
    return json.loads(brdfkit(*args, input=input).stdout)


def dirs_text(wi, wo):
    """A DIRS file (`brdfkit eval --help`): wi.x,wi.y,wi.z,wo.x,wo.y,wo.z per line."""
    rows = np.concatenate([wi, wo], axis=1)
    return "".join(",".join(repr(float(x)) for x in r) + "\n" for r in rows)


def eval_pairs_cli(args, wi, wo):
    """f_r (N x 3) of `brdfkit eval ARGS --dirs - --json` at the pairs (wi, wo: N x 3)."""
    out = brdfkit_json("eval", *args, "--dirs", "-", "--json", input=dirs_text(wi, wo))
    v = np.array(out["values"], dtype=np.float64)
    assert v.shape == (len(wi), 3), v.shape
    return v


def module_brdf(args):
    """The Python module's BRDF for `brdfkit eval`-style arguments: `MODEL [--variant V]
    [-p key=value]...`, `--fit FIT.json` or `--data FILE [--material NAME]`."""
    import brdfkit as bk

    args = [str(a) for a in args]
    name, variant, params, fit, data, material = None, None, {}, None, None, None
    i = 0
    while i < len(args):
        a = args[i]
        if a in ("-p", "--param"):
            k, v = args[i + 1].split("=", 1)
            params[k] = v
            i += 2
        elif a in ("--variant", "--fit", "--data", "--material"):
            value = args[i + 1]
            if a == "--variant":
                variant = value
            elif a == "--fit":
                fit = value
            elif a == "--data":
                data = value
            else:
                material = value
            i += 2
        else:
            name = a
            i += 1
    if data is not None:
        return bk.load(data, material=material)
    if fit is not None:
        m = bk.Model.from_fit(fit)
        return m.with_params(**params) if params else m
    return bk.Model(name, variant=variant, **params)


def eval_pairs(args, wi, wo):
    """f_r (N x 3) at the pairs (wi, wo: N x 3) through the Python module (`Brdf.eval`), for
    `brdfkit eval`-style arguments; test_module.py shows it equals `eval_pairs_cli` to the bit."""
    v = module_brdf(args).eval(wi, wo)
    assert v.shape == (len(wi), 3), v.shape
    return v


def hemisphere(rng, n, below=0.0):
    """n directions uniform on the upper hemisphere (a fraction `below` mirrored under it),
    rounded to float32 and renormalized in float64 so both sides see the same vectors."""
    z = rng.random(n)
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    p = 2.0 * np.pi * rng.random(n)
    w = np.stack([r * np.cos(p), r * np.sin(p), z], axis=1)
    if below:
        flip = rng.random(n) < below
        w[flip, 2] *= -1.0
    w = w.astype(np.float32).astype(np.float64)
    return w


def rel_error(ours, ref, floor):
    """max |ours − ref| / max(|ref|, floor): relative above `floor`, absolute (scaled by
    1/floor) below it, so values that both sides put near zero do not blow up the ratio."""
    ours = np.asarray(ours, dtype=np.float64)
    ref = np.asarray(ref, dtype=np.float64)
    den = np.maximum(np.abs(ref), floor)
    return float(np.max(np.abs(ours - ref) / den))


@pytest.fixture(scope="session")
def tmpdir_session():
    with tempfile.TemporaryDirectory(prefix="brdfkit-xcheck-") as d:
        yield Path(d)


@pytest.fixture(scope="session")
def registry():
    """`brdfkit list --json`: every model with its variants, parameters and choices."""
    return {m["model"]: m for m in brdfkit_json("list", "--json")}
