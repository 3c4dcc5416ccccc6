// The exact Beckmann Smith term (src/microfacet.rs, Microfacet::smith_projected_area), in
// float32. With rho = m |(w.x, w.y)| and a = cos theta / rho = cot theta / m,
// Lambda(w) = rho L(a) / cos theta, L(a) = exp(-a^2)/(2 sqrt(pi)) - a erfc(a)/2.

const float BK_FRAC_1_SQRT_PI = 0.56418958354775628;

// erfcx(a) = exp(a^2) erfc(a) for a >= 0: the Chebyshev fit of Press et al., Numerical
// Recipes (2nd ed., section 6.2, erfcc) without its exp(-a^2) factor. Relative error 1.0e-7 in
// exact arithmetic, 3.4e-7 evaluated in float32 (measured on [0, 6]).
float bk_erfcx(float a)
{
    float t = 1.0 / (1.0 + 0.5 * a);
    return t * exp(-1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418
        + t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587
        + t * (-0.82215223 + t * 0.17087277)))))))));
}

// rho L(a) = C(w) - cos theta, the excess of the Smith projected area over cos theta (>= 0).
// L(a) = exp(-a^2)/2 * (1/sqrt(pi) - a erfcx(a)): the exponential is factored out, so the
// difference is taken between two numbers near 1/sqrt(pi) instead of two that underflow together,
// and erfc(a) - 1 is never formed. For a > 6, L(a) < 1e-18: the excess is 0, as in Rust.
float bk_beckmann_excess(vec3 w, float m)
{
    float rho = m * length(w.xy);
    if (w.z * w.z > 36.0 * rho * rho) return 0.0;
    float a = w.z / rho;
    return rho * 0.5 * exp(-a * a) * (BK_FRAC_1_SQRT_PI - a * bk_erfcx(a));
}

// Height-correlated G / (4 cos theta_i cos theta_o) = 1 / (4 (cos theta_o C(wi) + cos theta_i C(wo) - cos theta_i cos theta_o)),
// written with the excesses so that nothing cancels.
float bk_beckmann_visibility(vec3 wi, vec3 wo, float m)
{
    float ei = bk_beckmann_excess(wi, m);
    float eo = bk_beckmann_excess(wo, m);
    return 0.25 / (wi.z * wo.z + wo.z * ei + wi.z * eo);
}
