// ashikhmin-shirley (2000; src/model/ashikhmin_shirley.rs): f_r = kd diffuse + ks spec,
// diffuse = 28/(23 pi) (1 - f0) (1 - (1 - cos theta_i/2)^5) (1 - (1 - cos theta_o/2)^5),
// spec = sqrt((nu+1)(nv+1))/(8 pi) dot(n, h)^(nu cos^2(phi_h) + nv sin^2(phi_h)) / (dot(h, wi) max(cos theta_i, cos theta_o)) F(dot(wi, h)),
// F(c) = f0 + (1 - f0)(1 - c)^5.

float bk_one_minus_pow5(float c)
{
    float m = 1.0 - 0.5 * clamp(c, 0.0, 1.0);
    float m2 = m * m;
    return 1.0 - m2 * m2 * m;
}

vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    vec3 wi = bk_local(L, N, X, Y);
    vec3 wo = bk_local(V, N, X, Y);
    if (wi.z <= 0.0 || wo.z <= 0.0) return vec3(0.0);
    vec3 diffuse = kd * (28.0 / (23.0 * BK_PI) * (1.0 - f0) * bk_one_minus_pow5(wi.z)
        * bk_one_minus_pow5(wo.z));
    vec3 s = wi + wo;
    float x2 = s.x * s.x;
    float y2 = s.y * s.y;
    float len = sqrt(x2 + y2 + s.z * s.z);
    if (len <= 0.0) return diffuse;
    // dot(h, wi) = dot(h, wo) = |wi + wo|/2 > 0.
    float h_dot_wi = 0.5 * len;
    // nu cos^2(phi_h) + nv sin^2(phi_h) as (nu hx^2 + nv hy^2)/(hx^2 + hy^2) (h = s/|s|): no
    // 1 - dot(n, h)^2 to cancel; at h = n, dot(n, h)^e = 1 for any e.
    float e = x2 + y2 > 0.0 ? (nu * x2 + nv * y2) / (x2 + y2) : nu;
    // dot(n, h)^e from 1 - cos(theta_h) = |s x N|^2 / (|s| (|s| + s.z)), as in blinn-phong.
    float lobe = bk_pow_1m((x2 + y2) / (len * (len + s.z)), e);
    float denom = max(h_dot_wi * max(wi.z, wo.z), 1e-30);
    float c = 1.0 - clamp(h_dot_wi, 0.0, 1.0);
    float c2 = c * c;
    float F = f0 + (1.0 - f0) * (c2 * c2 * c);
    float spec = sqrt((nu + 1.0) * (nv + 1.0)) / (8.0 * BK_PI) * lobe / denom * F;
    return diffuse + ks * spec;
}
