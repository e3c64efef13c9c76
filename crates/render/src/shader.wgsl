// Armature's one shader: instanced meshes lit by punctual lights and a hemisphere ambient
// term with a small metallic-roughness BRDF (GGX specular, Lambert diffuse); one
// directional light may cast a shadow (a shadow map drawn by the same vertex shaders with
// SHADOW_PASS, no fragment stage).
//
// Light units: the π of the BRDF is folded into the light, so a directional light of
// intensity 1 on a white Lambert surface facing it gives white (as three.js does).

const MAX_LIGHTS: u32 = 16u;
const PI: f32 = 3.14159265;

struct Light {
    // xyz: world position (point, spot); w: range (0: infinite).
    position: vec4<f32>,
    // xyz: the direction the light travels (directional, spot); w: kind (0 dir, 1 point, 2 spot).
    direction: vec4<f32>,
    // rgb: colour × intensity.
    color: vec4<f32>,
    // x: spot angle scale, y: spot angle offset (KHR_lights_punctual).
    cone: vec4<f32>,
}

struct Frame {
    view_proj: mat4x4<f32>,
    // World to the shadow map's clip space (the shadow caster's orthographic view).
    shadow_view_proj: mat4x4<f32>,
    // xyz: camera position; w: 1 perspective, 0 orthographic.
    camera_pos: vec4<f32>,
    // xyz: the camera's viewing direction.
    camera_dir: vec4<f32>,
    // rgb: ambient light from above (hemisphere sky); w: number of lights.
    ambient: vec4<f32>,
    // rgb: ambient light from below (hemisphere ground); w: the shadow caster's light
    // index (-1: none).
    ground: vec4<f32>,
    // x: shading mode (0 lit, 1 normals); y: 1 to encode sRGB in the shader; z: 1 when
    // the shadow map holds this frame's shadow.
    options: vec4<f32>,
    // x: the shadow map's texel size in uv; y: depth bias; z: normal offset (world units).
    shadow: vec4<f32>,
    lights: array<Light, MAX_LIGHTS>,
}

// One node: the rows of its world matrix (3×4) and its normal matrix (inverse transpose).
struct Instance {
    world: mat3x4<f32>,
    normal: mat3x3<f32>,
}

struct Material {
    base_color: vec4<f32>,
    // rgb: emissive × strength.
    emissive: vec4<f32>,
    // x: metallic, y: roughness, z: alpha cutoff, w: 1 when unlit.
    params: vec4<f32>,
    // x: alpha mode (0 opaque, 1 mask, 2 blend), y: 1 when double-sided, z: occlusion strength.
    flags: vec4<f32>,
    // Per texture slot (base colour, metallic-roughness, occlusion, emissive): 1 when bound.
    textured: vec4<f32>,
    // The normal map (slot 4): x 1 when bound, y its scale.
    normal_map: vec4<f32>,
    // Per slot: the texture transform's first two rows, acting on (u, v, 1).
    uv: array<vec4<f32>, 10>,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> instances: array<Instance>;
@group(0) @binding(2) var shadow_map: texture_depth_2d;
@group(0) @binding(3) var shadow_sampler: sampler_comparison;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_texture: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;
@group(1) @binding(3) var mr_texture: texture_2d<f32>;
@group(1) @binding(4) var mr_sampler: sampler;
@group(1) @binding(5) var occlusion_texture: texture_2d<f32>;
@group(1) @binding(6) var occlusion_sampler: sampler;
@group(1) @binding(7) var emissive_texture: texture_2d<f32>;
@group(1) @binding(8) var emissive_sampler: sampler;
@group(1) @binding(9) var normal_texture: texture_2d<f32>;
@group(1) @binding(10) var normal_sampler: sampler;

fn slot_uv(slot: u32, uv: vec2<f32>) -> vec2<f32> {
    let p = vec3<f32>(uv, 1.0);
    return vec2<f32>(dot(material.uv[2u * slot].xyz, p), dot(material.uv[2u * slot + 1u].xyz, p));
}

// True for triangle pipelines; points and lines without normals are drawn unlit.
override TRIANGLES: bool = true;
// True for pipelines of alpha-masked materials: only they may discard fragments, so every
// other pipeline keeps early depth testing.
override ALPHA_MASK: bool = false;
// True for the shadow pass: positions go to the shadow caster's clip space.
override SHADOW_PASS: bool = false;

fn to_clip(world_pos: vec3<f32>) -> vec4<f32> {
    if SHADOW_PASS {
        return frame.shadow_view_proj * vec4<f32>(world_pos, 1.0);
    }
    return frame.view_proj * vec4<f32>(world_pos, 1.0);
}

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    @location(4) node: u32,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
    // xyz: the world-space tangent (zero: none); w: the bitangent sign, with the
    // transform's handedness folded in.
    @location(4) tangent: vec4<f32>,
}

// The sign of a 3×3 determinant from its rows or columns (1 for zero).
fn handedness(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> f32 {
    return select(1.0, -1.0, dot(a, cross(b, c)) < 0.0);
}

// A tangent (xyz, bitangent sign w) carried by the node's world matrix: the direction by
// the matrix itself (tangents are surface directions, as in the glTF sample viewer), the
// sign flipped where the matrix mirrors, since N·n × M·t then points the other way.
fn node_tangent(inst: Instance, t: vec4<f32>) -> vec4<f32> {
    let dir = vec4<f32>(t.xyz, 0.0) * inst.world;
    return vec4<f32>(dir, t.w * handedness(inst.world[0].xyz, inst.world[1].xyz, inst.world[2].xyz));
}

fn static_vertex(v: VertexIn) -> VertexOut {
    let inst = instances[v.node];
    let world_pos = vec4<f32>(v.position, 1.0) * inst.world;
    var out: VertexOut;
    out.clip = to_clip(world_pos);
    out.world_pos = world_pos;
    out.normal = inst.normal * v.normal;
    out.uv = v.uv;
    out.color = v.color;
    out.tangent = vec4<f32>(0.0);
    return out;
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    return static_vertex(v);
}

@vertex
fn vs_main_tangent(v: VertexIn, @location(5) tangent: vec4<f32>) -> VertexOut {
    var out = static_vertex(v);
    out.tangent = node_tangent(instances[v.node], tangent);
    return out;
}

// Deformed meshes (crate::deform): morph targets, then linear blend skinning.
// One record per deformed node; `node` of the vertex input indexes these records.
struct DeformRecord {
    // The node's dense index (its world and normal matrices, for unskinned primitives).
    node: u32,
    // Where the node's skin's joint matrices start in `joint_matrices`.
    joint_offset: u32,
    // 1 when the node has a skin.
    has_skin: u32,
    // Where the node's morph weights start in `morph_weights` (one per target).
    weight_offset: u32,
}

struct PrimitiveDeform {
    vertex_count: u32,
    target_count: u32,
    // 1 when the primitive has JOINTS_0/WEIGHTS_0.
    skinned: u32,
    // Entries of `morph_deltas` per vertex and target: 2, or 3 with tangent deltas.
    morph_stride: u32,
}

// Up to eight influences, weights already renormalised on upload (all zero: unskinned).
struct SkinVertex {
    joints0: vec4<u32>,
    weights0: vec4<f32>,
    joints1: vec4<u32>,
    weights1: vec4<f32>,
}

@group(2) @binding(0) var<storage, read> joint_matrices: array<mat4x4<f32>>;
@group(2) @binding(1) var<storage, read> morph_weights: array<f32>;
@group(2) @binding(2) var<storage, read> deform_records: array<DeformRecord>;
@group(3) @binding(0) var<uniform> prim_deform: PrimitiveDeform;
@group(3) @binding(1) var<storage, read> skin_vertices: array<SkinVertex>;
// Per vertex, per target: position delta, normal delta, tangent delta (xyz; the last only
// when morph_stride is 3).
@group(3) @binding(2) var<storage, read> morph_deltas: array<vec4<f32>>;

fn blend_joints(offset: u32, j: vec4<u32>, w: vec4<f32>) -> mat4x4<f32> {
    return joint_matrices[offset + j.x] * w.x + joint_matrices[offset + j.y] * w.y
        + joint_matrices[offset + j.z] * w.z + joint_matrices[offset + j.w] * w.w;
}

// Morphs, then skins one vertex (its tangent too when `t.xyz` is not zero), as
// armature_scenegraph::deform does on the CPU.
fn deformed_vertex(v: VertexIn, vi: u32, t0: vec4<f32>) -> VertexOut {
    let rec = deform_records[v.node];
    var p = v.position;
    var n = v.normal;
    var t = t0.xyz;
    let targets = prim_deform.target_count;
    let stride = prim_deform.morph_stride;
    for (var k = 0u; k < targets; k++) {
        let w = morph_weights[rec.weight_offset + k];
        let base = (vi * targets + k) * stride;
        p = p + w * morph_deltas[base].xyz;
        n = n + w * morph_deltas[base + 1u].xyz;
        if stride == 3u {
            t = t + w * morph_deltas[base + 2u].xyz;
        }
    }
    var world_pos: vec3<f32>;
    var normal: vec3<f32>;
    var tangent: vec4<f32>;
    if prim_deform.skinned == 1u && rec.has_skin == 1u {
        let s = skin_vertices[vi];
        let total = dot(s.weights0, vec4<f32>(1.0)) + dot(s.weights1, vec4<f32>(1.0));
        if total > 0.0 {
            // Skinned vertices land in world space; the node's own matrix is not used.
            let m = blend_joints(rec.joint_offset, s.joints0, s.weights0)
                + blend_joints(rec.joint_offset, s.joints1, s.weights1);
            world_pos = (m * vec4<f32>(p, 1.0)).xyz;
            let a = m[0].xyz;
            let b = m[1].xyz;
            let c = m[2].xyz;
            // (M⁻¹)ᵀ = cofactor / det: the cofactor matrix times the determinant's sign.
            let cof = mat3x3<f32>(cross(b, c), cross(c, a), cross(a, b));
            normal = cof * n * sign(dot(a, cross(b, c)));
            tangent = vec4<f32>((m * vec4<f32>(t, 0.0)).xyz, t0.w * handedness(a, b, c));
        } else {
            world_pos = p;
            normal = n;
            tangent = vec4<f32>(t, t0.w);
        }
    } else {
        let inst = instances[rec.node];
        world_pos = vec4<f32>(p, 1.0) * inst.world;
        normal = inst.normal * n;
        tangent = node_tangent(inst, vec4<f32>(t, t0.w));
    }
    var out: VertexOut;
    out.clip = to_clip(world_pos);
    out.world_pos = world_pos;
    out.normal = normal;
    out.uv = v.uv;
    out.color = v.color;
    out.tangent = tangent;
    return out;
}

@vertex
fn vs_deformed(v: VertexIn, @builtin(vertex_index) vi: u32) -> VertexOut {
    var out = deformed_vertex(v, vi, vec4<f32>(0.0));
    out.tangent = vec4<f32>(0.0);
    return out;
}

@vertex
fn vs_deformed_tangent(
    v: VertexIn,
    @builtin(vertex_index) vi: u32,
    @location(5) tangent: vec4<f32>,
) -> VertexOut {
    return deformed_vertex(v, vi, tangent);
}

fn srgb_encode(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

// Radiance reflected towards `v` from light arriving along `l` (both unit, pointing away
// from the surface), times π (see the header).
fn brdf(n: vec3<f32>, v: vec3<f32>, l: vec3<f32>, diffuse: vec3<f32>, f0: vec3<f32>, alpha: f32) -> vec3<f32> {
    let n_l = max(dot(n, l), 0.0);
    if n_l <= 0.0 {
        return vec3<f32>(0.0);
    }
    let h = normalize(l + v);
    let n_v = max(dot(n, v), 1e-4);
    let n_h = max(dot(n, h), 0.0);
    let v_h = max(dot(v, h), 0.0);
    let f = f0 + (vec3<f32>(1.0) - f0) * pow(1.0 - v_h, 5.0);
    let a2 = alpha * alpha;
    let d_denom = n_h * n_h * (a2 - 1.0) + 1.0;
    let d = a2 / (PI * d_denom * d_denom);
    let vis = 0.5 / (n_l * sqrt(n_v * n_v * (1.0 - a2) + a2) + n_v * sqrt(n_l * n_l * (1.0 - a2) + a2));
    let specular = f * d * vis;
    let diff = (vec3<f32>(1.0) - f) * diffuse / PI;
    return (diff + specular) * n_l * PI;
}

// How much of the shadow caster's light reaches `world_pos` (normal `n`): 1 lit, 0 in
// shadow; a 3×3 percentage-closer filter softens the edge. Outside the shadow map: lit.
fn shadow_visibility(world_pos: vec3<f32>, n: vec3<f32>) -> f32 {
    let p = frame.shadow_view_proj * vec4<f32>(world_pos + n * frame.shadow.z, 1.0);
    let ndc = p.xyz / p.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0 || ndc.z < 0.0 {
        return 1.0;
    }
    let depth = ndc.z - frame.shadow.y;
    var lit = 0.0;
    for (var y = -1; y <= 1; y++) {
        for (var x = -1; x <= 1; x++) {
            let o = vec2<f32>(f32(x), f32(y)) * frame.shadow.x;
            lit = lit + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + o, depth);
        }
    }
    return lit / 9.0;
}

// The normal `n` (unit, world space, front face) bent by a tangent-space normal map texel
// (`texel` in 0..1, `2 texel - 1` the normal, its x and y times `scale`), with the tangent
// frame made orthonormal about `n` (Gram-Schmidt) and the bitangent `sign(w) n × t`
// (glTF 2.0, 3.9.3). Without a usable tangent `n` is kept.
fn normal_mapped(n: vec3<f32>, tangent: vec4<f32>, texel: vec3<f32>, scale: f32) -> vec3<f32> {
    let t0 = tangent.xyz - n * dot(n, tangent.xyz);
    if dot(t0, t0) <= 1e-12 {
        return n;
    }
    let t = normalize(t0);
    let b = cross(n, t) * select(1.0, -1.0, tangent.w < 0.0);
    let m = (texel * 2.0 - vec3<f32>(1.0)) * vec3<f32>(scale, scale, 1.0);
    let mapped = t * m.x + b * m.y + n * m.z;
    if dot(mapped, mapped) <= 1e-12 {
        return n;
    }
    return normalize(mapped);
}

// The hemisphere ambient light arriving at a surface with world-space normal `n`.
fn hemisphere(n: vec3<f32>) -> vec3<f32> {
    return mix(frame.ground.rgb, frame.ambient.rgb, n.y * 0.5 + 0.5);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    // Derivatives and texture samples first, in uniform control flow (the material's
    // flags are uniform, so untextured slots cost nothing).
    let face = cross(dpdx(in.world_pos), dpdy(in.world_pos));
    var texel = vec4<f32>(1.0);
    var mr = vec4<f32>(1.0);
    var occlusion = vec4<f32>(1.0);
    var emissive_texel = vec4<f32>(1.0);
    if material.textured.x > 0.5 {
        texel = textureSample(base_texture, base_sampler, slot_uv(0u, in.uv));
    }
    if material.textured.y > 0.5 {
        mr = textureSample(mr_texture, mr_sampler, slot_uv(1u, in.uv));
    }
    if material.textured.z > 0.5 {
        occlusion = textureSample(occlusion_texture, occlusion_sampler, slot_uv(2u, in.uv));
    }
    if material.textured.w > 0.5 {
        emissive_texel = textureSample(emissive_texture, emissive_sampler, slot_uv(3u, in.uv));
    }
    var normal_texel = vec4<f32>(0.5, 0.5, 1.0, 1.0);
    if material.normal_map.x > 0.5 {
        normal_texel = textureSample(normal_texture, normal_sampler, slot_uv(4u, in.uv));
    }

    var base = material.base_color * in.color * texel;
    if ALPHA_MASK && base.a < material.params.z {
        discard;
    }
    let alpha = select(1.0, base.a, material.flags.x == 2.0);

    // The view direction: towards the eye, or against the view axis when orthographic.
    var v = -frame.camera_dir.xyz;
    if frame.camera_pos.w > 0.5 {
        v = normalize(frame.camera_pos.xyz - in.world_pos);
    }

    var n = in.normal;
    let has_normal = dot(n, n) > 1e-12;
    if has_normal {
        n = normalize(n);
        if material.normal_map.x > 0.5 {
            n = normal_mapped(n, in.tangent, normal_texel.xyz, material.normal_map.y);
        }
        // A double-sided material shows its back face with the normal turned around (the
        // whole tangent frame turns, as in the glTF sample viewer).
        if !front {
            n = -n;
        }
    } else if TRIANGLES {
        // No NORMAL attribute: the flat normal of the triangle, facing the viewer.
        n = normalize(face);
        if dot(n, v) < 0.0 {
            n = -n;
        }
    }
    let lit = has_normal || TRIANGLES;

    if frame.options.x == 1.0 {
        // Normals view: the world-space normal mapped to colour.
        var c = select(vec3<f32>(0.5), n * 0.5 + vec3<f32>(0.5), lit);
        if frame.options.y > 0.5 {
            c = srgb_encode(c);
        }
        return vec4<f32>(c, 1.0);
    }

    var color = base.rgb;
    if lit && material.params.w < 0.5 {
        var metallic = material.params.x;
        var roughness = material.params.y;
        if material.textured.y > 0.5 {
            roughness = roughness * mr.g;
            metallic = metallic * mr.b;
        }
        metallic = clamp(metallic, 0.0, 1.0);
        roughness = clamp(roughness, 0.045, 1.0);
        var ao = 1.0;
        if material.textured.z > 0.5 {
            ao = 1.0 + material.flags.z * (occlusion.r - 1.0);
        }
        let a = roughness * roughness;
        let diffuse = base.rgb * (1.0 - metallic);
        let f0 = mix(vec3<f32>(0.04), base.rgb, metallic);
        var sum = hemisphere(n) * (diffuse + f0 * (1.0 - 0.5 * roughness)) * ao;
        let count = min(u32(frame.ambient.w), MAX_LIGHTS);
        let caster = i32(frame.ground.w);
        for (var i = 0u; i < count; i++) {
            let light = frame.lights[i];
            let kind = light.direction.w;
            var l: vec3<f32>;
            var radiance = light.color.rgb;
            if kind == 0.0 {
                l = -light.direction.xyz;
            } else {
                let to_light = light.position.xyz - in.world_pos;
                let d2 = max(dot(to_light, to_light), 1e-8);
                l = to_light * inverseSqrt(d2);
                var falloff = 1.0 / d2;
                let range = light.position.w;
                if range > 0.0 {
                    let r = d2 / (range * range);
                    falloff = falloff * clamp(1.0 - r * r, 0.0, 1.0);
                }
                if kind == 2.0 {
                    let cd = dot(light.direction.xyz, -l);
                    let s = clamp(cd * light.cone.x + light.cone.y, 0.0, 1.0);
                    falloff = falloff * s * s;
                }
                radiance = radiance * falloff;
            }
            if frame.options.z > 0.5 && i32(i) == caster && dot(n, l) > 0.0 {
                radiance = radiance * shadow_visibility(in.world_pos, n);
            }
            sum = sum + brdf(n, v, l, diffuse, f0, a) * radiance;
        }
        color = sum;
    }
    var emissive = material.emissive.rgb;
    if material.textured.w > 0.5 {
        emissive = emissive * emissive_texel.rgb;
    }
    color = color + emissive;
    color = clamp(color, vec3<f32>(0.0), vec3<f32>(1.0));
    if frame.options.y > 0.5 {
        color = srgb_encode(color);
    }
    return vec4<f32>(color, alpha);
}
