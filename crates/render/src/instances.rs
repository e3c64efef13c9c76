//! Per-node matrices on the GPU: one storage buffer in the scene's dense propagation order.
//!
//! Slot `i` of the buffer holds dense index `i` of the scene's [`PropagatedFrame`]: the rows
//! of its world matrix and its normal matrix. Because the order is the scene's own, the
//! ranges that [`PropagatedFrame::changes_since`] reports are the byte ranges to upload: a
//! frame where one arm of a robot moved uploads that arm's subtree, a frame where nothing
//! moved uploads nothing. Everything here is read from the frame (matrices, normals, the
//! mirrored flag propagation stored, what changed since the last sync); nothing is
//! recomputed or inferred from lengths.
//! Draw groups refer to slots through a small per-group list of node indices
//! ([`crate::draw::DrawList`]), so grouping by mesh and material never reorders this buffer.

use std::ops::Range;

use armature_scenegraph::{FrameChanges, FrameStamp, PropagatedFrame};
use bytemuck::{Pod, Zeroable};
use glam::{Affine3A, Mat3A};

use crate::error::{RenderError, Result};

/// One node as the shader reads it (96 bytes): `mat3x4` world rows, `mat3x3` normal matrix.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct InstanceData {
    /// The three rows of the affine world matrix: `(m00 m01 m02 tx)`, …
    pub world_rows: [[f32; 4]; 3],
    /// The columns of the normal matrix (inverse transpose of the world 3×3), padded to 4.
    pub normal_cols: [[f32; 4]; 3],
}

impl InstanceData {
    /// Packs a world matrix and its normal matrix.
    #[inline]
    pub fn new(world: &Affine3A, normal: &Mat3A) -> Self {
        let m = &world.matrix3;
        let t = world.translation;
        InstanceData {
            world_rows: [
                [m.x_axis.x, m.y_axis.x, m.z_axis.x, t.x],
                [m.x_axis.y, m.y_axis.y, m.z_axis.y, t.y],
                [m.x_axis.z, m.y_axis.z, m.z_axis.z, t.z],
            ],
            normal_cols: [
                normal.x_axis.extend(0.0).to_array(),
                normal.y_axis.extend(0.0).to_array(),
                normal.z_axis.extend(0.0).to_array(),
            ],
        }
    }
}

/// What one [`InstanceBuffer::sync`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SyncReport {
    /// Bytes written to the GPU buffer.
    pub bytes: u64,
    /// The buffer was (re)created, so bind groups that use it must be rebuilt.
    pub recreated: bool,
    /// Some node's mirror flag changed (or every node was rewritten), so draw groups that
    /// split by it must be rebuilt.
    pub mirror_changed: bool,
}

/// The storage buffer of [`InstanceData`], its CPU copy and the mirror flags it was
/// grouped with.
pub struct InstanceBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    staging: Vec<InstanceData>,
    /// Propagation's mirrored flag per node as of the last sync (to notice a change).
    mirrored: Vec<bool>,
    /// The frame of the last sync, or `None` to force a full upload.
    seen: Option<FrameStamp>,
}

const STRIDE: u64 = std::mem::size_of::<InstanceData>() as u64;

impl InstanceBuffer {
    /// An empty buffer with room for `capacity` nodes.
    pub fn new(device: &wgpu::Device, capacity: u64) -> Self {
        InstanceBuffer {
            buffer: Self::create(device, capacity.max(1)),
            capacity: capacity.max(1),
            staging: Vec::new(),
            mirrored: Vec::new(),
            seen: None,
        }
    }

    fn create(device: &wgpu::Device, capacity: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("armature instances"),
            size: capacity * STRIDE,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// The GPU buffer.
    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }

    /// The CPU copy, in dense order.
    pub fn data(&self) -> &[InstanceData] {
        &self.staging
    }

    /// Whether node `dense` was mirrored at the last sync (propagation's flag).
    pub fn is_mirrored(&self, dense: usize) -> bool {
        self.mirrored.get(dense).copied().unwrap_or(false)
    }

    /// Forgets what was uploaded: the next sync writes every node.
    pub fn invalidate(&mut self) {
        self.seen = None;
    }

    /// Brings the GPU buffer up to date with `frame`: every node after a rebuilt order, a
    /// missed update, another scene or [`InstanceBuffer::invalidate`]; the changed ranges
    /// when exactly one update happened since the last sync; nothing when none did.
    ///
    /// # Errors
    /// [`RenderError::TooManyInstances`] when the frame exceeds the device's storage
    /// buffer binding size.
    pub fn sync(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &PropagatedFrame<'_>,
    ) -> Result<SyncReport> {
        let mut report = SyncReport::default();
        let n = frame.len();
        self.ensure_capacity(device, n, &mut report)?;
        let everything = 0..n;
        let ranges: &[Range<usize>] = match frame.changes_since(self.seen) {
            FrameChanges::Everything => {
                report.mirror_changed = true;
                std::slice::from_ref(&everything)
            }
            FrameChanges::Ranges(r) => r,
        };
        self.staging.resize(n, InstanceData::default());
        self.mirrored.resize(n, false);
        let worlds = frame.world_matrices();
        let normals = frame.normal_matrices();
        for r in ranges {
            let r = r.start.min(n)..r.end.min(n);
            if r.is_empty() {
                continue;
            }
            for i in r.clone() {
                let normal = match normals {
                    Some(stored) => stored[i],
                    None => frame.normal_matrix(i).unwrap_or(Mat3A::IDENTITY),
                };
                self.staging[i] = InstanceData::new(&worlds[i], &normal);
                let mirrored = frame.is_mirrored(i);
                if mirrored != self.mirrored[i] {
                    self.mirrored[i] = mirrored;
                    report.mirror_changed = true;
                }
            }
            let bytes: &[u8] = bytemuck::cast_slice(&self.staging[r.clone()]);
            queue.write_buffer(&self.buffer, r.start as u64 * STRIDE, bytes);
            report.bytes += bytes.len() as u64;
        }
        self.seen = Some(frame.stamp());
        Ok(report)
    }

    /// Grows the GPU buffer to hold `n` nodes (forgetting what was uploaded).
    fn ensure_capacity(
        &mut self,
        device: &wgpu::Device,
        n: usize,
        report: &mut SyncReport,
    ) -> Result<()> {
        let limits = device.limits();
        let max = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size)
            / STRIDE;
        if n as u64 > max {
            return Err(RenderError::TooManyInstances { nodes: n, max });
        }
        if n as u64 > self.capacity {
            let capacity = (n as u64).next_power_of_two().min(max);
            self.buffer = Self::create(device, capacity);
            self.capacity = capacity;
            self.seen = None;
            report.recreated = true;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use armature_math::normal_matrix;
    use glam::{Quat, Vec3, Vec4};

    #[test]
    fn rows_reproduce_the_affine_transform() {
        let w = Affine3A::from_scale_rotation_translation(
            Vec3::new(2.0, 0.5, 1.0),
            Quat::from_rotation_y(0.7),
            Vec3::new(1.0, 2.0, 3.0),
        );
        let d = InstanceData::new(&w, &normal_matrix(w.matrix3).matrix);
        let p = Vec3::new(0.3, -1.0, 2.0);
        let row = |r: [f32; 4]| Vec4::from(r).dot(p.extend(1.0));
        let got = Vec3::new(
            row(d.world_rows[0]),
            row(d.world_rows[1]),
            row(d.world_rows[2]),
        );
        assert!(got.abs_diff_eq(w.transform_point3(p), 1e-5));
        let expected = w.matrix3.inverse().transpose();
        assert!(
            Vec3::from_slice(&d.normal_cols[1][..3]).abs_diff_eq(Vec3::from(expected.y_axis), 1e-5)
        );
        assert_eq!(std::mem::size_of::<InstanceData>(), 96);
    }
}
