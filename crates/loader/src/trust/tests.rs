//! The trust rules on real folders (tempdirs): links, `..`, absolute paths, `file:`,
//! `package://`, `package.xml` discovery, `ROS_PACKAGE_PATH`.

use std::collections::HashMap;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use super::*;

fn touch(path: &Path) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, b"x").unwrap();
}

fn canon(p: &Path) -> PathBuf {
    p.canonicalize().unwrap()
}

fn refused(r: Result<PathBuf, TrustError>) -> String {
    match r {
        Err(TrustError::Refused { reason, .. }) => reason,
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn classify_sorts_every_kind_of_reference() {
    assert_eq!(
        classify_path("meshes/a.stl").unwrap(),
        Reference::Relative("meshes/a.stl".into())
    );
    assert_eq!(
        classify_path("/etc/passwd").unwrap(),
        Reference::Absolute("/etc/passwd".into())
    );
    assert_eq!(
        classify_path("file:///etc/passwd").unwrap(),
        Reference::Absolute("/etc/passwd".into())
    );
    assert_eq!(
        classify_path("FILE://localhost/etc/passwd").unwrap(),
        Reference::Absolute("/etc/passwd".into())
    );
    assert_eq!(
        classify_path("C:\\x.stl").unwrap(),
        Reference::Absolute("C:\\x.stl".into())
    );
    assert_eq!(
        classify_path("package://pkg/meshes/a.stl").unwrap(),
        Reference::Package {
            name: "pkg".into(),
            rest: "meshes/a.stl".into()
        }
    );
    assert_eq!(
        classify_path("package:///pkg").unwrap(),
        Reference::Package {
            name: "pkg".into(),
            rest: "".into()
        }
    );
    for bad in ["http://h/x.stl", "https://h/x", "ftp://h/x", "smb://h/x"] {
        assert!(
            matches!(classify_path(bad), Err(TrustError::Refused { .. })),
            "{bad}"
        );
    }
    for bad in ["", "a\0b", "package://", "package://../x"] {
        assert!(
            matches!(classify_path(bad), Err(TrustError::Bad { .. })),
            "{bad:?}"
        );
    }
}

#[test]
fn normalize_applies_dot_dot_lexically() {
    assert_eq!(normalize(Path::new("a/../b/./c")), Some("b/c".into()));
    assert_eq!(normalize(Path::new("a/../../b")), None);
    assert_eq!(normalize(Path::new("/../x")), Some("/x".into()));
}

#[test]
fn relative_paths_stay_inside_the_root() {
    let t = tempfile::tempdir().unwrap();
    let root = t.path().join("root");
    touch(&root.join("sub/a.stl"));
    touch(&root.join("b.stl"));
    touch(&t.path().join("secret.stl"));
    let p = TrustPolicy::new(&root, false);
    let sub = root.join("sub");
    assert_eq!(
        p.resolve_path("a.stl", Some(&sub)).unwrap(),
        canon(&root.join("sub/a.stl"))
    );
    // `..` that stays inside the root is fine.
    assert_eq!(
        p.resolve_path("../b.stl", Some(&sub)).unwrap(),
        canon(&root.join("b.stl"))
    );
    assert_eq!(
        p.resolve_path("./sub/../b.stl", Some(&root)).unwrap(),
        canon(&root.join("b.stl"))
    );
    // Out of it: refused, even when the file exists.
    let why = refused(p.resolve_path("../../secret.stl", Some(&sub)));
    assert!(why.contains("outside the root"), "{why}");
    assert!(why.contains("--allow-outside-root"), "{why}");
    refused(p.resolve_path("../secret.stl", Some(&root)));
    // Lifted rules: allowed.
    let open = TrustPolicy::new(&root, true);
    assert_eq!(
        open.resolve_path("../secret.stl", Some(&root)).unwrap(),
        canon(&t.path().join("secret.stl"))
    );
    // A missing file inside the root resolves to its lexical path (the open reports it).
    assert_eq!(
        p.resolve_path("missing.stl", Some(&root)).unwrap(),
        std::path::absolute(root.join("missing.stl")).unwrap()
    );
}

#[test]
fn absolute_paths_and_file_uris_are_refused_unless_allowed() {
    let t = tempfile::tempdir().unwrap();
    let root = t.path().join("root");
    std::fs::create_dir_all(&root).unwrap();
    let inside = root.join("a.stl");
    touch(&inside);
    let abs = inside.to_str().unwrap().to_owned();
    let p = TrustPolicy::new(&root, false);
    // Even an absolute path that points inside the root is refused: the rule is about
    // what the file may say, and an absolute path does not move with the file.
    for written in [abs.clone(), format!("file://{abs}")] {
        let why = refused(p.resolve_path(&written, Some(&root)));
        assert!(why.contains("absolute paths"), "{why}");
        let open = TrustPolicy::new(&root, true);
        assert_eq!(open.resolve_path(&written, Some(&root)).unwrap(), inside);
    }
    // Other schemes stay refused with the rules lifted.
    let open = TrustPolicy::new(&root, true);
    assert!(matches!(
        open.resolve_path("http://example.invalid/a.stl", Some(&root)),
        Err(TrustError::Refused { .. })
    ));
}

#[test]
fn absolute_paths_under_a_package_folder_are_inside() {
    // What xacro's `$(find PKG)/meshes/a.stl` expands to: an absolute path under a package
    // folder the policy accepts (a root holding package.xml, or a folder the user named).
    let t = tempfile::tempdir().unwrap();
    let pkg = t.path().join("my_robot");
    let other = t.path().join("other_pkg");
    let outside = t.path().join("secret");
    for d in [&pkg, &other, &outside] {
        std::fs::create_dir_all(d).unwrap();
    }
    std::fs::write(
        pkg.join("package.xml"),
        "<package><name>my_robot</name></package>",
    )
    .unwrap();
    let (inside, named, secret) = (
        pkg.join("a.stl"),
        other.join("b.stl"),
        outside.join("c.stl"),
    );
    for f in [&inside, &named, &secret] {
        touch(f);
    }
    let mut p = TrustPolicy::new(&pkg, false);
    p.trust(&other);
    for (file, ok) in [(&inside, true), (&named, true), (&secret, false)] {
        let abs = file.to_str().unwrap().to_owned();
        for written in [abs.clone(), format!("file://{abs}")] {
            match p.resolve_path(&written, Some(&pkg)) {
                Ok(path) => {
                    assert!(ok, "{written} must be refused");
                    assert_eq!(path, file.canonicalize().unwrap());
                }
                Err(e) => {
                    assert!(!ok, "{written}: {e}");
                    assert!(e.to_string().contains("absolute paths"), "{e}");
                }
            }
        }
    }
    // `..` out of the package is still refused when written absolutely.
    let sneaky = format!("{}/../secret/c.stl", pkg.display());
    assert!(p.resolve_path(&sneaky, Some(&pkg)).is_err());
}

#[test]
fn relative_references_need_a_base_folder() {
    let t = tempfile::tempdir().unwrap();
    let p = TrustPolicy::new(t.path(), false);
    assert!(matches!(
        p.resolve_path("a.stl", None),
        Err(TrustError::NoBaseFolder { .. })
    ));
}

#[cfg(unix)]
#[test]
fn symbolic_links_out_of_the_root_are_refused() {
    use std::os::unix::fs::symlink;
    let t = tempfile::tempdir().unwrap();
    let root = t.path().join("root");
    let outside = t.path().join("outside");
    touch(&outside.join("x.stl"));
    touch(&root.join("real/y.stl"));
    std::fs::create_dir_all(root.join("meshes")).unwrap();
    // A file link and a folder link leading out, a folder link staying inside.
    symlink(outside.join("x.stl"), root.join("meshes/a.stl")).unwrap();
    symlink(&outside, root.join("link")).unwrap();
    symlink(root.join("real"), root.join("inner")).unwrap();
    let p = TrustPolicy::new(&root, false);
    let why = refused(p.resolve_path("meshes/a.stl", Some(&root)));
    assert!(why.contains("symbolic link"), "{why}");
    refused(p.resolve_path("link/x.stl", Some(&root)));
    assert_eq!(
        p.resolve_path("inner/y.stl", Some(&root)).unwrap(),
        canon(&root.join("real/y.stl"))
    );
    // A root reached through a link itself is fine: it is compared canonically.
    symlink(&root, t.path().join("root-link")).unwrap();
    let via = TrustPolicy::new(&t.path().join("root-link"), false);
    assert_eq!(
        via.resolve_path("real/y.stl", Some(&t.path().join("root-link")))
            .unwrap(),
        canon(&root.join("real/y.stl"))
    );
    refused(via.resolve_path("link/x.stl", Some(&t.path().join("root-link"))));
}

/// A URDF inside a package reached through a folder link (a linked checkout): its
/// package root is found canonically, and `..` from the file's folder must still land
/// inside it, as the operating system resolves it.
#[cfg(unix)]
#[cfg(feature = "urdf")] // the URDF trust root
#[test]
fn dot_dot_from_a_folder_reached_through_a_link_stays_inside() {
    use std::os::unix::fs::symlink;
    let t = tempfile::tempdir().unwrap();
    let pkg = t.path().join("real/robot");
    touch(&pkg.join("package.xml"));
    touch(&pkg.join("urdf/robot.urdf"));
    touch(&pkg.join("meshes/a.stl"));
    touch(&t.path().join("real/outside.stl"));
    symlink(t.path().join("real"), t.path().join("linked")).unwrap();
    let base = t.path().join("linked/robot/urdf");
    let root = urdf_root_for_folder(&base);
    assert_eq!(root, canon(&pkg));
    let p = TrustPolicy::new(&root, false);
    assert_eq!(
        p.resolve_path("../meshes/a.stl", Some(&base)).unwrap(),
        canon(&pkg.join("meshes/a.stl"))
    );
    // Still refused: climbing out of the package, from either spelling of the folder.
    refused(p.resolve_path("../../outside.stl", Some(&base)));
    refused(p.resolve_path("../../outside.stl", Some(&pkg.join("urdf"))));
}

#[test]
fn package_uris_resolve_inside_the_root_and_never_above_it() {
    let t = tempfile::tempdir().unwrap();
    // root = …/share/my_robot (a package named by its folder).
    let share = t.path().join("share");
    let root = share.join("my_robot");
    touch(&root.join("meshes/m.stl"));
    touch(&root.join("other_pkg/meshes/o.stl"));
    touch(&share.join("sibling/parts/s.stl"));
    touch(&t.path().join("x.stl"));
    let p = TrustPolicy::new(&root, false);
    assert_eq!(
        p.resolve_path("package://my_robot/meshes/m.stl", Some(&root))
            .unwrap(),
        canon(&root.join("meshes/m.stl"))
    );
    // root/NAME
    assert_eq!(
        p.resolve_path("package://other_pkg/meshes/o.stl", Some(&root))
            .unwrap(),
        canon(&root.join("other_pkg/meshes/o.stl"))
    );
    // root/rest (a package copied without its package folder)
    assert_eq!(
        p.resolve_path("package://renamed/meshes/m.stl", Some(&root))
            .unwrap(),
        canon(&root.join("meshes/m.stl"))
    );
    // A package beside the root is not found: resolution does not walk up.
    assert!(matches!(
        p.resolve_path("package://sibling/parts/s.stl", Some(&root)),
        Err(TrustError::PackageNotFound { .. })
    ));
    // `..` inside the package path may not climb out of the package.
    let why = refused(p.resolve_path("package://my_robot/../../x.stl", Some(&root)));
    assert!(why.contains("outside the package"), "{why}");
    refused(p.resolve_path("package://my_robot/meshes/../../../x.stl", Some(&root)));
    // Climbing inside the package is fine.
    assert_eq!(
        p.resolve_path("package://my_robot/meshes/../meshes/m.stl", Some(&root))
            .unwrap(),
        canon(&root.join("meshes/m.stl"))
    );
}

#[test]
fn package_xml_names_the_root_package() {
    let t = tempfile::tempdir().unwrap();
    let root = t.path().join("folder");
    touch(&root.join("meshes/m.stl"));
    std::fs::write(
        root.join("package.xml"),
        "<package format='2'>\n  <name> robot_description </name>\n</package>",
    )
    .unwrap();
    assert_eq!(
        package::package_xml_name(&root).as_deref(),
        Some("robot_description")
    );
    let p = TrustPolicy::new(&root, false);
    assert_eq!(
        p.resolve_path("package://robot_description/meshes/m.stl", Some(&root))
            .unwrap(),
        canon(&root.join("meshes/m.stl"))
    );
}

#[cfg(feature = "urdf")] // the URDF trust root
#[test]
fn the_urdf_root_is_the_nearest_package() {
    let t = tempfile::tempdir().unwrap();
    let pkg = t.path().join("ws/pkg");
    touch(&pkg.join("package.xml"));
    touch(&pkg.join("urdf/robots/r.urdf"));
    touch(&t.path().join("ws/package.xml"));
    assert_eq!(
        urdf_root_for_file(&pkg.join("urdf/robots/r.urdf")),
        canon(&pkg)
    );
    // Without a package.xml above, the file's folder.
    let lone = t.path().join("lone/r.urdf");
    touch(&lone);
    let root = urdf_root_for_file(&lone);
    // (unless a package.xml happens to sit above the temporary folder)
    if !std::env::temp_dir()
        .ancestors()
        .any(|a| a.join("package.xml").is_file())
    {
        assert_eq!(root, t.path().join("lone"));
    }
}

#[test]
fn ros_package_path_is_parsed_and_trusted() {
    let t = tempfile::tempdir().unwrap();
    let a = t.path().join("a");
    let b = t.path().join("b/pkg_b");
    touch(&a.join("pkg_a/meshes/x.stl"));
    touch(&b.join("meshes/y.stl"));
    let value = format!("{}::{}:", a.display(), b.display());
    assert_eq!(
        package::parse_ros_package_path(OsStr::new(&value)),
        vec![a.clone(), b.clone()]
    );
    let search = PackageSearch::new(HashMap::new(), Some(OsStr::new(&value)));
    assert_eq!(search.find("pkg_a"), Some(a.join("pkg_a")));
    assert_eq!(search.find("pkg_b"), Some(b.clone()));
    assert_eq!(search.find("nope"), None);
    let root = t.path().join("robot");
    std::fs::create_dir_all(&root).unwrap();
    let p = TrustPolicy::new(&root, false).with_packages(search);
    assert_eq!(
        p.resolve_path("package://pkg_a/meshes/x.stl", Some(&root))
            .unwrap(),
        canon(&a.join("pkg_a/meshes/x.stl"))
    );
    assert_eq!(
        p.resolve_path("package://pkg_b/meshes/y.stl", Some(&root))
            .unwrap(),
        canon(&b.join("meshes/y.stl"))
    );
    // Not using the variable: the packages are not found.
    let none =
        TrustPolicy::new(&root, false).with_packages(PackageSearch::new(HashMap::new(), None));
    assert!(matches!(
        none.resolve_path("package://pkg_a/meshes/x.stl", Some(&root)),
        Err(TrustError::PackageNotFound { .. })
    ));
}

#[cfg(unix)]
#[test]
fn named_packages_are_searched_first_and_links_out_of_them_refused() {
    let t = tempfile::tempdir().unwrap();
    let named = t.path().join("mine");
    touch(&named.join("meshes/m.stl"));
    touch(&t.path().join("root/pkg/meshes/m.stl"));
    touch(&t.path().join("elsewhere/z.stl"));
    std::os::unix::fs::symlink(t.path().join("elsewhere/z.stl"), named.join("meshes/z.stl"))
        .unwrap();
    let root = t.path().join("root");
    let map = HashMap::from([("pkg".to_owned(), named.clone())]);
    let p = TrustPolicy::new(&root, false).with_packages(PackageSearch::new(map, None));
    assert_eq!(
        p.resolve_path("package://pkg/meshes/m.stl", Some(&root))
            .unwrap(),
        canon(&named.join("meshes/m.stl"))
    );
    refused(p.resolve_path("package://pkg/meshes/z.stl", Some(&root)));
    // The named folder is trusted for relative paths too (the user named it).
    assert_eq!(
        p.resolve_path("../mine/meshes/m.stl", Some(&root)).unwrap(),
        canon(&named.join("meshes/m.stl"))
    );
}

#[test]
fn reads_check_the_size_before_reading() {
    let t = tempfile::tempdir().unwrap();
    let big = t.path().join("big.ron");
    // 3 GB, sparse: refused from its metadata, nothing allocated.
    std::fs::File::create(&big)
        .unwrap()
        .set_len(3_000_000_000)
        .unwrap();
    match read_limited(&big, 1 << 30, "the file") {
        Err(ReadError::TooLarge { size, limit, .. }) => {
            assert_eq!(size, 3_000_000_000);
            assert_eq!(limit, 1 << 30);
        }
        other => panic!("{other:?}"),
    }
    let small = t.path().join("small.txt");
    std::fs::write(&small, b"12345").unwrap();
    assert_eq!(read_limited(&small, 5, "f").unwrap(), b"12345");
    assert!(matches!(
        read_limited(&small, 4, "f"),
        Err(ReadError::TooLarge { size: 5, .. })
    ));
    assert!(matches!(
        read_limited(t.path(), 100, "f"),
        Err(ReadError::NotAFile { .. })
    ));
    assert!(matches!(
        read_limited(&t.path().join("none"), 100, "f"),
        Err(ReadError::Io { .. })
    ));
    let msg = read_limited(&big, 10, "mesh").unwrap_err().to_string();
    assert!(msg.contains("max_file_bytes"), "{msg}");
}

#[cfg(unix)]
#[test]
fn a_fifo_is_not_read() {
    let t = tempfile::tempdir().unwrap();
    let fifo = t.path().join("pipe");
    let ok = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        return; // no mkfifo on this system
    }
    // Opening it would block forever; the metadata check refuses it first.
    assert!(matches!(
        read_limited(&fifo, 100, "f"),
        Err(ReadError::NotAFile { .. })
    ));
}

#[test]
fn the_budget_is_checked_arithmetic() {
    let b = Budget::new(1000);
    b.charge(|| "a".into(), 600).unwrap();
    assert_eq!(b.used(), 600);
    let e = b.charge(|| "sphere".into(), 500).unwrap_err();
    assert_eq!(
        e,
        BudgetError {
            what: "sphere".into(),
            needed: 500,
            left: 400,
            limit: 1000
        }
    );
    assert!(e.to_string().contains("max_memory_bytes"), "{e}");
    assert_eq!(b.used(), 600, "a refused charge charges nothing");
    // Overflowing products and sums are refused, never wrapped.
    assert_eq!(
        b.charge_items(|| "x".into(), u64::MAX, 2)
            .unwrap_err()
            .needed,
        u64::MAX
    );
    assert!(b.charge(|| "x".into(), u64::MAX).is_err());
    b.charge_nodes(|| "nodes".into(), 1).unwrap();
    assert_eq!(b.used(), 600 + Budget::NODE_BYTES);
    b.charge(|| "rest".into(), b.left()).unwrap();
    assert_eq!(b.left(), 0);
}

#[test]
fn primitive_bytes_counts_every_array() {
    let p = armature_scenegraph::Primitive {
        positions: vec![glam::Vec3::ZERO; 3],
        normals: vec![glam::Vec3::Y; 3],
        uvs: vec![glam::Vec2::ZERO; 3],
        indices: Some(vec![0, 1, 2]),
        ..Default::default()
    };
    assert_eq!(budget::primitive_bytes(&p), 3 * 12 + 3 * 12 + 3 * 8 + 3 * 4);
}
