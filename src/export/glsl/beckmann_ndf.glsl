// Beckmann NDF of roughness m (src/microfacet.rs, Microfacet::d):
// D = exp(-tan^2(theta_h) / m^2) / (pi m^2 cos^4(theta_h)), with tan^2(theta_h) from the x, y components of the unit h.
float bk_beckmann_d(vec3 h, float m)
{
    if (h.z <= 0.0) return 0.0;
    float z2 = h.z * h.z;
    float sx = h.x / m;
    float sy = h.y / m;
    float e = exp(-(sx * sx + sy * sy) / z2);
    float denom = BK_PI * m * m * z2 * z2;
    return denom > 0.0 ? e / denom : 0.0;
}
