//! Every registered model, variant and combination of discrete choices, at both ends of every
//! parameter range, over direction pairs whose cosines reach down to the smallest subnormal:
//! `eval`, `pdf`, the sampler's weights and `eval_batch` must be finite and non-negative, and
//! `eval_batch` must equal `eval` to the bit, or on the vector path (a model with a lane
//! form) within `simd::allowed_ulps`.
//!
//! The counts are printed per (model, variant) (`cargo test --test hard_cases -- --nocapture`).

use brdfkit::check::{shape_points, Grid};
use brdfkit::model::params::{pack, unpack};
use brdfkit::{registry, Brdf, Rgb};
use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// The cosines of the sweep: ordinary, grazing, subnormal (5e-324 is the smallest positive
/// double), zero and exactly one.
const COSINES: [f64; 11] = [
    1.0, 0.5, 1e-3, 1e-8, 1e-12, 1e-16, 1e-300, 1e-310, 5e-324, 0.0, -5e-324,
];

fn dir(c: f64, phi: f64) -> DVec3 {
    let s = (1.0 - c * c).max(0.0).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), c)
}

/// Directions: every cosine at azimuths exactly along ±x, +y and in between.
fn directions() -> Vec<DVec3> {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let mut v = Vec::new();
    for &c in &COSINES {
        let r = (1.0 - c * c).max(0.0).sqrt();
        for (cx, cy) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (s, -s)] {
            v.push(DVec3::new(r * cx, r * cy, c));
        }
        v.push(dir(c, 2.5));
    }
    v
}

/// Every pair of directions (so `wi = wo` too), the mirror pairs (`h = n` exactly) and the
/// opposite pairs `(x, y, z)`, `(−x, −y, z)` at the same cosine.
fn pairs() -> Vec<[DVec3; 2]> {
    let dirs = directions();
    let mut v = Vec::new();
    for &a in &dirs {
        for &b in &dirs {
            v.push([a, b]);
        }
        let mirror = DVec3::new(-a.x, -a.y, a.z);
        v.push([a, mirror]);
        v.push([mirror, a]);
    }
    v
}

/// Every combination of the model's discrete choices, as `key=value` lists.
fn choice_combinations(name: &str) -> Vec<Vec<(String, String)>> {
    let entry = registry::entry(name).unwrap();
    let mut combos: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for spec in (entry.choices)() {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                spec.options.iter().map(move |o| {
                    let mut c = c.clone();
                    c.push((spec.name.to_string(), o.to_string()));
                    c
                })
            })
            .collect();
    }
    combos
}

/// Copies of `model` at every extreme shape point, each with three albedo settings: `ks = 1,
/// kd = 0`, `kd = 1, ks = 0` and both at the top of their ranges.
fn configured(model: &dyn Brdf) -> Vec<(String, Box<dyn Brdf>)> {
    let specs = model.param_specs();
    let mut out = Vec::new();
    for shape in shape_points(model, Grid::Extremes, 2).unwrap() {
        for albedo in 0..3 {
            let mut values: Vec<Rgb> = unpack(model.info().name, &specs, &model.params()).unwrap();
            let mut shape_it = shape.iter();
            for (spec, v) in specs.iter().zip(values.iter_mut()) {
                *v = if spec.linear {
                    let on = match albedo {
                        0 => spec.name != "kd",
                        1 => spec.name == "kd",
                        _ => true,
                    };
                    Rgb::splat(match (on, albedo) {
                        (false, _) => 0.0,
                        (true, 2) => spec.max,
                        (true, _) => 1.0,
                    })
                } else {
                    *shape_it.next().unwrap()
                };
            }
            let mut m = model.clone_box();
            m.set_params(&pack(&specs, &values)).unwrap();
            let label = specs
                .iter()
                .zip(&values)
                .map(|(s, v)| format!("{}={:e}", s.name, v.x))
                .collect::<Vec<_>>()
                .join(" ");
            out.push((label, m));
        }
    }
    out
}

#[derive(Default, Clone)]
struct Counts {
    values: usize,
    eval_bad: usize,
    pdf_bad: usize,
    weight_bad: usize,
    batch_bad: usize,
    batch_differs: usize,
    first: String,
}

impl Counts {
    fn add(mut self, o: Counts) -> Counts {
        if self.first.is_empty() {
            self.first = o.first;
        }
        self.values += o.values;
        self.eval_bad += o.eval_bad;
        self.pdf_bad += o.pdf_bad;
        self.weight_bad += o.weight_bad;
        self.batch_bad += o.batch_bad;
        self.batch_differs += o.batch_differs;
        self
    }

    fn bad(&self) -> usize {
        self.eval_bad + self.pdf_bad + self.weight_bad + self.batch_bad + self.batch_differs
    }

    fn note(&mut self, what: impl FnOnce() -> String) {
        if self.first.is_empty() {
            self.first = what();
        }
    }
}

fn ok(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

fn ok3(f: Rgb) -> bool {
    ok(f.x) && ok(f.y) && ok(f.z)
}

fn scan(label: &str, m: &dyn Brdf, pairs: &[[DVec3; 2]], wos: &[DVec3]) -> Counts {
    let mut c = Counts::default();
    let mut batch = vec![Rgb::ZERO; pairs.len()];
    m.eval_batch(pairs, &mut batch);
    for (&[wi, wo], b) in pairs.iter().zip(&batch) {
        c.values += 1;
        let f = m.eval(wi, wo);
        let pdf = m.pdf(wi, wo);
        if !ok3(f) {
            c.eval_bad += 1;
            c.note(|| format!("f({wi:?}, {wo:?}) = {f} at {label}"));
        }
        if !ok(pdf) {
            c.pdf_bad += 1;
            c.note(|| format!("pdf({wi:?}, {wo:?}) = {pdf:e} at {label}"));
        }
        if !ok3(*b) {
            c.batch_bad += 1;
            c.note(|| format!("batch f({wi:?}, {wo:?}) = {b} at {label}"));
        }
        let vector = m.simd_path() && brdfkit::simd::level() != brdfkit::simd::Level::Scalar;
        let name = m.info().name;
        let same = |x: f64, y: f64| {
            x.to_bits() == y.to_bits()
                || (x.is_nan() && y.is_nan())
                || (vector
                    && brdfkit::simd::ulps(y, x) <= brdfkit::simd::allowed_ulps(name, x, wi, wo))
        };
        if !(same(f.x, b.x) && same(f.y, b.y) && same(f.z, b.z)) {
            c.batch_differs += 1;
            c.note(|| format!("batch {b} ≠ eval {f} at ({wi:?}, {wo:?}), {label}"));
        }
    }
    let edge = 1.0 - f64::EPSILON / 2.0;
    let us = [0.0, 1e-12, 0.5, edge];
    for &wo in wos {
        for uc in [0.0, 0.5, edge] {
            for &ux in &us {
                for &uy in &us {
                    let Some(s) = m.sample(wo, uc, DVec2::new(ux, uy)) else {
                        continue;
                    };
                    let f = m.eval(s.wi, wo);
                    let w = f * s.wi.z / s.pdf;
                    if !ok3(w) || !s.wi.is_finite() {
                        c.weight_bad += 1;
                        c.note(|| {
                            format!(
                                "sample wo = {wo:?} u = ({uc}, {ux}, {uy}): wi {:?}, pdf {:e}, weight {w} at {label}",
                                s.wi, s.pdf
                            )
                        });
                    }
                }
            }
        }
    }
    c
}

#[test]
fn every_model_choice_and_range_end_stays_finite_down_to_subnormal_cosines() {
    let pairs = pairs();
    let wos = directions();
    let mut targets = Vec::new();
    let mut refused = 0;
    for (name, variant) in registry::all_variants() {
        for combo in choice_combinations(name) {
            // Combinations the registry refuses (d=gaussian has no Smith Λ) are not models.
            match registry::build(name, variant, &combo) {
                Ok(_) => targets.push((name, variant, combo)),
                Err(_) => refused += 1,
            }
        }
    }
    println!(
        "{} configurations built, {refused} refused by the registry",
        targets.len()
    );
    let results: Vec<(String, Counts)> = targets
        .par_iter()
        .map(|(name, variant, combo)| {
            let model = registry::build(name, *variant, combo).unwrap();
            let what = format!(
                "{name} {} {}",
                variant.unwrap_or("default"),
                combo
                    .iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            let counts = configured(model.as_ref())
                .into_iter()
                .map(|(label, m)| scan(&format!("{what} {label}"), m.as_ref(), &pairs, &wos))
                .fold(Counts::default(), Counts::add);
            (what, counts)
        })
        .collect();
    let mut total = Counts::default();
    println!("model variant choices: values, bad eval, pdf, sample weight, batch, batch ≠ eval");
    for (what, c) in &results {
        println!(
            "{what}: {} values, {} {} {} {} {}",
            c.values, c.eval_bad, c.pdf_bad, c.weight_bad, c.batch_bad, c.batch_differs
        );
        if c.bad() > 0 {
            println!("  first: {}", c.first);
        }
        total = total.add(c.clone());
    }
    println!(
        "total: {} configurations, {} values, {} bad eval, {} bad pdf, {} bad weights, {} bad batch, {} batch ≠ eval",
        results.len(),
        total.values,
        total.eval_bad,
        total.pdf_bad,
        total.weight_bad,
        total.batch_bad,
        total.batch_differs
    );
    assert_eq!(total.bad(), 0, "first: {}", total.first);
}
