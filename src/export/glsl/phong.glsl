// phong, modified and normalized (src/model/phong.rs):
// f_r = kd/pi + ks (n + 2)/(2 pi) max(0, dot(r, wo))^n, r = mirror(wi) = (-wi.x, -wi.y, wi.z).
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    float r_dot_wo = -wi.x * wo.x - wi.y * wo.y + wi.z * wo.z;
    // max(0, .) before pow: pow of a negative base is undefined.
    float lobe = (n + 2.0) / (2.0 * BK_PI) * pow(max(r_dot_wo, 0.0), n);
    return kd * (1.0 / BK_PI) + ks * lobe;
}
