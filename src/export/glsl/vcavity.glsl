// V-cavity visibility G / (4 cos theta_i cos theta_o) of Cook & Torrance 1982 (src/microfacet.rs,
// Microfacet::visibility): min(1, 2 hz cos theta_o/dot(wo, h), 2 hz cos theta_i/dot(wo, h)) / (4 cos theta_i cos theta_o),
// term by term. dot(wi, h) = dot(wo, h); their mean keeps it symmetric in floating point.
float bk_vcavity_visibility(vec3 wi, vec3 wo, vec3 h)
{
    float d = 0.5 * (dot(wi, h) + dot(wo, h));
    float a = 0.25 / (wi.z * wo.z);
    float b = 0.5 * h.z / (wi.z * d);
    float c = 0.5 * h.z / (wo.z * d);
    return min(min(a, b), c);
}
