//! Robot joint trajectories from CSV files ([`Trajectory`]'s format: a header naming the
//! joints, then one `time, positions…` row per sample), read as untrusted input: the
//! file's size is checked against [`Limits`] before it is read, the read stops at the
//! limit (a file growing meanwhile is not read whole), and the text must be UTF-8.
//! [`load`] makes the clip that plays it, named after the file.

use std::io::Read;
use std::path::{Path, PathBuf};

use armature_animation::{AnimationError, Clip, Trajectory, TrajectoryInterpolation};
use armature_scenegraph::Scene;

use crate::Limits;

/// The bytes of memory a trajectory holds per byte of its CSV text at the most: the text,
/// its parsed samples (an `f32` for every two or more bytes) and the clip's channels.
const BYTES_PER_BYTE: u64 = 8;

/// Why a trajectory file could not be read or played. Every message names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// The file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is larger than the limits allow.
    #[error("{}: the trajectory is {size} bytes, over the limit of {most} bytes for a trajectory file", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size (or what was read of it, when it grew).
        size: u64,
        /// The most a trajectory file may have ([`max_bytes`]).
        most: u64,
    },
    /// The file is not UTF-8 text.
    #[error("{}: a trajectory must be UTF-8 text (byte {at} is not)", path.display())]
    NotUtf8 {
        /// The file.
        path: PathBuf,
        /// The offset of the first byte that is not.
        at: usize,
    },
    /// A line is wrong, or names a joint the scene does not have (the message names the
    /// line).
    #[error("{}: {source}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: AnimationError,
    },
}

/// The largest trajectory file `limits` allow: [`Limits::max_file_bytes`], and no more
/// than the memory budget holds of its parse.
pub fn max_bytes(limits: &Limits) -> u64 {
    limits
        .max_file_bytes
        .min(limits.max_memory_bytes / BYTES_PER_BYTE)
}

/// Reads the text of the trajectory file `path` within `limits` ([`max_bytes`]).
///
/// # Errors
/// [`TrajectoryError::Io`], [`TrajectoryError::TooLarge`] or [`TrajectoryError::NotUtf8`].
pub fn read(path: &Path, limits: &Limits) -> Result<String, TrajectoryError> {
    let most = max_bytes(limits);
    let cannot = |source| TrajectoryError::Io {
        path: path.to_owned(),
        source,
    };
    let too_large = |size| TrajectoryError::TooLarge {
        path: path.to_owned(),
        size,
        most,
    };
    let file = std::fs::File::open(path).map_err(cannot)?;
    let size = file.metadata().map_err(cannot)?.len();
    if size > most {
        return Err(too_large(size));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(most + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > most {
        return Err(too_large(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| TrajectoryError::NotUtf8 {
        path: path.to_owned(),
        at: e.utf8_error().valid_up_to(),
    })
}

/// The clip that plays the trajectory file `path` on `scene`'s joints, named after the
/// file's stem ([`read`], [`Trajectory::parse`], [`Trajectory::to_clip`]).
///
/// # Errors
/// What [`read`] refuses, and [`TrajectoryError::Invalid`] for a file that does not parse
/// or does not fit the scene.
pub fn load(
    path: &Path,
    scene: &Scene,
    interpolation: TrajectoryInterpolation,
    limits: &Limits,
) -> Result<Clip, TrajectoryError> {
    let text = read(path, limits)?;
    let invalid = |source| TrajectoryError::Invalid {
        path: path.to_owned(),
        source,
    };
    let trajectory = Trajectory::parse(&text, scene).map_err(invalid)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    trajectory.to_clip(&name, interpolation).map_err(invalid)
}

#[cfg(test)]
mod tests {
    use armature_kinematics::Joint;
    use armature_scenegraph::Transform;
    use glam::Vec3;

    use super::*;

    fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn a_trajectory_file_becomes_a_clip_named_after_it_and_bad_files_name_themselves() {
        let mut scene = Scene::new();
        let base = scene.spawn(None, Transform::IDENTITY).unwrap();
        let arm = scene.spawn(Some(base), Transform::IDENTITY).unwrap();
        scene
            .insert(arm, Joint::revolute("elbow", Vec3::Z, -3.0, 3.0).unwrap())
            .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let limits = Limits::default();
        let ok = write(dir.path(), "wave.csv", b"time,elbow\n0,0\n2,1.5\n");
        let clip = load(&ok, &scene, TrajectoryInterpolation::Linear, &limits).unwrap();
        assert_eq!((clip.name(), clip.duration()), ("wave", 2.0));

        let bad = write(dir.path(), "bad.csv", b"time,knee\n0,0\n");
        let e = load(&bad, &scene, TrajectoryInterpolation::Linear, &limits).unwrap_err();
        assert!(matches!(e, TrajectoryError::Invalid { .. }), "{e:?}");
        assert!(
            e.to_string().starts_with(&format!("{}: ", bad.display())),
            "{e}"
        );

        let latin1 = write(dir.path(), "l.csv", b"time,elbow\n0,\xe9\n");
        let e = read(&latin1, &limits).unwrap_err();
        assert!(
            matches!(e, TrajectoryError::NotUtf8 { at: 13, .. }),
            "{e:?}"
        );

        let small = Limits {
            max_file_bytes: 8,
            ..Limits::default()
        };
        assert_eq!(max_bytes(&small), 8);
        let e = read(&ok, &small).unwrap_err();
        assert!(
            matches!(
                e,
                TrajectoryError::TooLarge {
                    size: 21,
                    most: 8,
                    ..
                }
            ),
            "{e:?}"
        );
        let missing = dir.path().join("missing.csv");
        assert!(matches!(
            read(&missing, &limits),
            Err(TrajectoryError::Io { .. })
        ));
    }
}
