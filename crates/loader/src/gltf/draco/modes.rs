//! Which primitive modes Draco data is read for, and how each reads the decoded geometry.
//!
//! The extension allows `TRIANGLES` and `TRIANGLE_STRIP` ("the mesh data will be decoded
//! accordingly"); three.js, Babylon.js and CesiumJS read a Draco point cloud for `POINTS`
//! too, and so does Armature. Every layout comes from what the decoder gives, a list of
//! points and (for a mesh) faces of three point indices:
//!
//! * [`Layout::Indexed`]: `TRIANGLES` or `TRIANGLE_STRIP` with an `indices` accessor. The
//!   points are the vertices and the faces' corners, in order, fill the indices accessor,
//!   which the primitive's mode then draws, as those viewers do (for a strip the decoded
//!   corners are the strip's indices, so its accessor's count is a multiple of three);
//! * [`Layout::Unindexed`]: `TRIANGLES` or `TRIANGLE_STRIP` without indices. The encoder
//!   may weld the corners into shared points, so the decoded faces are un-indexed again:
//!   one vertex a face corner, in face order (what three.js draws of the indexed geometry
//!   its Draco loader returns). The attribute accessors declare those corners;
//! * [`Layout::Points`]: `POINTS` without indices: the Draco data is a point cloud (its
//!   header's geometry type 0, sequential or k-d tree) and its points, in decoded order,
//!   are the vertices.
//!
//! `LINES`, `LINE_LOOP`, `LINE_STRIP` and `TRIANGLE_FAN` (Draco has no encoding for them)
//! and an indexed `POINTS` primitive (a point cloud has no indices to fill its accessor
//! with) are one error naming the primitive and its mode.

use gltf::mesh::Mode;

use crate::error::{LoadError, Result};
use crate::gltf::file_stats::mode_label;

/// How a Draco primitive's accessors are filled from the decoded geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Layout {
    /// The decoded points are the vertices, the faces' corners fill the indices accessor.
    Indexed,
    /// One vertex a decoded face corner, in face order; no indices.
    Unindexed,
    /// A point cloud's points are the vertices; no indices, no faces.
    Points,
}

/// The layout of a Draco primitive of `mode`, `indexed` when it has an `indices`
/// accessor; an error naming the primitive (`path`) for a mode Draco data is not read for.
pub(super) fn layout(mode: Mode, indexed: bool, path: &str) -> Result<Layout> {
    match (mode, indexed) {
        (Mode::Triangles | Mode::TriangleStrip, true) => Ok(Layout::Indexed),
        (Mode::Triangles | Mode::TriangleStrip, false) => Ok(Layout::Unindexed),
        (Mode::Points, false) => Ok(Layout::Points),
        (Mode::Points, true) => Err(LoadError::Invalid {
            path: path.to_owned(),
            problem: "a Draco-compressed POINTS primitive must have no \"indices\": its Draco \
                      data is a point cloud, which has none to fill them with"
                .into(),
        }),
        (other, _) => Err(LoadError::Invalid {
            path: path.to_owned(),
            problem: format!(
                "Draco data is read for TRIANGLES, TRIANGLE_STRIP and POINTS primitives only \
                 (Draco has no encoding for lines or fans), this one is {}",
                mode_label(other)
            ),
        }),
    }
}

/// The geometry type byte of a Draco header ("DRACO", major, minor, type): 0 a point
/// cloud, 1 a triangle mesh; `None` for data too short to say.
fn geometry_type(data: &[u8]) -> Option<u8> {
    (data.get(..5)? == b"DRACO").then(|| data.get(7).copied())?
}

/// Refuses a triangle mesh's Draco `data` for a [`Layout::Points`] primitive (a header too
/// short to say is left to the decoder's own error).
pub(super) fn check_geometry(layout: Layout, data: &[u8], path: &str) -> Result<()> {
    if layout == Layout::Points && geometry_type(data).is_some_and(|t| t != 0) {
        return Err(LoadError::Invalid {
            path: path.to_owned(),
            problem: "the Draco data of a POINTS primitive must be a point cloud (geometry \
                      type 0), this one is a triangle mesh"
                .into(),
        });
    }
    Ok(())
}

/// The problem when the decoded face count is not the `declared` one.
pub(super) fn faces_mismatch(layout: Layout, decoded: usize, declared: u64) -> String {
    match layout {
        Layout::Indexed => format!(
            "the Draco data decodes to {decoded} triangles but the indices accessor declares \
             {declared} ({} indices)",
            declared * 3
        ),
        Layout::Unindexed => format!(
            "the Draco data decodes to {decoded} triangles but the attribute accessors declare \
             {declared} ({} vertices, one a corner)",
            declared * 3
        ),
        Layout::Points => {
            format!("the Draco point cloud decodes to {decoded} triangles; it must have none")
        }
    }
}

/// The problem when a decoded corner names a point past the `points` decoded.
pub(super) fn corner_outside(points: usize) -> String {
    format!("a decoded triangle uses a vertex outside the {points} decoded points")
}

/// Un-indexes the decoded attribute values `per_point` (elements of `elem` bytes, one a
/// decoded point) along the decoded faces' `corners`: one element a corner, in order.
/// `None` when a corner names a point past the values (the caller's error).
pub(super) fn unindex(per_point: &[u8], elem: usize, corners: &[u32]) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(corners.len().checked_mul(elem)?);
    for &c in corners {
        let at = (c as usize).checked_mul(elem)?;
        out.extend_from_slice(per_point.get(at..at.checked_add(elem)?)?);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_mode_has_its_layout_or_one_error() {
        assert_eq!(layout(Mode::Triangles, true, "p").unwrap(), Layout::Indexed);
        assert_eq!(
            layout(Mode::TriangleStrip, true, "p").unwrap(),
            Layout::Indexed
        );
        assert_eq!(
            layout(Mode::Triangles, false, "p").unwrap(),
            Layout::Unindexed
        );
        assert_eq!(
            layout(Mode::TriangleStrip, false, "p").unwrap(),
            Layout::Unindexed
        );
        assert_eq!(layout(Mode::Points, false, "p").unwrap(), Layout::Points);
        let e = layout(Mode::Points, true, "meshes[0].primitives[1]").unwrap_err();
        assert!(e.to_string().contains("meshes[0].primitives[1]"), "{e}");
        assert!(e.to_string().contains("point cloud"), "{e}");
        for (mode, name) in [
            (Mode::Lines, "LINES"),
            (Mode::LineLoop, "LINE_LOOP"),
            (Mode::LineStrip, "LINE_STRIP"),
            (Mode::TriangleFan, "TRIANGLE_FAN"),
        ] {
            for indexed in [false, true] {
                let e = layout(mode, indexed, "p").unwrap_err().to_string();
                assert!(e.contains(&format!("this one is {name}")), "{e}");
                assert!(!e.contains('\n'), "{e}");
            }
        }
    }

    #[test]
    fn unindexing_follows_the_corners() {
        // Three points of two bytes each; corners 2, 0, 1, 1.
        let values = [10, 11, 20, 21, 30, 31];
        assert_eq!(
            unindex(&values, 2, &[2, 0, 1, 1]).unwrap(),
            vec![30, 31, 10, 11, 20, 21, 20, 21]
        );
        assert_eq!(unindex(&values, 2, &[]).unwrap(), Vec::<u8>::new());
        assert_eq!(unindex(&values, 2, &[3]), None);
        assert_eq!(unindex(&values, 2, &[u32::MAX]), None);
    }

    #[test]
    fn the_geometry_type_is_the_eighth_header_byte() {
        assert_eq!(geometry_type(b"DRACO\x02\x02\x00\x00"), Some(0));
        assert_eq!(geometry_type(b"DRACO\x02\x02\x01\x01"), Some(1));
        assert_eq!(geometry_type(b"DRACO\x02\x02"), None);
        assert_eq!(geometry_type(b"DRACX\x02\x02\x01"), None);
    }
}
