// heidrich-seidel, normalized (src/model/heidrich_seidel.rs), fibres along the tangent X:
// f_r = kd/pi + ks max(0, sin(wi,t) sin(wo,t) - cos(wi,t) cos(wo,t))^n / A(n),
// A(n) = 2 sqrt(pi) Gamma((n+3)/2) / Gamma(n/2 + 2).

// Gamma(y + 1/2) / Gamma(y) for y >= 1: shifted up to y >= 10 by Gamma(y+1/2)/Gamma(y) = y/(y+1/2) * Gamma(y+3/2)/Gamma(y+1),
// then the asymptotic series sqrt(y) (1 - 1/(8y) + 1/(128y^2) + 5/(1024y^3) - 21/(32768y^4))
// (relative error 1.5e-8 at y = 10). A difference of two lgamma values would cancel in
// float32 (lgamma(5000) ~ 3.8e4 against a difference of ~ 4).
float bk_gamma_half_ratio(float y)
{
    float p = 1.0;
    for (int k = 0; k < 16 && y < 10.0; k++) {
        p *= y / (y + 0.5);
        y += 1.0;
    }
    float iy = 1.0 / y;
    return p * sqrt(y) * (1.0 - iy * (1.0 / 8.0 - iy * (1.0 / 128.0 + iy * (5.0 / 1024.0
        - iy * (21.0 / 32768.0)))));
}

vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    // 1/A(n) with y = (n + 3)/2: A = 2 sqrt(pi) Gamma(y)/Gamma(y + 1/2).
    float inv_a = bk_gamma_half_ratio(0.5 * (n + 3.0)) / (2.0 * sqrt(BK_PI));
    // sin(w, t) = sqrt(1 - dot(w, t)^2) from a = wi.x, b = wo.x alone, as in Rust.
    float a = wi.x;
    float b = wo.x;
    float sin_i = sqrt(max((1.0 - a) * (1.0 + a), 0.0));
    float sin_o = sqrt(max((1.0 - b) * (1.0 + b), 0.0));
    // 1 - lobe, lobe = sin_i sin_o - a b, without cancellation: 2 (1 - lobe) =
    // (sin_i - sin_o)^2 + (a + b)^2 and sin_i - sin_o = (b - a)(b + a) / (sin_i + sin_o), so
    // 1 - lobe = (a + b)^2 / 2 (1 + ((b - a) / (sin_i + sin_o))^2); 0 at the peak b = -a.
    float q = sin_i + sin_o > 0.0 ? (b - a) / (sin_i + sin_o) : 0.0;
    float d = 0.5 * (a + b) * (a + b) * (1.0 + q * q);
    return kd * (1.0 / BK_PI) + ks * (inv_a * bk_pow_1m(d, n));
}
