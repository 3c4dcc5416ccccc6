// lafortune, one generalized cosine lobe (src/model/lafortune.rs):
// f_r = kd/pi + ks (n + 2)/(2 pi) max(0, cxy (wi.x wo.x + wi.y wo.y) + cz wi.z wo.z)^n.
//
// float32: with A = C wi = (cxy wi.x, cxy wi.y, cz wi.z) the base is dot(A, wo) =
// |A| |wo| cos(phi), phi the angle between A and wo; |A| is the lobe's peak over wo (1 only
// for |cxy| = cz = 1 and a unit wi). The shader sums log|A| = log1p(|A|^2 - 1)/2,
// log|wo| = log1p(-(1 - |wo|^2))/2 and log cos(phi) = log1p(-(1 - cos(phi))), each small
// argument computed without cancellation, so the lobe's relative error is about
// |n log(base)| times a few 1e-7 (brdfs/README.md).
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    vec3 A = vec3(cxy * wi.x, cxy * wi.y, cz * wi.z);
    float len_a = length(A);
    float len_o = length(wo);
    if (len_a <= 0.0) return kd * (1.0 / BK_PI);
    // |A|^2 - 1 = (cxy^2 - 1)(x^2 + y^2) + (cz^2 - 1) z^2 - (1 - |wi|^2), c^2 - 1 = (|c| - 1)(|c| + 1).
    float a2m1 = (abs(cxy) - 1.0) * (abs(cxy) + 1.0) * (wi.x * wi.x + wi.y * wi.y)
        + (cz - 1.0) * (cz + 1.0) * wi.z * wi.z - bk_unit_defect(wi);
    // 1 - cos(phi) = (|A - wo|^2 - (|A| - |wo|)^2) / (2 |A| |wo|): differences, not 1 - (a float32 near 1).
    vec3 q = A - wo;
    float dl = len_a - len_o;
    float d = max(dot(q, q) - dl * dl, 0.0) / (2.0 * len_a * len_o);
    float lobe = 0.0;
    if (d < 1.0) {
        float log_base = 0.5 * (bk_log1p(max(a2m1, -1.0)) + bk_log1p(-bk_unit_defect(wo))) + bk_log1p(-d);
        lobe = (n + 2.0) / (2.0 * BK_PI) * exp(n * log_base);
    }
    return kd * (1.0 / BK_PI) + ks * lobe;
}
