// The GLSL subset the brdfs/ shaders use, in float32 C++: lets tests/brdf_files.rs run the
// shaders on the CPU and compare them with the Rust models. Every operation rounds to float
// as GLSL's highp float does; compile with -ffp-contract=off so no FMA hides a rounding.
#include <cmath>
#include <cstdio>

namespace glsl {

struct vec2 {
    float x, y;
    vec2(float a, float b) : x(a), y(b) {}
};

struct vec3 {
    float x, y, z;
    vec3() : x(0.0f), y(0.0f), z(0.0f) {}
    explicit vec3(float a) : x(a), y(a), z(a) {}
    vec3(float a, float b, float c) : x(a), y(b), z(c) {}
    vec2 xy() const { return vec2(x, y); }
    vec2 yz() const { return vec2(y, z); }
};

inline vec3 operator+(vec3 a, vec3 b) { return vec3(a.x + b.x, a.y + b.y, a.z + b.z); }
inline vec3 operator-(vec3 a, vec3 b) { return vec3(a.x - b.x, a.y - b.y, a.z - b.z); }
inline vec3 operator-(vec3 a) { return vec3(-a.x, -a.y, -a.z); }
inline vec3 operator*(vec3 a, vec3 b) { return vec3(a.x * b.x, a.y * b.y, a.z * b.z); }
inline vec3 operator*(vec3 a, float s) { return vec3(a.x * s, a.y * s, a.z * s); }
inline vec3 operator*(float s, vec3 a) { return a * s; }
inline vec3 operator/(vec3 a, float s) { return vec3(a.x / s, a.y / s, a.z / s); }

inline float dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float length(vec3 a) { return sqrtf(dot(a, a)); }
inline float length(vec2 a) { return sqrtf(a.x * a.x + a.y * a.y); }
inline float min(float a, float b) { return b < a ? b : a; }
inline float max(float a, float b) { return a < b ? b : a; }
inline float clamp(float x, float lo, float hi) { return min(max(x, lo), hi); }
inline float pow(float a, float b) { return powf(a, b); }
inline float exp(float a) { return expf(a); }
inline float exp2(float a) { return exp2f(a); }
inline float log(float a) { return logf(a); }
inline float sqrt(float a) { return sqrtf(a); }
inline float sin(float a) { return sinf(a); }
inline float cos(float a) { return cosf(a); }
inline float atan(float y, float x) { return atan2f(y, x); }
inline float abs(float a) { return fabsf(a); }

}  // namespace glsl
