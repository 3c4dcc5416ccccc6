// lambert (src/model/lambert.rs): f_r = kd / pi.
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    return kd * (1.0 / BK_PI);
}
