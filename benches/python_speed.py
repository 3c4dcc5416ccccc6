"""The Python module's speed against the CLI, side by side in one run (docs/python.md).

1. `Model.eval` on 4 194 304 random pairs from NumPy against `brdfkit bench` on the same
   pairs (written to a raw f64 file and read back by `bench --pairs-file`): best of
   `--repeat` for each, alternating. Target: the module within 1.25x of the CLI.
2. `brdfkit.fit` on the full MERL-scale table of docs/fitting.md (cook-torrance on the
   gold-metallic-paint MERL table written from its NBRDF network) against `brdfkit fit` on
   the same file, wall time including reading the file, alternating, best of `--fits`.
   Target: within 1.1x.

    .venv/bin/python benches/python_speed.py [--models ggx,beckmann] [--repeat 10] [--fits 3]

Needs the release binary (target/release/brdfkit, or BRDFKIT_BIN), the module installed
(`pip install ./python`) and, for part 2, BRDFKIT_SHARED_DATA (the NBRDF weights).
"""
import argparse
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import brdfkit

REPO = Path(__file__).resolve().parents[1]
BIN = Path(os.environ.get("BRDFKIT_BIN", REPO / "target" / "release" / "brdfkit"))
N = 1 << 22


def hemisphere(rng, n):
    z = rng.random(n)
    r = np.sqrt(1.0 - z * z)
    p = 2.0 * np.pi * rng.random(n)
    return np.stack([r * np.cos(p), r * np.sin(p), z], axis=1)


def run(*args):
    return subprocess.run([str(BIN), *map(str, args)], check=True, capture_output=True, text=True).stdout


def eval_speed(models, repeat, tmp):
    rng = np.random.default_rng(20261217)
    wi, wo = hemisphere(rng, N), hemisphere(rng, N)
    pairs_file = tmp / "pairs.f64"
    np.concatenate([wi, wo], axis=1).astype("<f8").tofile(pairs_file)
    rows = []
    for name in models:
        m = brdfkit.Model(name)
        py_best = py_out_best = cli_best = float("inf")
        buf = np.empty((N, 3))
        for _ in range(repeat):
            t0 = time.perf_counter()
            out = m.eval(wi, wo)
            py_best = min(py_best, time.perf_counter() - t0)
            # Into a reused array, as `bench` reuses its output buffer between repeats.
            t0 = time.perf_counter()
            m.eval(wi, wo, out=buf)
            py_out_best = min(py_out_best, time.perf_counter() - t0)
            cli = json.loads(run("bench", name, "--pairs-file", pairs_file, "--repeat", "1", "--json"))[0]
            cli_best = min(cli_best, cli["best_seconds"])
        rows.append({
            "model": name,
            "pairs": N,
            "module_seconds": py_best,
            "module_out_seconds": py_out_best,
            "cli_bench_seconds": cli_best,
            "ratio": py_best / cli_best,
            "ratio_out": py_out_best / cli_best,
            "checksum_equal": bool(abs(float(out.sum()) - cli["checksum"]) <= 1e-9 * abs(cli["checksum"])),
        })
    return rows


def fit_speed(fits, tmp):
    shared = os.environ.get("BRDFKIT_SHARED_DATA")
    weights = Path(shared) / "nbrdf" / "merl_nbrdf_weights.json" if shared else None
    if weights is None or not weights.exists():
        cands = sorted(Path(shared).glob("nbrdf/*")) if shared else []
        weights = cands[0] if cands else None
    if weights is None:
        print("fit: skipped (BRDFKIT_SHARED_DATA with nbrdf/ is not set)")
        return None
    table = tmp / "gold-metallic-paint.binary"
    run("convert", weights, table, "--material", "gold-metallic-paint")
    py_best = cli_best = float("inf")
    for _ in range(fits):
        t0 = time.perf_counter()
        run("fit", table, "--model", "cook-torrance", "--json")
        cli_best = min(cli_best, time.perf_counter() - t0)
        t0 = time.perf_counter()
        f = brdfkit.fit(table, model="cook-torrance")
        py_best = min(py_best, time.perf_counter() - t0)
    return {
        "table": "gold-metallic-paint (MERL, from its NBRDF network)",
        "samples": f.samples,
        "module_seconds": py_best,
        "cli_seconds": cli_best,
        "ratio": py_best / cli_best,
        "loss": f.loss,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", default="ggx,beckmann,lambert,cook-torrance")
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--fits", type=int, default=3)
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="brdfkit-pyspeed-") as d:
        tmp = Path(d)
        load = os.getloadavg()[0]
        evals = eval_speed(args.models.split(","), args.repeat, tmp)
        fit = fit_speed(args.fits, tmp)
    print(f"load average at start: {load:.2f}; {os.cpu_count()} CPUs")
    print("| model | pairs | brdfkit bench (s) | Model.eval, new array (s) | ratio | Model.eval, out= (s) | ratio | same checksum |")
    print("|---|---:|---:|---:|---:|---:|---:|---|")
    for r in evals:
        print(f"| {r['model']} | {r['pairs']} | {r['cli_bench_seconds']:.4f} | {r['module_seconds']:.4f} | {r['ratio']:.3f} "
              f"| {r['module_out_seconds']:.4f} | {r['ratio_out']:.3f} | {r['checksum_equal']} |")
    if fit:
        print(f"\nfit cook-torrance, {fit['samples']} samples: brdfkit.fit {fit['module_seconds']:.3f} s, "
              f"brdfkit fit {fit['cli_seconds']:.3f} s, ratio {fit['ratio']:.3f}")
    if args.json:
        args.json.write_text(json.dumps({"load": load, "eval": evals, "fit": fit}, indent=1) + "\n")


if __name__ == "__main__":
    main()
