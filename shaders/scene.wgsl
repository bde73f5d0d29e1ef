// rollsim scene shader: sky gradient (full-screen triangle) and lit, fogged meshes.
// World axes ISO 8855: x forward along the road, y left, z up.

struct Globals {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // xyz: unit vector towards the sun.
    sun_dir: vec4<f32>,
    sky_zenith: vec4<f32>,
    sky_horizon: vec4<f32>,
    // x: fog distance [m] (fog = 1 - exp(-(d/x)^2)), y: 1 = encode sRGB here
    // (target format is not *Srgb), z, w: unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

fn encode_output(linear: vec3<f32>) -> vec4<f32> {
    let c = clamp(linear, vec3<f32>(0.0), vec3<f32>(1.0));
    if (g.params.y > 0.5) {
        let lo = c * 12.92;
        let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
        return vec4<f32>(select(hi, lo, c <= vec3<f32>(0.0031308)), 1.0);
    }
    return vec4<f32>(c, 1.0);
}

// ---------------------------------------------------------------- sky

struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

@vertex
fn vs_sky(@builtin(vertex_index) i: u32) -> SkyOut {
    // One triangle covering the screen.
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    var out: SkyOut;
    out.clip = vec4<f32>(x, y, 0.0, 1.0);
    out.ndc = vec2<f32>(x, y);
    return out;
}

fn sky_colour(dir: vec3<f32>) -> vec3<f32> {
    let e = clamp(dir.z, 0.0, 1.0);
    let t = pow(e, 0.45);
    var c = mix(g.sky_horizon.rgb, g.sky_zenith.rgb, t);
    // A soft glow around the sun.
    let s = max(dot(dir, g.sun_dir.xyz), 0.0);
    c = c + vec3<f32>(1.0, 0.95, 0.8) * (0.25 * pow(s, 32.0) + 0.8 * pow(s, 800.0));
    return c;
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    let near = g.inv_view_proj * vec4<f32>(in.ndc, 0.0, 1.0);
    let far = g.inv_view_proj * vec4<f32>(in.ndc, 1.0, 1.0);
    let dir = normalize(far.xyz / far.w - near.xyz / near.w);
    return encode_output(sky_colour(dir));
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

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_mesh(v: VertexIn, inst: InstanceIn) -> MeshOut {
    let model = mat4x4<f32>(inst.m0, inst.m1, inst.m2, inst.m3);
    let world = model * vec4<f32>(v.position * inst.scale.xyz, 1.0);
    // The model matrix is rigid, so scaling the normal by 1/scale first gives
    // the inverse-transpose of the whole transform.
    let n = (model * vec4<f32>(v.normal / inst.scale.xyz, 0.0)).xyz;
    var out: MeshOut;
    out.clip = g.view_proj * world;
    out.world = world.xyz;
    out.normal = n;
    out.color = v.color * inst.tint;
    return out;
}

fn lit(albedo: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let sun = max(dot(n, g.sun_dir.xyz), 0.0);
    let hemi = mix(vec3<f32>(0.22, 0.22, 0.20), vec3<f32>(0.50, 0.55, 0.65), 0.5 + 0.5 * n.z);
    return albedo * (hemi + vec3<f32>(1.0, 0.96, 0.88) * (0.80 * sun));
}

@fragment
fn fs_mesh(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    var c = lit(in.color.rgb, n);
    let d = distance(in.world, g.camera_pos.xyz) / g.params.x;
    let fog = 1.0 - exp(-d * d);
    c = mix(c, g.sky_horizon.rgb, fog);
    let out = encode_output(c);
    return vec4<f32>(out.rgb, in.color.a);
}
