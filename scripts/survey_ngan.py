#!/usr/bin/env python3
"""The numbers of the survey's comparison with Ngan et al. 2005, from a survey table.

    python3 scripts/survey_ngan.py docs/survey/results.jsonl            # print the tables
    python3 scripts/survey_ngan.py docs/survey/results.jsonl --write docs/survey/README.md

With --write, the text between the markers `<!-- survey_ngan.py begin -->` and
`<!-- survey_ngan.py end -->` in that file is replaced by the tables (written to a temporary
file beside it, then renamed). Only MERL materials whose every task is in the table and `ok`
count; a material still running is left out, so the tables grow with the survey.

Ngan, Durand, Matusik, "Experimental Analysis of BRDF Models", EGSR 2005, fit one lobe of
Ward, Ward-Duer, Blinn-Phong, Cook-Torrance, Lafortune, Ashikhmin-Shirley and He et al. (each
with a Lambertian term) to the 100 MERL materials under a cosine-weighted L2 error with
directions beyond 80° left out. The pairs below are the comparisons that study makes that this
survey can make with its own models.
"""
import argparse
import collections
import json
import math
import os
import statistics
import sys
import tempfile

BEGIN = "<!-- survey_ngan.py begin -->"
END = "<!-- survey_ngan.py end -->"

# Lobe families: where the specular lobe is centred.
HALF_VECTOR = ["blinn-phong", "ashikhmin-shirley", "ward", "beckmann", "ggx", "gaussian", "cook-torrance"]
MIRROR = ["phong", "lafortune"]
# Models with a Fresnel term (Schlick's, on f0) against the same lobe without one.
FRESNEL_PAIRS = [("cook-torrance", "beckmann")]
# The pair that differs only in the lobe's centre: same normalization idea, one exponent.
HALF_MIRROR_PAIRS = [("blinn-phong", "phong"), ("ashikhmin-shirley", "lafortune")]
# Closely related models and what differs between them: a pair 10× apart on a material is
# listed with it (the survey's check that a worse fit has a reason, not a bad start).
RELATED = [
    ("beckmann", "cook-torrance", "Schlick's Fresnel on f0 (and V-cavity instead of Smith G)"),
    ("ggx", "cook-torrance", "Schlick's Fresnel on f0 (and Beckmann D, V-cavity G)"),
    ("blinn-phong", "ashikhmin-shirley", "Schlick's Fresnel and the 1/((h·wi) max(cos θi, cos θo)) factor"),
    ("phong", "lafortune", "the lobe's axis: Lafortune's cz/cxy tilts it off the mirror direction"),
    ("blinn-phong", "phong", "the lobe's centre (half vector against mirror direction)"),
    ("phong", "blinn-phong", "the lobe's centre (mirror direction against half vector)"),
    ("gaussian", "beckmann", "D (Gaussian in θh against Beckmann) and G"),
    ("beckmann", "ggx", "D's tail (Beckmann against GGX)"),
    ("ggx", "beckmann", "D's tail (GGX against Beckmann)"),
    ("lambert", "oren-nayar", "Oren-Nayar's roughness σ"),
]

# (model, parameter, (min, median, max)) of Ngan et al.'s fits of the MERL materials: their
# Ward is Ward 1992 (here `ward` is the bounded-albedo form), their Beckmann m that of their
# Cook-Torrance (here `cook-torrance`, Beckmann D with Schlick's Fresnel).
NGAN_RANGES = [
    ("ward", "alpha", (0.0058, 0.068, 0.5)),
    ("cook-torrance", "m", (0.0051, 0.066, 0.94)),
    ("blinn-phong", "n", (1.45, 215, 121000)),
]


def load(path):
    rows = []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:
                # A run in progress may leave a partial last line; the survey drops it too.
                print(f"{path}:{n}: skipped an unreadable line", file=sys.stderr)
    return rows


def complete_merl(rows):
    """{loss: {material: {model: fit}}} for the MERL materials whose every task is ok."""
    tasks = collections.defaultdict(list)
    for r in rows:
        if "merl" in r["material"]:
            tasks[r["material"]].append(r)
    models = sorted({r["model"] for r in rows})
    losses = sorted({r["loss"] for r in rows})
    out = {loss: {} for loss in losses}
    for material, rs in tasks.items():
        if len(rs) != len(models) * len(losses) or any(r["status"] != "ok" for r in rs):
            continue
        name = material.split(":")[-1]
        for r in rs:
            out[r["loss"]].setdefault(name, {})[r["model"]] = r["fit"]
    return out, models


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def rel_error(fit):
    """The fit's relative RMS error over its samples, mean of the three channels."""
    return sum(fit["relative_error_rgb"]) / 3.0


def at_bound(fit):
    return bool(fit.get("at_bound"))


def tables(path):
    rows = load(path)
    by_loss, models = complete_merl(rows)
    out = []
    cos = by_loss.get("cosine", {})
    n = len(cos)
    out.append(
        f"MERL materials complete in the table: **{n}** of 100 "
        f"(each with {len(models)} models × {len(by_loss)} losses)."
    )
    if n == 0:
        return "\n".join(out) + "\n"
    for loss, mats in by_loss.items():
        out.append("")
        out.append(f"**Per model, {loss} loss, {len(mats)} MERL materials** "
                   "(rank 1 = lowest loss of the material; ratio = loss / the material's best)")
        out.append("")
        # The relative error is unweighted: a measure of the cosine fits; the log loss fits
        # samples out to the horizon, where it is dominated by grazing values.
        rel_col = loss == "cosine"
        out.append("| model | mean rank | median ratio | within 1.5× of best | times best |"
                   + (" median relative error |" if rel_col else "") + " shape at a bound |")
        out.append("|---|---:|---:|---:|---:|" + ("---:|" if rel_col else "") + "---:|")
        stats = []
        for m in models:
            ranks, ratios, rels, bound = [], [], [], 0
            for fits in mats.values():
                order = sorted(fits, key=lambda k: fits[k]["loss"])
                best = fits[order[0]]["loss"]
                ranks.append(order.index(m) + 1)
                ratios.append(fits[m]["loss"] / best if best > 0 else float("inf"))
                rels.append(rel_error(fits[m]))
                shape = [b for b in fits[m].get("at_bound") or [] if b.get("param") not in ("kd", "ks")]
                bound += bool(shape)
            stats.append((statistics.mean(ranks), m, ratios, rels, bound, ranks))
        for mean_rank, m, ratios, rels, bound, ranks in sorted(stats):
            within = sum(r <= 1.5 for r in ratios)
            rel = f" {median(rels):.3g} |" if rel_col else ""
            out.append(
                f"| {m} | {mean_rank:.2f} | {median(ratios):.3g} | {within} | "
                f"{sum(r == 1 for r in ranks)} |{rel} {bound} |"
            )

    # Half vector against mirror, per pair and per family.
    out.append("")
    out.append("**Half-vector lobes against mirror lobes** (cosine loss; ratio = half-vector loss / mirror loss)")
    out.append("")
    out.append("| pair | half-vector lower on | median ratio | lowest ratio | highest ratio |")
    out.append("|---|---:|---:|---:|---:|")
    for h, r in HALF_MIRROR_PAIRS + [("best half-vector", "best mirror")]:
        ratios = []
        for fits in cos.values():
            a = min(fits[k]["loss"] for k in HALF_VECTOR) if h.startswith("best") else fits[h]["loss"]
            b = min(fits[k]["loss"] for k in MIRROR) if r.startswith("best") else fits[r]["loss"]
            ratios.append(a / b)
        out.append(
            f"| {h} / {r} | {sum(x < 1 for x in ratios)} of {len(ratios)} | {median(ratios):.3g} | "
            f"{min(ratios):.3g} | {max(ratios):.3g} |"
        )

    out.append("")
    out.append("**A Fresnel term on the same lobe** (cosine loss; ratio = without / with)")
    out.append("")
    out.append("| without / with | with lower on | median ratio | highest ratio |")
    out.append("|---|---:|---:|---:|")
    for with_f, without in FRESNEL_PAIRS:
        ratios = [fits[without]["loss"] / fits[with_f]["loss"] for fits in cos.values()]
        out.append(
            f"| {without} / {with_f} | {sum(x > 1 for x in ratios)} of {len(ratios)} | "
            f"{median(ratios):.3g} | {max(ratios):.3g} |"
        )

    out.append("")
    out.append("**Closely related models 10× apart** (either loss; ratio = the first model's loss / the second's)")
    out.append("")
    out.append("| worse / better | what differs | materials (cosine) | materials (log) | largest ratio, where |")
    out.append("|---|---|---:|---:|---|")
    for worse, better, why in RELATED:
        count = {}
        largest = (0.0, "")
        for loss, mats in by_loss.items():
            count[loss] = 0
            for name, fits in mats.items():
                ratio = fits[worse]["loss"] / fits[better]["loss"]
                if ratio >= 10:
                    count[loss] += 1
                    largest = max(largest, (ratio, f"{name} ({loss})"))
        if largest[0] > 0:
            out.append(
                f"| {worse} / {better} | {why} | {count.get('cosine', 0)} | {count.get('log', 0)} | "
                f"{largest[0]:.3g}, {largest[1]} |"
            )

    # Fitted shape parameters against the ranges Ngan et al. report for the same materials.
    out.append("")
    out.append("**Fitted shape parameters** (cosine loss), against the ranges Ngan et al. 2005 "
               "report for their fits of the same materials")
    out.append("")
    out.append("| model: parameter | here: min | median | max | at a bound | Ngan et al.: min | median | max |")
    out.append("|---|---:|---:|---:|---:|---:|---:|---:|")
    for model, param, theirs in NGAN_RANGES:
        values, bound = [], 0
        for fits in cos.values():
            fit = fits[model]
            values.append(fit["params"][param])
            bound += any(b.get("param") == param for b in fit.get("at_bound") or [])
        out.append(
            f"| {model}: {param} | {min(values):.3g} | {median(values):.3g} | {max(values):.3g} | "
            f"{bound} | {theirs[0]:g} | {theirs[1]:g} | {theirs[2]:g} |"
        )

    # Where every model fails: the best fit's relative error per material.
    out.append("")
    out.append("**Where every model fails** (cosine loss): the materials whose best fit has the "
               "largest relative error `sqrt(Σ (f_model − f_data)² / Σ f_data²)` over the fitted "
               "samples (mean of R, G, B), and the best model there")
    out.append("")
    out.append("| material | best model | its relative error | lambert's |")
    out.append("|---|---|---:|---:|")
    worst = []
    for name, fits in cos.items():
        best = min(fits, key=lambda k: fits[k]["loss"])
        worst.append((rel_error(fits[best]), name, best, rel_error(fits["lambert"])))
    worst.sort(reverse=True)
    for e, name, best, lam in worst[:10]:
        out.append(f"| {name} | {best} | {e:.3g} | {lam:.3g} |")
    errs = sorted(w[0] for w in worst)
    out.append("")
    out.append(
        f"Over all {len(errs)}: the best fit's relative error has median {median(errs):.3g}, "
        f"{sum(e < 0.1 for e in errs)} materials below 0.1, {sum(e < 0.25 for e in errs)} below 0.25, "
        f"{sum(e >= 0.5 for e in errs)} at 0.5 or more."
    )
    return "\n".join(out) + "\n"


def write(target, text):
    with open(target, encoding="utf-8") as f:
        doc = f.read()
    if BEGIN not in doc or END not in doc:
        sys.exit(f"{target}: the markers {BEGIN} and {END} are missing")
    head, rest = doc.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    new = f"{head}{BEGIN}\n{text}{END}{tail}"
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(target)), suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(new)
    os.replace(tmp, target)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("table", help="a survey's results.jsonl")
    ap.add_argument("--write", metavar="FILE", help="replace the marked block of FILE")
    a = ap.parse_args()
    if not os.path.exists(a.table):
        sys.exit(f"{a.table}: no such file (expected a survey's results.jsonl)")
    text = tables(a.table)
    if a.write:
        write(a.write, text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
