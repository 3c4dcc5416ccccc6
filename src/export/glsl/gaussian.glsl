// gaussian microfacet lobe (src/model/gaussian.rs, src/microfacet.rs):
// f_r = kd/pi + ks D(h) G(wi, wo, h) / (4 cos theta_i cos theta_o), F = 1,
// D = exp(-(theta_h/m)^2) / Z(m), Z(m) = 2 pi integral_0^{pi/2} exp(-theta^2/m^2) cos theta sin theta dtheta,
// G = V-cavity min(1, 2 hz wo.z/dot(wo, h), 2 hz wi.z/dot(wo, h)).

// 10-point Gauss-Legendre nodes and weights on [-1, 1] (positive half), as in Rust.
const float BK_GL10_X[5] = float[5](0.1488743389816312, 0.4333953941292472,
    0.6794095682990244, 0.8650633666889845, 0.9739065285171717);
const float BK_GL10_W[5] = float[5](0.2955242247147529, 0.2692667193099964,
    0.2190863625159820, 0.1494513491505806, 0.0666713443086881);

// Z(m) by the same rule as gaussian_norm in Rust: 16 panels of 10-point Gauss-Legendre on
// [0, min(pi/2, 10 m)] (beyond 10 m the integrand is below e^-100 of its peak).
float bk_gaussian_norm(float width)
{
    float upper = min(0.5 * BK_PI, 10.0 * width);
    float panel = upper / 16.0;
    float half_panel = 0.5 * panel;
    float inv_m2 = 1.0 / (width * width);
    float sum = 0.0;
    for (int p = 0; p < 16; p++) {
        float mid = (float(p) + 0.5) * panel;
        for (int k = 0; k < 5; k++) {
            float t0 = mid - half_panel * BK_GL10_X[k];
            float t1 = mid + half_panel * BK_GL10_X[k];
            // cos theta sin theta = sin(2 theta)/2.
            float f = exp(-t0 * t0 * inv_m2) * sin(2.0 * t0) + exp(-t1 * t1 * inv_m2) * sin(2.0 * t1);
            sum += BK_GL10_W[k] * half_panel * 0.5 * f;
        }
    }
    return 2.0 * BK_PI * sum;
}

// The angle atan2(rho, z) for rho, z >= 0, to a relative 3e-7. GLSL allows atan 4096 ulps
// and llvmpipe's is off by 2.1e-5 (measured), which exp(-(theta_h/m)^2) multiplies by
// 2 (theta_h/m)^2 (5e-4 at m = 0.0056). Two half-angle steps, tan(theta/2) = rho/(|(rho, z)| + z)
// and tan(theta/4) = t/(1 + sqrt(1 + t^2)), leave an argument below tan(pi/8) = 0.414 for the
// series atan(x) = x - x^3/3 + ... - x^19/19 (truncation 1e-9).
float bk_atan2_positive(float rho, float z)
{
    float t2 = rho / (sqrt(rho * rho + z * z) + z);
    float x = t2 / (1.0 + sqrt(1.0 + t2 * t2));
    float x2 = x * x;
    float s = -1.0 / 19.0;
    s = 1.0 / 17.0 + x2 * s;
    s = -1.0 / 15.0 + x2 * s;
    s = 1.0 / 13.0 + x2 * s;
    s = -1.0 / 11.0 + x2 * s;
    s = 1.0 / 9.0 + x2 * s;
    s = -1.0 / 7.0 + x2 * s;
    s = 1.0 / 5.0 + x2 * s;
    s = -1.0 / 3.0 + x2 * s;
    s = 1.0 + x2 * s;
    return 4.0 * x * s;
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
    // theta_h from atan2 keeps full precision at the pole (no acos); h.z > 0 here.
    float t = bk_atan2_positive(length(h.xy), h.z) / m;
    float D = exp(-t * t) / bk_gaussian_norm(m);
    return diffuse + ks * (D * bk_vcavity_visibility(wi, wo, h));
}
