// beckmann (src/model/beckmann.rs): f_r = kd/pi + ks D(h) G(wi, wo) / (4 cos theta_i cos theta_o), F = 1,
// Beckmann D of roughness m, exact Smith height-correlated G.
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
    return diffuse + ks * (bk_beckmann_d(h, m) * bk_beckmann_visibility(wi, wo, m));
}
