// lafortune, one generalized cosine lobe (src/model/lafortune.rs):
// f_r = kd/pi + ks (n + 2)/(2 pi) max(0, cxy (wi.x wo.x + wi.y wo.y) + cz wi.z wo.z)^n.
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    float d = cxy * (wi.x * wo.x + wi.y * wo.y) + cz * wi.z * wo.z;
    float lobe = (n + 2.0) / (2.0 * BK_PI) * pow(max(d, 0.0), n);
    return kd * (1.0 / BK_PI) + ks * lobe;
}
