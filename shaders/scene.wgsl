// rollsim scene shader. World axes ISO 8855: x forward along the road, y left, z up.
//
// Built for CPU rasterisers (lavapipe), where every fragment instruction
// counts: lighting and fog are computed per vertex (the ground is a grid of
// cells small enough for that), colours leave the vertex stage gamma-encoded
// (sRGB) so a plain Unorm target needs no per-pixel conversion, and every
// fragment shader just returns its interpolated colour. The sky is a
// vertex-coloured dome drawn after the scene, so only visible sky is shaded.

struct Globals {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // xyz: unit vector towards the sun.
    sun_dir: vec4<f32>,
    // Gamma-encoded (sRGB) fog colour (the sky at the horizon).
    sky_horizon: vec4<f32>,
    // x: fog coefficient k, fog = 1 - exp2(-k d^2); y, z, w: unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

// True when the colour target is *Srgb: the hardware then encodes, so the
// fragment stage must hand it linear values.
override SRGB_TARGET: bool = false;

fn gamma_from_linear(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}

fn linear_from_gamma(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

fn target_colour(gamma: vec4<f32>) -> vec4<f32> {
    if (SRGB_TARGET) {
        return vec4<f32>(linear_from_gamma(gamma.rgb), gamma.a);
    }
    return gamma;
}

fn fog_factor(world: vec3<f32>) -> f32 {
    // 1 - exp(-(d/L)^2), with k = log2(e) / L^2.
    let d = world - g.camera_pos.xyz;
    return 1.0 - exp2(-g.params.x * dot(d, d));
}

// Lambert sun plus a sky/ground hemisphere, in linear light.
fn lit(albedo: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let sun = max(dot(n, g.sun_dir.xyz), 0.0);
    let hemi = mix(vec3<f32>(0.22, 0.22, 0.20), vec3<f32>(0.50, 0.55, 0.65), 0.5 + 0.5 * n.z);
    return albedo * (hemi + vec3<f32>(1.0, 0.96, 0.88) * (0.80 * sun));
}

// ---------------------------------------------------------------- meshes

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct InstanceIn {
    @location(3) m0: vec4<f32>,
    @location(4) m1: vec4<f32>,
    @location(5) m2: vec4<f32>,
    @location(6) m3: vec4<f32>,
    @location(7) scale: vec4<f32>,
    @location(8) tint: vec4<f32>,
};

struct Placed {
    world: vec3<f32>,
    normal: vec3<f32>,
    clip: vec4<f32>,
};

fn place(v: VertexIn, inst: InstanceIn) -> Placed {
    let model = mat4x4<f32>(inst.m0, inst.m1, inst.m2, inst.m3);
    let world = model * vec4<f32>(v.position * inst.scale.xyz, 1.0);
    // The model matrix is rigid, so scaling the normal by 1/scale first gives
    // the inverse-transpose of the whole transform.
    let n = normalize((model * vec4<f32>(v.normal / inst.scale.xyz, 0.0)).xyz);
    var p: Placed;
    p.world = world.xyz;
    p.normal = n;
    p.clip = g.view_proj * world;
    return p;
}

struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    // Lit, fogged, gamma-encoded colour.
    @location(0) color: vec4<f32>,
};

// Ground layers, decals and solid meshes: lighting and fog per vertex.
@vertex
fn vs_mesh(v: VertexIn, inst: InstanceIn) -> FlatOut {
    let p = place(v, inst);
    let albedo = v.color * inst.tint;
    let c = gamma_from_linear(lit(albedo.rgb, p.normal));
    var out: FlatOut;
    out.clip = p.clip;
    out.color = vec4<f32>(mix(c, g.sky_horizon.rgb, fog_factor(p.world)), albedo.a);
    return out;
}

@fragment
fn fs_flat(in: FlatOut) -> @location(0) vec4<f32> {
    return target_colour(in.color);
}

// The sky dome (and anything else unlit): vertex colours are already
// gamma-encoded and are passed through.
@vertex
fn vs_unlit(v: VertexIn, inst: InstanceIn) -> FlatOut {
    let p = place(v, inst);
    var out: FlatOut;
    out.clip = p.clip;
    out.color = v.color * inst.tint;
    return out;
}

// ---------------------------------------------------------------- HUD plates

struct PlateIn {
    // Left, top, right, bottom in NDC.
    @location(0) rect: vec4<f32>,
    // Gamma-encoded colour.
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_plate(@builtin(vertex_index) i: u32, p: PlateIn) -> FlatOut {
    // Two triangles: corners 0 1 2, 2 1 3 of (left|right) x (top|bottom).
    let corner = array<vec2<u32>, 6>(
        vec2<u32>(0u, 0u), vec2<u32>(0u, 1u), vec2<u32>(1u, 0u),
        vec2<u32>(1u, 0u), vec2<u32>(0u, 1u), vec2<u32>(1u, 1u),
    )[i];
    let x = select(p.rect.x, p.rect.z, corner.x == 1u);
    let y = select(p.rect.y, p.rect.w, corner.y == 1u);
    var out: FlatOut;
    out.clip = vec4<f32>(x, y, 0.0, 1.0);
    out.color = p.color;
    return out;
}
