// oren-nayar, qualitative (src/model/oren_nayar.rs):
// f_r = kd/pi (A + B max(0, s) / max(cos theta_i, cos theta_o)), s = dot(wi, wo) - cos theta_i cos theta_o,
// A = 1 - 0.5 sigma^2/(sigma^2 + 0.33), B = 0.45 sigma^2/(sigma^2 + 0.09).
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    float s2 = sigma * sigma;
    float A = 1.0 - 0.5 * s2 / (s2 + 0.33);
    float B = 0.45 * s2 / (s2 + 0.09);
    // s from the tangential components: no cancellation of dot(wi, wo) - cos theta_i cos theta_o.
    float s = wi.x * wo.x + wi.y * wo.y;
    float t = max(wi.z, wo.z);
    return kd * ((A + B * max(s, 0.0) / t) * (1.0 / BK_PI));
}
