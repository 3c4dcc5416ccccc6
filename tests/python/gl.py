"""A headless OpenGL 4.5 core context (moderngl, EGL, Mesa llvmpipe) and a compute-shader
runner: each invocation reads one input record from an SSBO and writes one vec4."""
import numpy as np

import moderngl

_ctx = None


def context():
    global _ctx
    if _ctx is None:
        _ctx = moderngl.create_standalone_context(backend="egl", require=450)
    return _ctx


def run_compute(source_body, inputs, in_floats, bindings=None):
    """Runs `source_body` (GLSL after `#version 450`, defining `vec4 compute_one(float v[IN])`)
    over `inputs` (N x in_floats float32); returns N x 4 float32. `bindings` maps uniform
    names to values (float, tuple, int/bool) or to a texture (bound at unit 0, 1, ...)."""
    ctx = context()
    inputs = np.ascontiguousarray(inputs, dtype=np.float32)
    n = len(inputs)
    src = f"""#version 450
layout(local_size_x = 64) in;
#define IN {in_floats}
layout(std430, binding = 0) readonly buffer Inputs {{ float data_in[]; }};
layout(std430, binding = 1) writeonly buffer Outputs {{ vec4 data_out[]; }};
uniform uint count;
{source_body}
void main() {{
    uint i = gl_GlobalInvocationID.x;
    if (i >= count) return;
    float v[IN];
    for (int k = 0; k < IN; ++k) v[k] = data_in[i * IN + k];
    data_out[i] = compute_one(v);
}}
"""
    prog = ctx.compute_shader(src)
    buf_in = ctx.buffer(inputs.tobytes())
    buf_out = ctx.buffer(reserve=n * 16)
    buf_in.bind_to_storage_buffer(0)
    buf_out.bind_to_storage_buffer(1)
    prog["count"] = n
    unit = 0
    for name, value in (bindings or {}).items():
        if name not in prog:
            continue  # optimized away
        if isinstance(value, moderngl.Texture):
            value.use(location=unit)
            prog[name] = unit
            unit += 1
        else:
            prog[name] = value
    prog.run(group_x=(n + 63) // 64)
    out = np.frombuffer(buf_out.read(), dtype=np.float32).reshape(n, 4).copy()
    for o in (buf_in, buf_out, prog):
        o.release()
    return out


def float_texture(width, height, channels, texels, linear=True):
    """A 32-bit float texture from row-major texels (row 0 first = the file's first row,
    uploaded in file order as brdfkit_lut.glsl asks), clamp-to-edge."""
    ctx = context()
    data = np.asarray(texels, dtype=np.float32).reshape(height, width, channels)
    tex = ctx.texture((width, height), channels, data.tobytes(), dtype="f4")
    tex.repeat_x = False
    tex.repeat_y = False
    f = moderngl.LINEAR if linear else moderngl.NEAREST
    tex.filter = (f, f)
    return tex
