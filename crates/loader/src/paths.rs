//! File paths: the folder a file's relative references resolve against. (Resolving a
//! reference found in a file, under the trust rules, is `crate::trust`'s job.)

use std::path::Path;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_folder_of_nested_and_bare_names() {
        assert_eq!(base_folder(Path::new("a/b/c.gltf")), Path::new("a/b"));
        assert_eq!(base_folder(Path::new("c.gltf")), Path::new("."));
        assert_eq!(base_folder(Path::new("")), Path::new("."));
    }
}
