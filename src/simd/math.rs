//! `exp` and `ln` in plain branch-free arithmetic, f64 and f32, so that a loop or a lane
//! type over many values compiles to vector instructions (a call to the C library does
//! not). The f64 `exp` is [`crate::microfacet::fast_exp::exp`] (≤ 2 ulp); the rest is here.
//!
//! | function | method | error (tested) |
//! |---|---|---|
//! | [`ln`] (f64) | fdlibm/musl `log`: `x = 2^k m`, `m ∈ [√½, √2)`, `s = (m−1)/(m+1)`, degree-14 odd polynomial in `s` | ≤ 1 ulp against std |
//! X
//! | [`ln_f32`] | musl `logf` (degree-8 odd polynomial in `s`) | ≤ 1 ulp (f32) |
//!
//! Special values as the C library: `ln(0) = −∞`, `ln(x < 0) = NaN`, `ln(∞) = ∞`,
//! `ln(NaN) = NaN`; subnormal inputs are scaled into the normal range first. `exp_f32` sends
//! `x < −104` (and NaN) to 0 and clamps `x` above 88.72 (as the f64 one does above 709.78).
//!
//! Integer work is only what SSE2/AVX2 have for 64-bit lanes (add, subtract, logical shifts,
//! bit masks); integers become floats through the `1.5·2⁵²` (or `1.5·2²³`) shift, whose
//! mantissa carries them, never through a conversion instruction.

/// `1.5 · 2⁵²`: a small integer added to its bits is that integer in the mantissa.
const SHIFTER: f64 = 6_755_399_441_055_744.0;
/// `1.5 · 2²³`, the same for f32.
const SHIFTER_F32: f32 = 12_582_912.0;

/// `ln(x)` for f64 within 1 ulp, branch-free (selects only).
// The coefficients are musl's (fdlibm's) literals as published.
#[allow(clippy::excessive_precision)]
#[inline(always)]
#[must_use]
pub fn ln(x: f64) -> f64 {
    // musl's log.c (from fdlibm), with the subnormal and special cases as selects.
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
    const LG1: f64 = 6.666_666_666_666_735_13e-01;
    const LG2: f64 = 3.999_999_999_940_941_908e-01;
    const LG3: f64 = 2.857_142_874_366_239_149e-01;
    const LG4: f64 = 2.222_219_843_214_978_396e-01;
    const LG5: f64 = 1.818_357_216_161_805_012e-01;
    const LG6: f64 = 1.531_383_769_920_937_332e-01;
    const LG7: f64 = 1.479_819_860_511_658_591e-01;
    const TWO54: f64 = 18_014_398_509_481_984.0;
    let sub = x < f64::MIN_POSITIVE;
    let xs = if sub { x * TWO54 } else { x };
    let k_adj = if sub { -54.0 } else { 0.0 };
    // Move the mantissa's split point to √½ (the high word's 0x3fe6a09e), as musl does.
    let ix = xs
        .to_bits()
        .wrapping_add((0x3ff0_0000_u64 - 0x3fe6_a09e_u64) << 32);
    let biased = ix >> 52;
    let dk = (f64::from_bits(SHIFTER.to_bits() + (biased & 0x7ff)) - SHIFTER) - 1023.0 + k_adj;
    let m = f64::from_bits((ix & 0x000f_ffff_ffff_ffff) + (0x3fe6_a09e_u64 << 32));
    let f = m - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    let v = s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI;
    let v = if x == 0.0 { f64::NEG_INFINITY } else { v };
    let v = if x < 0.0 { f64::NAN } else { v };
    let v = if x == f64::INFINITY { f64::INFINITY } else { v };
    // NaN stays NaN (every comparison above is false for it).
    if x.is_nan() {
        x
    } else {
        v
    }
}

/// `exp(x)` for f32 within 1.5 ulp; `x < −104` and NaN give 0, `x > 88.72` is clamped.
#[allow(clippy::excessive_precision)]
#[inline(always)]
#[must_use]
pub fn exp_f32(x: f32) -> f32 {
    const LOG2_E: f32 = std::f32::consts::LOG2_E;
    // ln 2 split so that n · LN2_HI is exact for |n| < 2¹⁵.
    const LN2_HI: f32 = 0.693_359_375;
    const LN2_LO: f32 = -2.121_944_4e-4;
    const X_MIN: f32 = -104.0;
    const X_MAX: f32 = 88.72;
    let x = if x > X_MIN { x } else { X_MIN };
    let x = if x < X_MAX { x } else { X_MAX };
    let shifted = x * LOG2_E + SHIFTER_F32;
    let n_f = shifted - SHIFTER_F32;
    let r = (x - n_f * LN2_HI) - n_f * LN2_LO;
    // Taylor to degree 7 (r⁸/8! < 5.3e-9 at |r| ≤ ln 2 / 2).
    // Estrin's scheme, as the f64 form.
    let r2 = r * r;
    let p = (0.5 + r * (1.0 / 6.0))
        + (1.0 / 24.0 + r * (1.0 / 120.0)) * r2
        + (1.0 / 720.0 + r * (1.0 / 5040.0)) * (r2 * r2);
    let p = 1.0 + r + r2 * p;
    // 2ⁿ as 2^⌊n/2⌋ · 2^(n − ⌊n/2⌋) (each factor normal, one rounding into subnormals);
    // ⌊n/2⌋ = round(n/2 − ¼) with the same shift.
    let n1_f = (n_f * 0.5 - 0.25 + SHIFTER_F32) - SHIFTER_F32;
    p * pow2_f32(n1_f) * pow2_f32(n_f - n1_f)
}

/// `2^k` for an integer-valued `k ∈ [−126, 127]`, from its bits.
#[inline(always)]
fn pow2_f32(k: f32) -> f32 {
    let bits = (k + SHIFTER_F32).to_bits();
    let k_int = bits.wrapping_sub(SHIFTER_F32.to_bits());
    f32::from_bits(k_int.wrapping_add(127) << 23)
}

/// `ln(x)` for f32 within 1 ulp, branch-free (musl's logf).
// The coefficients are musl's literals as published.
#[allow(clippy::excessive_precision)]
#[inline(always)]
#[must_use]
pub fn ln_f32(x: f32) -> f32 {
    const LN2_HI: f32 = 6.931_381_2e-01;
    const LN2_LO: f32 = 9.058_000_6e-06;
    const LG1: f32 = 0.666_666_626_93;
    const LG2: f32 = 0.400_009_721_52;
    const LG3: f32 = 0.284_987_866_88;
    const LG4: f32 = 0.242_790_788_41;
    const TWO25: f32 = 33_554_432.0;
    let sub = x < f32::MIN_POSITIVE;
    let xs = if sub { x * TWO25 } else { x };
    let k_adj = if sub { -25.0 } else { 0.0 };
    let ix = xs.to_bits().wrapping_add(0x3f80_0000 - 0x3f35_04f3);
    let biased = (ix >> 23) & 0xff;
    let dk = (f32::from_bits(SHIFTER_F32.to_bits() + biased) - SHIFTER_F32) - 127.0 + k_adj;
    let m = f32::from_bits((ix & 0x007f_ffff) + 0x3f35_04f3);
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * LG4);
    let t2 = z * (LG1 + w * LG3);
    let r = t2 + t1;
    let hfsq = 0.5 * f * f;
    let v = s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI;
    let v = if x == 0.0 { f32::NEG_INFINITY } else { v };
    let v = if x < 0.0 { f32::NAN } else { v };
    let v = if x == f32::INFINITY { f32::INFINITY } else { v };
    if x.is_nan() {
        x
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::SplitMix64;

    fn ulps64(got: f64, want: f64) -> f64 {
        if got == want || (got.is_nan() && want.is_nan()) {
            return 0.0;
        }
        let b = want.abs().to_bits();
        let ulp = f64::from_bits(b + 1) - f64::from_bits(b);
        (got - want).abs() / ulp
    }

    fn ulps32(got: f32, want: f64) -> f64 {
        let w = want as f32;
        if got == w || (got.is_nan() && want.is_nan()) {
            return 0.0;
        }
        let b = w.abs().to_bits();
        let ulp = f64::from(f32::from_bits(b + 1) - f32::from_bits(b));
        (f64::from(got) - want).abs() / ulp
    }

    #[test]
    fn ln_within_one_ulp_of_std() {
        let mut rng = SplitMix64::new(5);
        let mut worst: f64 = 0.0;
        let near_one = (0..100_000).map(|i| 0.5 + i as f64 * 1e-5);
        let wide = (0..100_000).map(|i| 2f64.powf(-1074.0 + i as f64 * 2097.0 / 100_000.0));
        let random = (0..100_000).map(|_| rng.next_f64());
        for x in near_one.chain(wide).chain(random) {
            worst = worst.max(ulps64(ln(x), x.ln()));
        }
        println!("ln: worst {worst} ulp");
        assert!(worst <= 1.0, "worst {worst} ulp");
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(ln(0.0), f64::NEG_INFINITY);
        assert!(ln(-1.0).is_nan() && ln(f64::NAN).is_nan());
        assert_eq!(ln(f64::INFINITY), f64::INFINITY);
        assert_eq!(ln(5e-324), 5e-324f64.ln());
    }

    #[test]
    fn f32_forms_within_one_ulp() {
        let mut worst_exp: f64 = 0.0;
        let mut worst_ln: f64 = 0.0;
        for i in 0..=200_000 {
            let x = (-103.0 + i as f64 * (88.7 + 103.0) / 200_000.0) as f32;
            worst_exp = worst_exp.max(ulps32(exp_f32(x), f64::from(x).exp()));
        }
        for i in 0..200_000 {
            let x = 2f32.powf(-149.0 + i as f32 * 276.0 / 200_000.0);
            worst_ln = worst_ln.max(ulps32(ln_f32(x), f64::from(x).ln()));
        }
        println!("f32: exp {worst_exp} ulp, ln {worst_ln} ulp");
        // exp: the f32 rounding of the Taylor coefficients and of r adds to the truncation.
        assert!(
            worst_exp <= 1.5 && worst_ln <= 1.0,
            "{worst_exp} {worst_ln}"
        );
        assert_eq!(exp_f32(0.0), 1.0);
        assert_eq!(exp_f32(-200.0), 0.0);
        assert_eq!(exp_f32(f32::NAN), 0.0);
        assert_eq!(ln_f32(1.0), 0.0);
        assert_eq!(ln_f32(0.0), f32::NEG_INFINITY);
        assert!(ln_f32(-1.0).is_nan());
    }

    #[test]
    #[allow(clippy::excessive_precision)]
    fn the_check_catches_a_short_ln_polynomial() {
        // Dropping LG7 (the top term) is off by more than 1 ulp near m = √2: the bound above
        // would fail for it.
        let x = std::f64::consts::SQRT_2 * 0.999;
        let f = x - 1.0;
        let s = f / (2.0 + f);
        let (z, hfsq) = (s * s, 0.5 * f * f);
        let w = z * z;
        let t1 = w
            * (3.999_999_999_940_941_908e-01
                + w * (2.222_219_843_214_978_396e-01 + w * 1.531_383_769_920_937_332e-01));
        let t2 = z
            * (6.666_666_666_666_735_13e-01
                + w * (2.857_142_874_366_239_149e-01 + w * 1.818_357_216_161_805_012e-01));
        let short = s * (hfsq + t2 + t1) - hfsq + f;
        assert!(ulps64(short, x.ln()) > 1.0);
        assert!(ulps64(ln(x), x.ln()) <= 1.0);
    }
}
