//! The vector path against the scalar `eval` (the reference), on every instruction-set path
//! this CPU runs, for every registered variant that has one.

use super::*;
use crate::check::finite::hard_pairs;
use crate::geometry::SplitMix64;
use crate::model::registry;
use crate::Brdf;

fn allowed(model: &str, v: f64, wi: DVec3, wo: DVec3) -> f64 {
    allowed_ulps(model, v, wi, wo)
}

fn test_pairs() -> Vec<[DVec3; 2]> {
    let mut rng = SplitMix64::new(17);
    let mut pairs: Vec<[DVec3; 2]> = (0..6000)
        .map(|_| [rng.next_hemisphere(), rng.next_hemisphere()])
        .collect();
    pairs.extend(hard_pairs());
    // An odd count: the padded tail runs on every path.
    pairs.push([DVec3::Z, DVec3::Z]);
    pairs
}

/// The parameter vectors a variant is tested at: the defaults, each shape parameter at its
/// minimum and its maximum (the rest at the defaults), and three random points.
fn param_sets(model: &dyn Brdf) -> Vec<Vec<f64>> {
    let specs = model.param_specs();
    let base = model.params();
    let mut sets = vec![base.clone()];
    let mut slot = 0;
    for s in &specs {
        if !s.linear {
            for v in [s.min, s.max] {
                let mut p = base.clone();
                p[slot..slot + s.width()].fill(v);
                sets.push(p);
            }
        }
        slot += s.width();
    }
    let mut rng = SplitMix64::new(3);
    for _ in 0..3 {
        let mut p = Vec::new();
        for s in &specs {
            let u = rng.next_f64();
            let v = match s.scale {
                crate::model::params::Scale::Log => (s.min.ln() + u * (s.max / s.min).ln()).exp(),
                _ => s.min + u * (s.max - s.min),
            }
            .clamp(s.min, s.max);
            p.extend(std::iter::repeat_n(v, s.width()));
        }
        sets.push(p);
    }
    sets
}

/// The levels to test: every one this CPU runs (the AVX-512 request is also made, and must
/// come out as the widest level the CPU has).
fn levels() -> Vec<Level> {
    Level::ALL
        .into_iter()
        .filter(|l| *l != Level::Scalar && *l <= Level::detected())
        .collect()
}

/// The worst `ulps / allowed` of the vector path at `level` against the scalar `eval`, and
/// the worst distance in ulp.
fn agreement(
    name: &str,
    simd_model: &dyn Brdf,
    reference: &dyn Brdf,
    level: Level,
    pairs: &[[DVec3; 2]],
) -> (f64, f64) {
    let soa = PairsSoa::<f64>::from_pairs(pairs);
    let mut out = RgbSoa::zeros(pairs.len());
    simd_model.eval_soa_at(level, &soa, &mut out);
    let (mut worst_ratio, mut worst_ulps) = (0.0f64, 0.0f64);
    for (i, [wi, wo]) in pairs.iter().enumerate() {
        let want = reference.eval(*wi, *wo).to_array();
        let got = out.get(i).to_array();
        for (g, w) in got.into_iter().zip(want) {
            let u = ulps(g, w);
            worst_ulps = worst_ulps.max(u);
            worst_ratio = worst_ratio.max(u / allowed(name, w, *wi, *wo));
        }
    }
    (worst_ratio, worst_ulps)
}

/// Every registered variant, and the choices whose lane code differs from the default's.
fn forms() -> Vec<(&'static str, Option<&'static str>, Box<dyn Brdf>)> {
    let mut v: Vec<_> = registry::all_variants()
        .into_iter()
        .map(|(n, var)| (n, var, registry::build_default(n, var).unwrap()))
        .collect();
    for (n, key, value) in [
        ("ggx", "g", "smith-separable"),
        ("ggx", "fresnel", "schlick"),
        ("beckmann", "g", "smith-separable"),
        ("beckmann", "g", "smith-rational"),
        ("beckmann", "g", "vcavity"),
        ("cook-torrance", "g", "smith"),
        ("cook-torrance", "g", "smith-separable"),
        ("cook-torrance", "fresnel", "none"),
    ] {
        let kv = [(key.to_string(), value.to_string())];
        v.push((n, Some(value), registry::build(n, None, &kv).unwrap()));
    }
    for g in ["vcavity", "smith", "smith-separable"] {
        let kv = [
            ("d".to_string(), "ggx".to_string()),
            ("g".to_string(), g.to_string()),
        ];
        v.push((
            "cook-torrance",
            Some(g),
            registry::build("cook-torrance", None, &kv).unwrap(),
        ));
    }
    for g in ["vcavity", "smith-rational"] {
        let kv = [("g".to_string(), g.to_string())];
        v.push((
            "beckmann",
            Some(g),
            registry::build("beckmann", Some("anisotropic"), &kv).unwrap(),
        ));
    }
    v
}

#[test]
fn every_vector_path_agrees_with_the_scalar_eval() {
    let pairs = test_pairs();
    let mut covered = 0;
    for (name, variant, mut model) in forms() {
        if !model.simd_path() {
            continue;
        }
        covered += 1;
        for params in param_sets(model.as_ref()) {
            model.set_params(&params).unwrap();
            for level in levels() {
                let (ratio, worst) = agreement(name, model.as_ref(), model.as_ref(), level, &pairs);
                println!("{name} {variant:?} {level:?} {params:?}: worst {worst:.1} ulp");
                assert!(
                    ratio <= 1.0,
                    "{name} {variant:?} at {level:?}, params {params:?}: {worst} ulp ({ratio} of the bound)"
                );
            }
        }
    }
    assert!(covered >= 10, "only {covered} variants have a vector path");
}

#[test]
fn eval_batch_runs_the_vector_path() {
    // eval_batch (array-of-structures pairs, transposed per chunk) gives the SoA path's
    // bits for every form with lanes, over more than one chunk (and a partial last one).
    let mut pairs = test_pairs();
    let mut rng = SplitMix64::new(23);
    pairs.extend((0..3000).map(|_| [rng.next_hemisphere(), rng.next_hemisphere()]));
    assert!(pairs.len() > BATCH_CHUNK && !pairs.len().is_multiple_of(AOS_CHUNK));
    let soa = PairsSoa::<f64>::from_pairs(&pairs);
    for (name, variant, model) in forms() {
        if !model.simd_path() {
            continue;
        }
        let mut want = RgbSoa::zeros(pairs.len());
        model.eval_batch_soa(&soa, &mut want);
        let mut got = vec![Rgb::splat(-1.0); pairs.len()];
        model.eval_batch(&pairs, &mut got);
        for (i, g) in got.iter().enumerate() {
            let w = want.get(i);
            let same = g
                .to_array()
                .iter()
                .zip(w.to_array())
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{name} {variant:?}: pair {i}: {g} vs {w}");
        }
    }
}

#[test]
fn the_agreement_check_catches_a_wrong_lobe() {
    // A parameter off by a relative 1e-12 is a lobe computed wrongly by far less than any
    // real mistake; the check must see it (4 ulp is 9e-16 relative).
    let pairs = test_pairs();
    for (name, key, value, other) in [
        ("ward", "alpha_x", 0.2, 0.2 * (1.0 + 1e-12)),
        ("oren-nayar", "sigma", 0.5, 0.5 * (1.0 + 1e-12)),
        ("phong", "n", 20.0, 20.0 * (1.0 + 1e-9)),
        ("beckmann", "m", 0.3, 0.3 * (1.0 + 1e-12)),
        ("cook-torrance", "m", 0.3, 0.3 * (1.0 + 1e-12)),
    ] {
        let build =
            |v: f64| registry::build(name, None, &[(key.to_string(), v.to_string())]).unwrap();
        let (good, bad) = (build(value), build(other));
        let (ratio, _) = agreement(
            name,
            good.as_ref(),
            good.as_ref(),
            Level::detected(),
            &pairs,
        );
        assert!(ratio <= 1.0, "{name}: {ratio}");
        let (ratio, worst) =
            agreement(name, bad.as_ref(), good.as_ref(), Level::detected(), &pairs);
        assert!(ratio > 1.0, "{name}: a wrong {key} passed ({worst} ulp)");
    }
}

#[test]
fn every_lane_width_gives_the_same_bits() {
    // No fused multiply-adds and the same operations per lane: 1, 2, 4 and 8 (16) lanes must
    // agree to the bit, in f64 and in f32.
    let pairs = test_pairs();
    let soa64 = PairsSoa::<f64>::from_pairs(&pairs);
    let soa32 = PairsSoa::<f32>::from_pairs(&pairs);
    for (name, variant) in registry::all_variants() {
        let model = registry::build_default(name, variant).unwrap();
        if !model.simd_path() {
            continue;
        }
        let one = |level: Level| {
            let mut a = RgbSoa::zeros(pairs.len());
            let mut b = RgbSoa::zeros(pairs.len());
            model.eval_soa_at(level, &soa64, &mut a);
            model.eval_f32_at(level, &soa32, &mut b);
            (a, b)
        };
        let base = one(Level::Baseline);
        for level in levels() {
            let got = one(level);
            let same64 = got
                .0
                .channels()
                .iter()
                .zip(base.0.channels())
                .all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()));
            let same32 = got
                .1
                .channels()
                .iter()
                .zip(base.1.channels())
                .all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()));
            assert!(
                same64 && same32,
                "{name} {variant:?}: {level:?} differs from baseline"
            );
        }
    }
}

#[test]
fn scalar_level_and_fallback_models_are_the_scalar_eval() {
    let pairs = test_pairs();
    let soa = PairsSoa::<f64>::from_pairs(&pairs);
    for (name, variant) in registry::all_variants() {
        let model = registry::build_default(name, variant).unwrap();
        let mut levels = vec![Level::Scalar];
        if !model.simd_path() {
            // A model without a lane form is the scalar eval at every level.
            levels.push(Level::detected());
        }
        for level in levels {
            let mut out = RgbSoa::zeros(pairs.len());
            model.eval_soa_at(level, &soa, &mut out);
            for (i, [wi, wo]) in pairs.iter().enumerate() {
                let want = model.eval(*wi, *wo);
                let got = out.get(i);
                assert!(
                    got == want || (got.is_nan() && want.is_nan()),
                    "{name} {variant:?} {level:?}: pair {i}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn f32_path_is_close_to_f64() {
    // Random pairs, default parameters: every value finite, and within 1e-5 relative (1e-5
    // per unit of |ln f| for the powers) where f is well inside f32's normal range.
    let mut rng = SplitMix64::new(8);
    let pairs: Vec<[DVec3; 2]> = (0..4000)
        .map(|_| [rng.next_hemisphere(), rng.next_hemisphere()])
        .collect();
    let soa = PairsSoa::<f32>::from_pairs(&pairs);
    for (name, variant) in registry::all_variants() {
        let model = registry::build_default(name, variant).unwrap();
        if !model.simd_path() {
            continue;
        }
        let mut out = RgbSoa::<f32>::zeros(pairs.len());
        model.eval_batch_f32(&soa, &mut out);
        for (i, p) in pairs.iter().enumerate() {
            let [wi, wo] = soa.pair(i);
            let want = model.eval(wi, wo).to_array();
            let got = out.get(i).to_array();
            for (g, w) in got.into_iter().zip(want) {
                assert!(g.is_finite(), "{name} {variant:?}: {p:?} gives {g}");
                if w.abs() > 1e-30 {
                    let rel = (g - w).abs() / w.abs();
                    let bound = 1e-5 * (1.0 + w.abs().ln().abs());
                    assert!(
                        rel <= bound,
                        "{name} {variant:?}: {p:?}: {g} vs {w} ({rel:e})"
                    );
                }
            }
        }
    }
}

#[test]
fn levels_parse_and_cap() {
    for l in Level::ALL {
        assert_eq!(Level::parse(l.name()).unwrap(), l);
        assert!(l.supported() <= Level::detected());
    }
    let err = Level::parse("sse9").unwrap_err().to_string();
    assert!(
        err.contains("BRDFKIT_SIMD") && err.contains("sse9") && err.contains("avx2"),
        "{err}"
    );
    // A wider request than the CPU has runs the widest it has, never instructions it lacks.
    assert_eq!(Level::Avx512.supported(), Level::detected());
}

#[test]
fn soa_shapes_are_checked() {
    let ok = PairsSoa::from_components(
        [vec![0.0], vec![0.0], vec![1.0]],
        [vec![0.0], vec![0.0], vec![1.0f64]],
    )
    .unwrap();
    assert_eq!(ok.len(), 1);
    assert_eq!(ok.pair(0), [DVec3::Z, DVec3::Z]);
    let err = PairsSoa::from_components(
        [vec![0.0], vec![0.0], vec![1.0]],
        [vec![0.0], vec![0.0, 1.0], vec![1.0f64]],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("differ in length"), "{err}");
}
