#!/usr/bin/env python3
"""Batch f_r throughput of brdfkit against Mitsuba 3's `roughconductor` on the same pairs.

Run from the repository root after `cargo build --release`:

    .venv/bin/python benches/mitsuba_compare.py [--count N] [--rounds R]

Both sides evaluate the same 2^22 random direction pairs (written to a temporary raw f64 file
that `brdfkit bench --pairs-file` reads). The rounds alternate brdfkit and Mitsuba so that
load from elsewhere on a shared machine hits both alike; the best time of each is reported.
Mitsuba runs the `llvm_ad_rgb` variant (float32, JIT-vectorized; needs Debian's libllvm19);
brdfkit runs its batch path on rayon twice, in f64 (`bench`) and in f32 (`bench --f32`), so
the table has both columns and both ratios. The Mitsuba BSDF is configured to be the same function
(separable Smith G; for Beckmann Walter's rational G1), and the script checks the values agree.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def hemisphere(rng, n):
    u = rng.random((2, n))
    z = u[0]
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    p = 2.0 * np.pi * u[1]
    return np.stack([r * np.cos(p), r * np.sin(p), z])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=1 << 22)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--binary", default="target/release/brdfkit")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args()

    import drjit as dr
    import mitsuba as mi

    mi.set_variant("llvm_ad_rgb")
    rng = np.random.default_rng(2026)
    wi = hemisphere(rng, args.count)
    wo = hemisphere(rng, args.count)
    pairs = np.concatenate([wi, wo]).T.astype("<f8")  # N x 6
    tmp = tempfile.NamedTemporaryFile(suffix=".f64", delete=False)
    pairs.tofile(tmp.name)
    tmp.close()

    configs = [
        ("ggx", ["-p", "alpha=0.3", "-p", "g=smith-separable"], "ggx", 0.3),
        ("beckmann", ["-p", "m=0.3", "-p", "g=smith-rational"], "beckmann", 0.3),
    ]
    si = dr.zeros(mi.SurfaceInteraction3f)
    si.sh_frame = mi.Frame3f(mi.Vector3f(0, 0, 1))
    # Mitsuba's si.wi is the direction toward the viewer (our wo); its eval carries cos of the
    # second direction (our wi).
    si.wi = mi.Vector3f(wo)
    light = mi.Vector3f(wi)
    ctx = mi.BSDFContext()

    results = []
    for name, params, dist, alpha in configs:
        bsdf = mi.load_dict(
            {"type": "roughconductor", "distribution": dist, "alpha": alpha, "material": "none"}
        )
        ours, ours32, theirs = [], [], []
        for _ in range(args.rounds):
            runs = {}
            for flag, into in (([], ours), (["--f32"], ours32)):
                out = subprocess.run(
                    [args.binary, "bench", name, *params, "--pairs-file", tmp.name,
                     "--repeat", "5", "--json", *flag],
                    check=True, capture_output=True, text=True,
                ).stdout
                runs[bool(flag)] = json.loads(out)[0]
                into.append(runs[bool(flag)]["evals_per_second"])
            best = float("inf")
            for _ in range(6):
                t = time.perf_counter()
                v = bsdf.eval(ctx, si, light)
                dr.eval(v)
                dr.sync_thread()
                best = min(best, time.perf_counter() - t)
            theirs.append(args.count / best)
        # Same function? Compare the sums of f_r over all pairs (Mitsuba's value / cos θi).
        ours_sum, ours32_sum = runs[False]["checksum"], runs[True]["checksum"]
        v = np.array(bsdf.eval(ctx, si, light), dtype=np.float64)
        cos_i = wi[2]
        f = np.where(cos_i > 0, v / np.where(cos_i > 0, cos_i, 1.0), 0.0)
        theirs_sum = float(np.sum(f))
        results.append({
            "model": name,
            "mitsuba_plugin": f"roughconductor {dist} alpha={alpha}",
            "evals": args.count,
            "brdfkit_evals_per_second": max(ours),
            "brdfkit_f32_evals_per_second": max(ours32),
            "mitsuba_evals_per_second": max(theirs),
            "ratio_brdfkit_over_mitsuba": max(ours) / max(theirs),
            "ratio_brdfkit_f32_over_mitsuba": max(ours32) / max(theirs),
            "sum_f_brdfkit": ours_sum,
            "sum_f_brdfkit_f32": ours32_sum,
            "sum_f_mitsuba": theirs_sum,
            "sum_rel_diff": abs(ours_sum - theirs_sum) / abs(theirs_sum),
            "sum_rel_diff_f32": abs(ours32_sum - theirs_sum) / abs(theirs_sum),
            "load_average": open("/proc/loadavg").read().split()[:3],
        })
    os.unlink(tmp.name)
    print(f"{'model':<10} {'brdfkit f64/s':>14} {'brdfkit f32/s':>14} {'mitsuba/s':>12} "
          f"{'f64 ratio':>9} {'f32 ratio':>9} {'sum diff':>9} {'f32 diff':>9}  load")
    for r in results:
        print(f"{r['model']:<10} {r['brdfkit_evals_per_second']:>14.3e} {r['brdfkit_f32_evals_per_second']:>14.3e} "
              f"{r['mitsuba_evals_per_second']:>12.3e} {r['ratio_brdfkit_over_mitsuba']:>9.3f} "
              f"{r['ratio_brdfkit_f32_over_mitsuba']:>9.3f} {r['sum_rel_diff']:>9.1e} "
              f"{r['sum_rel_diff_f32']:>9.1e}  {' '.join(r['load_average'])}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
