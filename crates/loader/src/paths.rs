//! File paths: the folder a file's relative references resolve against, and resolving
//! a reference found in a file. Every loader resolves nested file names here.

use std::path::{Path, PathBuf};

/// The folder that a file's relative references resolve against: the file's parent
/// folder, or `.` when the path has none (a bare file name).
///
/// ```
/// use std::path::Path;
/// use armature_loader::base_folder;
/// assert_eq!(base_folder(Path::new("models/robot.urdf")), Path::new("models"));
/// assert_eq!(base_folder(Path::new("robot.urdf")), Path::new("."));
/// assert_eq!(base_folder(Path::new("/robot.urdf")), Path::new("/"));
/// ```
pub fn base_folder(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A file name written in a file, resolved: absolute names as they are, relative ones
/// against `base` (`None` without a folder to resolve against). No trust rules are
/// applied here; callers check the name first.
pub(crate) fn resolve(base: Option<&Path>, name: &str) -> Option<PathBuf> {
    let p = Path::new(name);
    if p.is_absolute() {
        return Some(p.to_owned());
    }
    base.map(|b| b.join(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_names_join_the_base_and_absolute_ones_stay() {
        let base = Path::new("scenes");
        assert_eq!(
            resolve(Some(base), "meshes/arm.glb"),
            Some(PathBuf::from("scenes/meshes/arm.glb"))
        );
        assert_eq!(resolve(None, "meshes/arm.glb"), None);
        let abs = if cfg!(windows) { "C:\\m.glb" } else { "/m.glb" };
        assert_eq!(resolve(None, abs), Some(PathBuf::from(abs)));
    }

    #[test]
    fn base_folder_of_nested_and_bare_names() {
        assert_eq!(base_folder(Path::new("a/b/c.gltf")), Path::new("a/b"));
        assert_eq!(base_folder(Path::new("c.gltf")), Path::new("."));
        assert_eq!(base_folder(Path::new("")), Path::new("."));
    }
}
