// cook-torrance (src/model/cook_torrance.rs):
// f_r = kd/pi + ks D(h) F G / (4 cos theta_i cos theta_o), Beckmann D of roughness m, V-cavity G,
// Schlick F = f0 + (1 - f0)(1 - dot(wi, h))^5.
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    vec3 diffuse = kd * (1.0 / BK_PI);
    vec3 s = wi + wo;
    float len = length(s);
    if (len <= 0.0) return diffuse;
    vec3 h = s / len;
    // dot(wi, h) = dot(wo, h); their mean keeps F symmetric in floating point, as in Rust.
    float c = 1.0 - clamp(0.5 * (dot(wi, h) + dot(wo, h)), 0.0, 1.0);
    float c2 = c * c;
    float F = f0 + (1.0 - f0) * (c2 * c2 * c);
    return diffuse + ks * (F * bk_beckmann_d(h, m) * bk_vcavity_visibility(wi, wo, h));
}
