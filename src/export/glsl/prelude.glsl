// Frame (brdfkit ARCHITECTURE.md): N is the normal (+z), X the tangent (x), Y the
// bitangent (y). L = wi points toward the light, V = wo toward the viewer. BRDF returns
// f_r in 1/sr per RGB channel, without the cosine; 0 when L or V is below the horizon.
// Every helper is prefixed bk_ so that it cannot clash with BRDF Explorer's templates.

const float BK_PI = 3.14159265358979323846;

// A world-space direction in the local frame: (dot(w, X), dot(w, Y), dot(w, N)).
vec3 bk_local(vec3 w, vec3 N, vec3 X, vec3 Y)
{
    return vec3(dot(w, X), dot(w, Y), dot(w, N));
}
