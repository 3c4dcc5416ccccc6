"""Shared pieces of the cross-check suite: where the binary and the data are, how to run
`brdfkit`, random directions, the error metric, and the results file.

The suite never re-implements brdfkit: every brdfkit number comes from the release binary
(`BRDFKIT_BIN`, default target/release/brdfkit), mostly through `brdfkit eval --dirs` and
`brdfkit probe`. Each check records (what, points, tolerance, measured max error) into
`BRDFKIT_XCHECK_JSON` (default out/cross-checks.json), the source of docs/cross-checks.md.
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
SHARED = Path(os.environ.get("BRDFKIT_SHARED_DATA", REPO.parent / "shared" / "data"))
RESULTS = Path(os.environ.get("BRDFKIT_XCHECK_JSON", REPO / "out" / "cross-checks.json"))

_results = []


def pytest_sessionstart(session):
    if not BIN.is_file():
        pytest.exit(f"brdfkit binary not found at {BIN} (cargo build --release, or set BRDFKIT_BIN)", 2)
    if not SHARED.is_dir():
        pytest.exit(f"shared data not found at {SHARED} (set BRDFKIT_SHARED_DATA)", 2)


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


def eval_pairs(args, wi, wo):
    """f_r (N x 3) of `brdfkit eval ARGS --dirs - --json` at the pairs (wi, wo: N x 3)."""
    out = brdfkit_json("eval", *args, "--dirs", "-", "--json", input=dirs_text(wi, wo))
    v = np.array(out["values"], dtype=np.float64)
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
