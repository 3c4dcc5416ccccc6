//! `exp(x)` in plain f64 arithmetic, so that a loop over many `x` vectorizes (a call to the
//! C library's `exp` does not), within 2 ulp of the correctly rounded value.
//!
//! Method (Cody & Waite; as musl and Cephes): `x = n ln 2 + r` with `n = round(x / ln 2)`
//! and `|r| ≤ ln 2 / 2`, `ln 2` split into a high part whose product with `n` is exact and a
//! low part; `exp(r)` by its Taylor polynomial of degree 13 (truncation `r¹⁴/14! < 5e-18`
//! relative); then `2ⁿ` built from its bits, in two factors `2^(n/2) 2^(n − n/2)` so that
//! results down to the subnormal range round once, as the C library's do.
//!
//! | input | result |
//! |---|---|
//! | `x < −800` (also −∞ and NaN) | `0` (the true value is below the smallest subnormal) |
//! | `−800 ≤ x ≤ 709.78` | `exp(x)`, ≤ 2 ulp (tested against std over the whole range) |
//! | `x > 709.78` | clamped to 709.78 (≈ 1.8e308): not used for large `x` here |
//!
//! No branch, no table, no integer/float conversion instruction beyond what SSE2 has (the
//! rounding uses the `1.5·2⁵²` shift, whose bits also carry `n`): every operation maps to a
//! vector instruction on SSE2, AVX2 and AVX-512 alike, and without fused multiply-adds the
//! result is bit-for-bit the same on all of them.

/// `1.5 · 2⁵²`: adding it rounds a double of magnitude below 2⁵¹ to an integer (ties to
/// even), which then sits in the low bits of the sum's mantissa.
const SHIFTER: f64 = 6_755_399_441_055_744.0;
const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// `ln 2` rounded to 32 significant bits (the low 21 bits of its mantissa are zero), so
/// `n · LN2_HI` is exact for `|n| < 2²¹`.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
/// `ln 2 − LN2_HI`.
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
const X_MIN: f64 = -800.0;
const X_MAX: f64 = 709.78;

/// `1/k!` for `k = 2 ..= 13` (the Taylor coefficients after `1 + r`).
const INV_FACT: [f64; 12] = [
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// `2^k` for an integer `k ∈ [−1022, 1023]` given as `i64`, from its bits (the tests'
/// short polynomial below).
#[cfg(test)]
fn pow2(k: i64) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// `exp(x)` within 2 ulp; see the module table for the range.
#[inline(always)]
#[must_use]
pub fn exp(x: f64) -> f64 {
    // Written as comparisons (select instructions), which also send NaN to X_MIN.
    let x = if x > X_MIN { x } else { X_MIN };
    let x = if x < X_MAX { x } else { X_MAX };
    let shifted = x * LOG2_E + SHIFTER;
    let n_f = shifted - SHIFTER;
    let r = (x - n_f * LN2_HI) - n_f * LN2_LO;
    // Estrin's scheme (pairs, then powers r², r⁴, r⁸): a dependency chain of 7 operations
    // instead of Horner's 22, so a vector loop is not bound by the latency of one lane's
    // polynomial.
    let c = &INV_FACT;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let s0 = (c[0] + c[1] * r) + (c[2] + c[3] * r) * r2;
    let s1 = (c[4] + c[5] * r) + (c[6] + c[7] * r) * r2;
    let s2 = (c[8] + c[9] * r) + (c[10] + c[11] * r) * r2;
    let p = (s0 + s1 * r4) + s2 * r8;
    let p = 1.0 + r + r2 * p;
    // ⌊n/2⌋ = round(n/2 − ¼), by the same shift: no arithmetic shift of a 64-bit lane
    // (which AVX2 lacks) is needed.
    let n1_f = (n_f * 0.5 - 0.25 + SHIFTER) - SHIFTER;
    p * pow2_of(n1_f) * pow2_of(n_f - n1_f)
}

/// `2^k` for an integer-valued `k ∈ [−1022, 1023]` given as f64: the shift puts `k` in the
/// low mantissa bits, whose difference from the shift's bits is `k` (wrapping, as u64).
#[inline(always)]
fn pow2_of(k: f64) -> f64 {
    let k_int = (k + SHIFTER).to_bits().wrapping_sub(SHIFTER.to_bits());
    f64::from_bits(k_int.wrapping_add(1023) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::SplitMix64;

    /// Distance in units in the last place (of the reference), 0 when equal.
    fn ulps(got: f64, want: f64) -> f64 {
        if got == want {
            return 0.0;
        }
        let ulp = if want == 0.0 {
            f64::from_bits(1)
        } else {
            let b = want.abs().to_bits();
            f64::from_bits(b + 1) - f64::from_bits(b)
        };
        (got - want).abs() / ulp
    }

    #[test]
    fn within_two_ulp_of_std_everywhere() {
        let mut rng = SplitMix64::new(3);
        let mut worst: f64 = 0.0;
        let grid = (0..=200_000).map(|i| -760.0 + i as f64 * (760.0 + 709.7) / 200_000.0);
        let small = (0..=20_000).map(|i| -1.0 + i as f64 * 1e-4);
        let random = (0..200_000).map(|_| -50.0 * rng.next_f64());
        for x in grid.chain(small).chain(random) {
            let want = x.exp();
            worst = worst.max(ulps(exp(x), want));
        }
        println!("fast exp: worst error {worst} ulp");
        assert!(worst <= 2.0, "worst error {worst} ulp");
        // The edges of the table above.
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-801.0), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(f64::NAN), 0.0);
        assert!(exp(-745.0) > 0.0 && exp(-745.0) < 1e-323);
        assert!((exp(709.0) / 709f64.exp() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn the_check_catches_a_short_polynomial() {
        // Degree 11 instead of 13 (the top two Taylor terms dropped) is off by tens of ulp
        // at |r| = ln 2 / 2: the bound above would fail.
        let short = |x: f64| {
            let shifted = x * LOG2_E + SHIFTER;
            let n_f = shifted - SHIFTER;
            let n = shifted.to_bits() as i64 - SHIFTER.to_bits() as i64;
            let r = (x - n_f * LN2_HI) - n_f * LN2_LO;
            let mut p = INV_FACT[9];
            for c in INV_FACT[..9].iter().rev() {
                p = p * r + c;
            }
            (1.0 + r + r * r * p) * pow2(n)
        };
        let x = 0.5 * std::f64::consts::LN_2 - 1e-9;
        assert!(ulps(short(x), x.exp()) > 2.0);
        assert!(ulps(exp(x), x.exp()) <= 2.0);
    }
}
