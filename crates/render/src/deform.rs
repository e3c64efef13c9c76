//! Skinned and morphed nodes on the GPU.
//!
//! A node is *deformed* when its mesh has morph targets, or it has a
//! [`SkinRef`] and a skinned primitive
//! ([`armature_scenegraph::deform::is_deformed`]). Deformed nodes are drawn by the
//! `vs_deformed` vertex shader, which does what [`armature_scenegraph::deform`] does on the
//! CPU: morph, then blend up to eight joint matrices. It reads three storage buffers
//! (bind group 2), shared by all deformed nodes:
//!
//! * **joint matrices** of every skin of the scene, one skin after the other
//!   ([`SkinPoses`] keeps them; a skin's range is uploaded only in frames in which its
//!   matrices were recomputed, that is when one of its joints moved);
//! * **morph weights**, one run per deformed node (uploaded when some weight changed);
//! * one **record** per deformed node: its dense index, where its skin's matrices and its
//!   weights start.
//!
//! and, per primitive (bind group 3, made once with the mesh upload): its counts, the
//! vertices' influences and the morph deltas. Draw groups of deformed nodes list record
//! indices instead of dense indices, so a mesh drawn by many deformed nodes is still one
//! instanced draw call, each instance with its own pose.
//!
//! **Winding.** Skinned vertices ignore the mesh node's world matrix, so its mirror flag
//! says nothing about them: a skinned node's triangles are wound by the sign of its
//! joint matrices' determinant ([`Handedness`](armature_scenegraph::skin::Handedness)),
//! and such nodes go into mirrored groups (clockwise front faces) when their joints
//! mirror. A skin whose joints disagree cannot be wound right everywhere: a warning names
//! it ([`FrameStats::warnings`](crate::FrameStats::warnings)). Unskinned primitives of
//! deformed nodes (morph only) follow the node's flag as static meshes do.

use std::collections::HashMap;

use armature_scenegraph::deform::is_deformed;
use armature_scenegraph::skin::SkinPoses;
use armature_scenegraph::{Mesh, MeshRef, MorphWeights, NodeId, Scene, SkinId, SkinRef};
use bytemuck::{Pod, Zeroable};
use glam::Mat4;

use crate::gpu_mesh::is_deformable;

/// One deformed node as `vs_deformed` reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct DeformRecord {
    /// The node's dense index.
    pub node: u32,
    /// The first joint matrix of the node's skin.
    pub joint_offset: u32,
    /// 1 when the node has a skin.
    pub has_skin: u32,
    /// The node's first morph weight.
    pub weight_offset: u32,
}

/// A storage buffer that grows by powers of two.
struct Storage {
    buffer: wgpu::Buffer,
    capacity: u64,
    label: &'static str,
}

impl Storage {
    fn new(device: &wgpu::Device, label: &'static str) -> Self {
        Storage {
            buffer: Self::create(device, 256, label),
            capacity: 256,
            label,
        }
    }

    fn create(device: &wgpu::Device, size: u64, label: &'static str) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Makes room for `bytes`; `true` when the buffer was recreated.
    fn ensure(&mut self, device: &wgpu::Device, bytes: u64) -> bool {
        if bytes <= self.capacity {
            return false;
        }
        self.capacity = bytes.next_power_of_two();
        self.buffer = Self::create(device, self.capacity, self.label);
        true
    }
}

/// The deformed nodes of the last regroup and their GPU buffers (see the
/// [module docs](self)).
pub struct Deformation {
    poses: SkinPoses,
    joint_offsets: HashMap<SkinId, u32>,
    records: Vec<DeformRecord>,
    /// Per record: the node and how many weights it has.
    record_nodes: Vec<(NodeId, u32)>,
    weights: Vec<f32>,
    scratch: Vec<f32>,
    matrix_scratch: Vec<[f32; 16]>,
    joints: Storage,
    weight_buffer: Storage,
    record_buffer: Storage,
    bind_group: Option<wgpu::BindGroup>,
    warnings: Vec<String>,
}

/// What a regroup needs to know of a deformed node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DeformedNode {
    /// Its record index (what its draw group lists).
    pub record: u32,
    /// Its triangles are wound clockwise.
    pub mirrored: bool,
}

impl Deformation {
    /// Empty buffers.
    pub fn new(device: &wgpu::Device) -> Self {
        Deformation {
            poses: SkinPoses::new(),
            joint_offsets: HashMap::new(),
            records: Vec::new(),
            record_nodes: Vec::new(),
            weights: Vec::new(),
            scratch: Vec::new(),
            matrix_scratch: Vec::new(),
            joints: Storage::new(device, "armature joint matrices"),
            weight_buffer: Storage::new(device, "armature morph weights"),
            record_buffer: Storage::new(device, "armature deform records"),
            bind_group: None,
            warnings: Vec::new(),
        }
    }

    /// Forgets everything (another scene).
    pub fn clear(&mut self) {
        self.poses.invalidate();
        self.joint_offsets.clear();
        self.records.clear();
        self.record_nodes.clear();
        self.weights.clear();
        self.warnings.clear();
    }

    /// Recomputes the joint matrices of skins whose joints moved; `true` when a skin's
    /// handedness changed or a skin was added (the draw groups must be rebuilt).
    pub fn update_poses(&mut self, scene: &Scene) -> bool {
        self.poses.update(scene).handedness_changed > 0
    }

    /// The bind group of the deformed pipelines (group 2), once [`Deformation::assign`] ran.
    pub fn bind_group(&self) -> Option<&wgpu::BindGroup> {
        self.bind_group.as_ref()
    }

    /// What the renderer cannot draw as the file means it, found at the last assign.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Assigns records to the deformed nodes of `scene`, lays out the joint matrices of
    /// every skin and uploads everything. Returns the deformed nodes.
    pub fn assign(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        scene: &Scene,
    ) -> HashMap<NodeId, DeformedNode> {
        let frame = scene.frame();
        self.joint_offsets.clear();
        self.warnings.clear();
        let mut joint_count = 0u32;
        for (id, skin) in scene.assets.skins.iter() {
            self.joint_offsets.insert(id, joint_count);
            joint_count += skin.joints.len() as u32;
            let missing = self.poses.missing_joints(id);
            let name = skin.name.as_deref().unwrap_or("(unnamed)");
            if missing > 0 {
                self.warnings.push(format!(
                    "skin {name}: {missing} joint(s) are not nodes of the scene any more; they are drawn at the origin"
                ));
            }
            if self.poses.handedness(id).mixed {
                self.warnings.push(format!(
                    "skin {name}: some joint matrices mirror and others do not; triangles blending both may be culled or lit from the wrong side"
                ));
            }
        }
        self.records.clear();
        self.record_nodes.clear();
        let mut out = HashMap::new();
        let mut weight_count = 0u32;
        for (id, mesh_ref) in scene.iter::<MeshRef>() {
            let Some(mesh) = scene.assets.meshes.get(mesh_ref.0) else {
                continue;
            };
            let Some(dense) = scene.frame().index_of(id) else {
                continue;
            };
            if !is_deformable(mesh) || !is_deformed(scene, id, mesh) {
                continue;
            }
            let skin = scene.get::<SkinRef>(id).ok().map(|s| s.0);
            let offset = skin.and_then(|s| self.joint_offsets.get(&s).copied());
            if let Some(s) = skin {
                self.check_joints(scene, s, mesh);
            }
            let skinned = offset.is_some() && mesh.primitives.iter().any(|p| p.is_skinned());
            let mirrored = match (skinned, skin) {
                (true, Some(s)) => self.poses.handedness(s).mirrored,
                _ => frame.is_mirrored(dense),
            };
            let targets = mesh.morph_target_count() as u32;
            let record = self.records.len() as u32;
            self.records.push(DeformRecord {
                node: dense as u32,
                joint_offset: offset.unwrap_or(0),
                has_skin: offset.is_some() as u32,
                weight_offset: weight_count,
            });
            self.record_nodes.push((id, targets));
            weight_count += targets;
            out.insert(id, DeformedNode { record, mirrored });
        }
        let bytes = |n: usize, each: usize| (n.max(1) * each) as u64;
        let mut recreated = self.bind_group.is_none();
        recreated |= self.joints.ensure(device, bytes(joint_count as usize, 64));
        recreated |= self
            .weight_buffer
            .ensure(device, bytes(weight_count as usize, 4));
        recreated |= self
            .record_buffer
            .ensure(device, bytes(self.records.len(), 16));
        if recreated {
            self.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("armature deform"),
                layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.joints.buffer.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: self.weight_buffer.buffer.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: self.record_buffer.buffer.as_entire_binding(),
                    },
                ],
            }));
        }
        if !self.records.is_empty() {
            queue.write_buffer(
                &self.record_buffer.buffer,
                0,
                bytemuck::cast_slice(&self.records),
            );
        }
        self.write_skins(scene, queue, |_, _| true);
        self.weights.clear();
        self.upload_weights(scene, queue);
        out
    }

    /// Warns when a primitive of `mesh` names a joint that `skin` does not have.
    fn check_joints(&mut self, scene: &Scene, skin: SkinId, mesh: &Mesh) {
        let Some(s) = scene.assets.skins.get(skin) else {
            self.warnings.push(format!(
                "mesh {}: its node's skin is not in the scene; drawn unskinned",
                mesh.name.as_deref().unwrap_or("(unnamed)")
            ));
            return;
        };
        let max = mesh
            .primitives
            .iter()
            .flat_map(|p| p.joints.iter().chain(&p.joints_1))
            .flatten()
            .copied()
            .max();
        if let Some(m) = max.filter(|&m| m as usize >= s.joints.len()) {
            self.warnings.push(format!(
                "mesh {}: a vertex names joint {m} but skin {} has {} joints; those influences are drawn with the skin's last joint",
                mesh.name.as_deref().unwrap_or("(unnamed)"),
                s.name.as_deref().unwrap_or("(unnamed)"),
                s.joints.len()
            ));
        }
    }

    /// Writes the joint matrices of the skins `changed` selects, one `write_buffer` per
    /// run of consecutive skins (skins are laid out in asset order), so a frame in which
    /// every skin moved is one upload.
    fn write_skins(
        &mut self,
        scene: &Scene,
        queue: &wgpu::Queue,
        changed: impl Fn(&SkinPoses, SkinId) -> bool,
    ) -> u64 {
        let buffer = &self.joints.buffer;
        let scratch = &mut self.matrix_scratch;
        let mut bytes = 0;
        let mut run_start: Option<u32> = None;
        scratch.clear();
        for id in scene.assets.skins.keys() {
            let (Some(&offset), Some(m)) = (self.joint_offsets.get(&id), self.poses.matrices(id))
            else {
                continue;
            };
            let contiguous =
                run_start.is_some_and(|s| s as usize + scratch.len() == offset as usize);
            if !changed(&self.poses, id) || !contiguous {
                bytes += flush_run(queue, buffer, scratch, &mut run_start);
            }
            if changed(&self.poses, id) {
                run_start.get_or_insert(offset);
                scratch.extend(m.iter().map(Mat4::to_cols_array));
            }
        }
        bytes + flush_run(queue, buffer, scratch, &mut run_start)
    }

    /// Uploads the joint matrices of skins recomputed by the last
    /// [`Deformation::update_poses`] and the morph weights when one changed; returns the
    /// bytes written.
    pub fn upload_changes(&mut self, scene: &Scene, queue: &wgpu::Queue) -> u64 {
        self.write_skins(scene, queue, |p, id| p.changed(id)) + self.upload_weights(scene, queue)
    }

    /// Gathers every deformed node's weights (its [`MorphWeights`], else its mesh's, else
    /// zeros; padded or cut to the mesh's target count) and uploads them if they changed.
    fn upload_weights(&mut self, scene: &Scene, queue: &wgpu::Queue) -> u64 {
        self.scratch.clear();
        for &(id, targets) in &self.record_nodes {
            let start = self.scratch.len();
            let own = scene.get::<MorphWeights>(id).ok().map(|w| w.as_slice());
            let mesh_weights = scene
                .get::<MeshRef>(id)
                .ok()
                .and_then(|m| scene.assets.meshes.get(m.0))
                .map(|m| m.weights.as_slice());
            let w = own.or(mesh_weights).unwrap_or(&[]);
            let n = targets as usize;
            self.scratch.extend(w.iter().take(n));
            self.scratch.resize(start + n, 0.0);
        }
        if self.scratch == self.weights || self.scratch.is_empty() {
            return 0;
        }
        std::mem::swap(&mut self.scratch, &mut self.weights);
        let bytes: &[u8] = bytemuck::cast_slice(&self.weights);
        queue.write_buffer(&self.weight_buffer.buffer, 0, bytes);
        bytes.len() as u64
    }
}

/// Writes the run of joint matrices in `scratch` at joint `run_start` and empties it.
fn flush_run(
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
    scratch: &mut Vec<[f32; 16]>,
    run_start: &mut Option<u32>,
) -> u64 {
    let Some(start) = run_start.take() else {
        return 0;
    };
    if scratch.is_empty() {
        return 0;
    }
    let bytes: &[u8] = bytemuck::cast_slice(scratch);
    queue.write_buffer(buffer, start as u64 * 64, bytes);
    let n = bytes.len() as u64;
    scratch.clear();
    n
}
