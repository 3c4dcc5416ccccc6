// ggx, anisotropic (src/model/ggx.rs, src/microfacet.rs):
// f_r = kd/pi + ks D(h) G(wi, wo) / (4 cos theta_i cos theta_o), F = 1,
// D = 1 / (pi alpha_x alpha_y ((hx/alpha_x)^2 + (hy/alpha_y)^2 + hz^2)^2), Smith height-correlated G with
// Lambda(w) = (-1 + sqrt(1 + ((wx alpha_x)^2 + (wy alpha_y)^2)/wz^2)) / 2.

// C(w) - cos theta = (sqrt(cos^2(theta) + rho^2) - cos theta)/2 = rho^2/(2 (sqrt(cos^2(theta) + rho^2) + cos theta)), the excess
// of the Smith projected area, without the cancellation at small rho.
float bk_ggx_excess(vec3 w)
{
    float ax = alpha_x * w.x;
    float ay = alpha_y * w.y;
    float rho2 = ax * ax + ay * ay;
    return 0.5 * rho2 / (sqrt(w.z * w.z + rho2) + w.z);
}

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
    float sx = h.x / alpha_x;
    float sy = h.y / alpha_y;
    float t = sx * sx + sy * sy + h.z * h.z;
    float D = 1.0 / (BK_PI * alpha_x * alpha_y * t * t);
    float vis = 0.25 / (wi.z * wo.z + wo.z * bk_ggx_excess(wi) + wi.z * bk_ggx_excess(wo));
    return diffuse + ks * (D * vis);
}
