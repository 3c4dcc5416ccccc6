// x^n for x = 1 - d near 1, from d itself: exp(n log1p(-d)). pow(x, n) turns x's float32
// rounding (6e-8 near 1) into a relative error of n * 6e-8 (3.4e-4 at n = 5623); here the
// error is |n log1p(-d)| times d's relative error, which stays below 1e-5 wherever the
// value is a normal float32 (|n log1p(-d)| < 87).

// log(1 + x) for x in [-1, 1), relative error ~2e-7. GLSL's log is only accurate to 2^-21
// absolute on [0.5, 2], and on llvmpipe log(1 + x) is 250 % off at x = -3e-8, so Kahan's
// log(u) x / (u - 1), u = 1 + x, fails there (measured, docs/cross-checks.md). For x > -0.5
// the series log1p(x) = 2 atanh(t) = 2 t (1 + t^2/3 + ... + t^16/17), t = x / (2 + x),
// |t| < 1/3 (truncation 3e-10); below, u = 1 + x is exact and log has 3 ulp outside [0.5, 2].
float bk_log1p(float x)
{
    if (x <= -0.5) return log(1.0 + x);
    float t = x / (2.0 + x);
    float t2 = t * t;
    float s = 1.0 / 17.0;
    s = 1.0 / 15.0 + t2 * s;
    s = 1.0 / 13.0 + t2 * s;
    s = 1.0 / 11.0 + t2 * s;
    s = 1.0 / 9.0 + t2 * s;
    s = 1.0 / 7.0 + t2 * s;
    s = 1.0 / 5.0 + t2 * s;
    s = 1.0 / 3.0 + t2 * s;
    s = 1.0 + t2 * s;
    return 2.0 * t * s;
}

// (1 - d)^n for d > -1 (a base slightly above 1 from vectors a little longer than 1 is
// kept, as in Rust), n > 0; 0 once 1 - d <= 0 (the max(0, .) of the lobes).
float bk_pow_1m(float d, float n)
{
    if (d >= 1.0) return 0.0;
    return exp(n * bk_log1p(-d));
}

// 1 - |w|^2 of a float32 vector, exact to 1e-15: a float32 "unit" vector has length
// 1 +- 1.2e-7, which the lobes' large exponents would turn into n * 1.2e-7 (6e-3 at
// n = 1e5). The products of float32 values are exact in double (GLSL 4.00 and later).
float bk_unit_defect(vec3 w)
{
    double x = double(w.x);
    double y = double(w.y);
    double z = double(w.z);
    return float(double(1.0) - (x * x + y * y + z * z));
}
