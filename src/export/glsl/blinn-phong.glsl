// blinn-phong, exact normalization (src/model/blinn_phong.rs):
// f_r = kd/pi + ks C(n) max(0, dot(n, h))^n, h = normalize(wi + wo),
// C(n) = (n + 2)(n + 4) / (8 pi (2^(-n/2) + n)) (Giesen 2009: albedo ks at normal incidence).
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    vec3 s = wi + wo;
    float sxy2 = s.x * s.x + s.y * s.y;
    float len = sqrt(sxy2 + s.z * s.z);
    if (len <= 0.0) return kd * (1.0 / BK_PI);
    // 2^(-n/2) underflows to 0 for large n, which is the right limit.
    float C = (n + 2.0) * (n + 4.0) / (8.0 * BK_PI * (exp2(-0.5 * n) + n));
    // 1 - cos(theta_h) = sin^2 / (1 + cos) = |s x N|^2 / (|s| (|s| + s.z)), s = wi + wo
    // unnormalized: no 1 - (a float32 near 1) for pow to amplify.
    float lobe = C * bk_pow_1m(sxy2 / (len * (len + s.z)), n);
    return kd * (1.0 / BK_PI) + ks * lobe;
}
