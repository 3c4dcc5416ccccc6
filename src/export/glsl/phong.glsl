// phong, modified and normalized (src/model/phong.rs):
// f_r = kd/pi + ks (n + 2)/(2 pi) max(0, dot(r, wo))^n, r = mirror(wi) = (-wi.x, -wi.y, wi.z).
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    // 1 - dot(r, wo) = (|r - wo|^2 + (1 - |wi|^2) + (1 - |wo|^2)) / 2: the small quantity
    // from differences, not as 1 - (a float32 near 1); the length defects keep it the
    // Rust value at these very vectors (|r| = |wi|).
    vec3 q = vec3(-wi.x, -wi.y, wi.z) - wo;
    float d = 0.5 * (dot(q, q) + bk_unit_defect(wi) + bk_unit_defect(wo));
    float lobe = (n + 2.0) / (2.0 * BK_PI) * bk_pow_1m(d, n);
    return kd * (1.0 / BK_PI) + ks * lobe;
}
