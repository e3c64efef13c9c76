//! The trust rules for external URIs, on small hand-made files in temporary folders:
//! relative files inside the folder load; absolute paths, `file:` and network schemes,
//! and `..` leaving the root are refused with a typed error naming the URI, unless
//! `allow_outside_root` lifts the rule (network schemes stay refused).

use std::path::Path;

use armature_loader::{LoadError, LoadOptions, load, load_bytes};

/// A glTF whose one triangle's positions live in the buffer at `uri`.
fn gltf_with_buffer(uri: &str) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}}],
        "buffers":[{{"byteLength":36,"uri":{}}}]}}"#,
        serde_json::to_string(uri).unwrap()
    )
}

fn triangle_bin() -> Vec<u8> {
    [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect()
}

fn write(path: &Path, bytes: impl AsRef<[u8]>) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap();
}

/// The problem itself: load() names the file around it ([`LoadError::InFile`]).
fn cause(
    r: Result<armature_loader::Loaded, LoadError>,
) -> Result<armature_loader::Loaded, LoadError> {
    r.map_err(|e| match e {
        LoadError::InFile { source, .. } => *source,
        e => e,
    })
}

fn refused(r: Result<armature_loader::Loaded, LoadError>, uri: &str) {
    match cause(r) {
        Err(LoadError::UriRefused { uri: u, reason }) => {
            assert_eq!(u, uri);
            let msg = LoadError::UriRefused { uri: u, reason }.to_string();
            assert!(msg.contains(uri), "the message names the URI: {msg}");
        }
        other => panic!("{uri}: expected UriRefused, got {other:?}"),
    }
}

#[test]
fn relative_uris_inside_the_folder_load() {
    let dir = tempfile::tempdir().unwrap();
    write(&dir.path().join("data/tri angle.bin"), triangle_bin());
    write(
        &dir.path().join("model.gltf"),
        gltf_with_buffer("data/tri%20angle.bin"),
    );
    let l = load(dir.path().join("model.gltf"), &LoadOptions::default()).unwrap();
    assert_eq!(
        l.scene.assets.meshes[l.meshes[0]].primitives[0].positions[1],
        glam::Vec3::X
    );
    // `..` that stays inside the folder is fine too.
    write(
        &dir.path().join("sub/model.gltf"),
        gltf_with_buffer("../data/tri%20angle.bin"),
    );
    let opts = LoadOptions {
        root: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    load(dir.path().join("sub/model.gltf"), &opts).unwrap();
}

#[test]
fn dot_dot_out_of_the_folder_is_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    write(&dir.path().join("secret.bin"), triangle_bin());
    write(
        &dir.path().join("models/model.gltf"),
        gltf_with_buffer("../secret.bin"),
    );
    let path = dir.path().join("models/model.gltf");
    refused(load(&path, &LoadOptions::default()), "../secret.bin");
    load(&path, &LoadOptions::default().allowing_outside_root(true)).unwrap();
    // A root folder above the file's folder widens what is allowed.
    let opts = LoadOptions {
        root: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    load(&path, &opts).unwrap();
    // Percent-encoded dots are decoded before the check.
    write(
        &dir.path().join("models/enc.gltf"),
        gltf_with_buffer("%2E%2E/secret.bin"),
    );
    refused(
        load(dir.path().join("models/enc.gltf"), &LoadOptions::default()),
        "%2E%2E/secret.bin",
    );
}

#[test]
fn absolute_paths_and_file_uris_are_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("elsewhere/tri.bin");
    write(&bin, triangle_bin());
    let abs = bin.to_str().unwrap().to_owned();
    let file_uri = format!("file://{abs}");
    for uri in [abs.as_str(), file_uri.as_str()] {
        write(&dir.path().join("m/model.gltf"), gltf_with_buffer(uri));
        let path = dir.path().join("m/model.gltf");
        refused(load(&path, &LoadOptions::default()), uri);
        let l = load(&path, &LoadOptions::default().allowing_outside_root(true)).unwrap();
        assert_eq!(
            l.scene.assets.meshes[l.meshes[0]].primitives[0]
                .positions
                .len(),
            3
        );
    }
}

#[test]
fn network_and_other_schemes_are_always_refused() {
    let dir = tempfile::tempdir().unwrap();
    for uri in [
        "http://127.0.0.1/x.bin",
        "https://example.invalid/x.bin",
        "ftp://h/x.bin",
        "smb://h/x",
        "javascript:alert(1)",
    ] {
        write(&dir.path().join("model.gltf"), gltf_with_buffer(uri));
        let path = dir.path().join("model.gltf");
        refused(load(&path, &LoadOptions::default()), uri);
        refused(
            load(&path, &LoadOptions::default().allowing_outside_root(true)),
            uri,
        );
    }
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_out_of_the_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write(&dir.path().join("outside/tri.bin"), triangle_bin());
    std::fs::create_dir_all(dir.path().join("m")).unwrap();
    std::os::unix::fs::symlink(
        dir.path().join("outside/tri.bin"),
        dir.path().join("m/link.bin"),
    )
    .unwrap();
    write(
        &dir.path().join("m/model.gltf"),
        gltf_with_buffer("link.bin"),
    );
    let path = dir.path().join("m/model.gltf");
    refused(load(&path, &LoadOptions::default()), "link.bin");
    load(&path, &LoadOptions::default().allowing_outside_root(true)).unwrap();
}

#[test]
fn bytes_without_a_folder_cannot_name_external_files() {
    let json = gltf_with_buffer("tri.bin");
    assert!(matches!(
        load_bytes(json.as_bytes(), &LoadOptions::default()),
        Err(LoadError::NoBaseFolder { .. })
    ));
    // With a root folder they resolve there, under the same rules.
    let dir = tempfile::tempdir().unwrap();
    write(&dir.path().join("tri.bin"), triangle_bin());
    let opts = LoadOptions {
        root: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    load_bytes(json.as_bytes(), &opts).unwrap();
    refused(
        load_bytes(gltf_with_buffer("../tri.bin").as_bytes(), &opts),
        "../tri.bin",
    );
}

#[test]
fn a_missing_buffer_file_is_an_io_error_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    write(
        &dir.path().join("model.gltf"),
        gltf_with_buffer("nothere.bin"),
    );
    match cause(load(dir.path().join("model.gltf"), &LoadOptions::default())) {
        Err(LoadError::Io { path, .. }) => assert!(path.ends_with("nothere.bin")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn image_uris_follow_the_same_rules_and_a_missing_image_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    use base64::Engine;
    let data = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(triangle_bin())
    );
    let with_image = |img: &str| {
        let mut v: serde_json::Value = serde_json::from_str(&gltf_with_buffer(&data)).unwrap();
        v["images"] = serde_json::json!([{"uri": img}]);
        v["textures"] = serde_json::json!([{"source": 0}]);
        v["materials"] =
            serde_json::json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
        v["meshes"][0]["primitives"][0]["material"] = serde_json::json!(0);
        v.to_string()
    };
    write(&dir.path().join("m/a.gltf"), with_image("../secret.png"));
    refused(
        load(dir.path().join("m/a.gltf"), &LoadOptions::default()),
        "../secret.png",
    );
    write(&dir.path().join("m/b.gltf"), with_image("missing.png"));
    let l = load(dir.path().join("m/b.gltf"), &LoadOptions::default()).unwrap();
    assert!(
        l.warnings.iter().any(|w| w.contains("missing.png")),
        "{:?}",
        l.warnings
    );
    assert!(
        l.scene.assets.materials[l.materials[0]]
            .base_color_texture
            .is_none()
    );
    // An undecodable image is a warning too.
    write(
        &dir.path().join("m/bad.png"),
        b"\x89PNG\r\n\x1a\nnot really",
    );
    write(&dir.path().join("m/c.gltf"), with_image("bad.png"));
    let l = load(dir.path().join("m/c.gltf"), &LoadOptions::default()).unwrap();
    assert!(
        l.warnings.iter().any(|w| w.contains("images[0]")),
        "{:?}",
        l.warnings
    );
    assert_eq!(l.textures, [None]);
}

// ---------------------------------------------------------------------------------------
// The same policy for URDF and RON (issue 10): every row of the issue's table that is
// about files outside the root. The outside file is a FIFO where the platform has one:
// opening it would block, so a load that finishes proves the file was never opened
// (`guarded` fails the test after a timeout instead of hanging).

use armature_loader::urdf::{self, UrdfError, UrdfOptions};
use armature_loader::{TrustError, ron::RonError};
use std::path::PathBuf;
use std::time::Duration;

/// An outside file that must never be opened: a FIFO on Unix (opening it blocks), a
/// regular STL elsewhere. Returns whether it is a FIFO.
fn bait(path: &Path) -> bool {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    #[cfg(unix)]
    {
        if std::process::Command::new("mkfifo")
            .arg(path)
            .status()
            .is_ok_and(|s| s.success())
        {
            return true;
        }
    }
    write(
        path,
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    );
    false
}

/// Runs `f` on another thread; fails the test if it has not returned after 20 s (it
/// opened a FIFO), after unblocking it.
fn guarded<T: Send + 'static>(fifo: Option<PathBuf>, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(20)) {
        Ok(v) => v,
        Err(_) => {
            if let Some(p) = fifo {
                // Unblock the reader so the thread can end.
                let _ = std::fs::OpenOptions::new().write(true).open(p);
            }
            panic!("the load blocked: it opened the file outside the root");
        }
    }
}

fn urdf_with_mesh(filename: &str) -> String {
    format!(
        r#"<robot name="r"><link name="base"><visual><geometry><mesh filename="{filename}"/></geometry></visual></link></robot>"#
    )
}

fn no_ros() -> UrdfOptions {
    UrdfOptions {
        use_ros_package_path: false,
        ..Default::default()
    }
}

/// The mesh error of a URDF load, unwrapped to the loader error inside it.
fn mesh_refusal(r: Result<urdf::Imported, UrdfError>) -> LoadError {
    match r {
        Err(UrdfError::Mesh { source, .. }) => *source,
        other => panic!("expected a refused mesh, got {other:?}"),
    }
}

#[test]
fn urdf_meshes_outside_the_root_are_refused_and_never_opened() {
    let dir = tempfile::tempdir().unwrap();
    let outside = dir.path().join("outside/x.stl");
    let is_fifo = bait(&outside);
    let pkg = dir.path().join("pkg");
    write(
        &pkg.join("package.xml"),
        "<package><name>pkg</name></package>",
    );
    let abs = outside.to_str().unwrap().to_owned();
    for filename in [
        abs.clone(),
        format!("file://{abs}"),
        "../../outside/x.stl".to_owned(),
        "package://pkg/../outside/x.stl".to_owned(),
        "package://pkg/../../outside/x.stl".to_owned(),
    ] {
        let urdf = pkg.join("urdf/r.urdf");
        write(&urdf, urdf_with_mesh(&filename));
        let fifo = is_fifo.then(|| outside.clone());
        let u = urdf.clone();
        let e = guarded(fifo.clone(), move || {
            mesh_refusal(urdf::load(&u, &no_ros()))
        });
        match e {
            LoadError::UriRefused { uri, reason } => {
                assert_eq!(uri, filename);
                assert!(reason.contains("allow-outside-root"), "{reason}");
            }
            other => panic!("{filename}: {other:?}"),
        }
        // Through the dispatcher the same, as a LoadError.
        let u = urdf.clone();
        let e = guarded(fifo, move || load(&u, &LoadOptions::default()));
        assert!(
            matches!(&e, Err(LoadError::Urdf(UrdfError::Mesh { .. }))),
            "{filename}: {e:?}"
        );
    }
    // The test is not vacuous: with the rules lifted, a real file there is read and drawn.
    let real = dir.path().join("outside/real.stl");
    write(
        &real,
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    );
    let urdf = pkg.join("urdf/r.urdf");
    write(&urdf, urdf_with_mesh(real.to_str().unwrap()));
    let mut opts = no_ros();
    opts.load.allow_outside_root = true;
    let r = urdf::load(&urdf, &opts).unwrap();
    let mesh = r.scene.get::<armature_scenegraph::MeshRef>(r.root).unwrap();
    assert_eq!(
        r.scene.assets.meshes[mesh.0].primitives[0].positions.len(),
        3
    );
}

#[test]
fn package_resolution_never_walks_above_the_root() {
    let dir = tempfile::tempdir().unwrap();
    // A package-looking folder above the URDF's folder, which has no package.xml.
    write(
        &dir.path().join("anything/x.stl"),
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    );
    write(
        &dir.path().join("x.stl"),
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    );
    let urdf = dir.path().join("robot/r.urdf");
    write(&urdf, urdf_with_mesh("package://anything/x.stl"));
    // Loaded by its absolute path: the package is not found, the mesh is skipped.
    let abs = urdf.canonicalize().unwrap();
    let r = urdf::load(&abs, &no_ros()).unwrap();
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    assert!(
        r.warnings[0]
            .contains("1 mesh of package `anything` not found: pass --package anything=DIR"),
        "{:?}",
        r.warnings
    );
    assert!(r.scene.get::<armature_scenegraph::MeshRef>(r.root).is_err());
    // Naming the folder makes it found (and trusted).
    let mut opts = no_ros();
    opts.package_paths
        .insert("anything".into(), dir.path().join("anything"));
    let r = urdf::load(&abs, &opts).unwrap();
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    assert!(r.scene.get::<armature_scenegraph::MeshRef>(r.root).is_ok());
}

#[test]
fn ros_package_path_folders_are_trusted_like_named_ones() {
    let dir = tempfile::tempdir().unwrap();
    write(
        &dir.path().join("ws/anything/x.stl"),
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    );
    let urdf = dir.path().join("robot/r.urdf");
    write(&urdf, urdf_with_mesh("package://anything/x.stl"));
    let opts = LoadOptions {
        ignore_ros_package_path: true,
        ..Default::default()
    };
    let l = load(&urdf, &opts).unwrap();
    assert!(l.meshes.is_empty());
    // The dispatcher hands LoadOptions::package_paths to the URDF importer.
    let opts = LoadOptions {
        ignore_ros_package_path: true,
        package_paths: [("anything".to_owned(), dir.path().join("ws/anything"))].into(),
        ..Default::default()
    };
    let l = load(&urdf, &opts).unwrap();
    assert_eq!(l.meshes.len(), 1, "{:?}", l.warnings);
}

#[cfg(unix)]
#[test]
fn symbolic_links_out_of_the_root_are_refused_in_urdf_and_ron() {
    let dir = tempfile::tempdir().unwrap();
    let outside = dir.path().join("outside/a.stl");
    let is_fifo = bait(&outside);
    write(
        &dir.path().join("outside/part.gltf"),
        gltf_with_buffer("tri.bin"),
    );
    write(&dir.path().join("outside/tri.bin"), triangle_bin());
    let root = dir.path().join("robot");
    std::fs::create_dir_all(root.join("meshes")).unwrap();
    std::os::unix::fs::symlink(&outside, root.join("meshes/a.stl")).unwrap();
    std::os::unix::fs::symlink(dir.path().join("outside"), root.join("link")).unwrap();
    // URDF: meshes/a.stl -> outside
    write(&root.join("r.urdf"), urdf_with_mesh("meshes/a.stl"));
    let fifo = is_fifo.then(|| outside.clone());
    let u = root.join("r.urdf");
    let e = guarded(fifo, move || mesh_refusal(urdf::load(&u, &no_ros())));
    assert!(
        matches!(&e, LoadError::UriRefused { reason, .. } if reason.contains("symbolic link")),
        "{e:?}"
    );
    // RON: an include and a mesh through link -> ../outside
    for text in [
        r#"(version: 1, nodes: [(name: "x", include: "link/part.gltf")])"#,
        r#"(version: 1, nodes: [(name: "x", mesh: Gltf(path: "link/part.gltf", mesh: 0))])"#,
    ] {
        write(&root.join("scene.ron"), text);
        match load(root.join("scene.ron"), &LoadOptions::default()) {
            Err(LoadError::Ron(RonError::Refused {
                source: TrustError::Refused { reference, reason },
                ..
            })) => {
                assert_eq!(reference, "link/part.gltf");
                assert!(reason.contains("symbolic link"), "{reason}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    // Lifted, the same include loads (the outside glTF is fine).
    let ok = load(
        root.join("scene.ron"),
        &LoadOptions::default().allowing_outside_root(true),
    )
    .unwrap();
    assert_eq!(ok.meshes.len(), 1);
}

#[test]
fn a_ron_include_is_a_gltf_file_never_a_urdf_or_ron_one() {
    let dir = tempfile::tempdir().unwrap();
    let outside = dir.path().join("outside/x.stl");
    let is_fifo = bait(&outside);
    let root = dir.path().join("scene");
    // A URDF inside the folder whose mesh points outside: including it cannot inherit
    // the escape, it is refused as not glTF before anything else is opened.
    write(
        &root.join("robot.urdf"),
        urdf_with_mesh(outside.to_str().unwrap()),
    );
    write(
        &root.join("scene.ron"),
        r#"(version: 1, nodes: [(name: "r", include: "robot.urdf")])"#,
    );
    let fifo = is_fifo.then(|| outside.clone());
    let p = root.join("scene.ron");
    let e = guarded(fifo, move || load(&p, &LoadOptions::default()));
    match e {
        Err(LoadError::Ron(RonError::Gltf { source, .. })) => {
            assert!(matches!(*source, LoadError::NotGltf { .. }), "{source:?}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn ron_files_including_themselves_or_each_other_are_errors_not_crashes() {
    let dir = tempfile::tempdir().unwrap();
    write(
        &dir.path().join("self.ron"),
        r#"(version: 1, nodes: [(name: "x", include: "self.ron")])"#,
    );
    write(
        &dir.path().join("a.ron"),
        r#"(version: 1, nodes: [(name: "a", include: "b.ron")])"#,
    );
    write(
        &dir.path().join("b.ron"),
        r#"(version: 1, nodes: [(name: "b", include: "a.ron")])"#,
    );
    for f in ["self.ron", "a.ron"] {
        let p = dir.path().join(f);
        // On a small stack: a recursion would overflow it.
        let r = std::thread::Builder::new()
            .stack_size(256 << 10)
            .spawn(move || load(&p, &LoadOptions::default()).map(|_| ()))
            .unwrap()
            .join()
            .unwrap();
        match r {
            Err(LoadError::Ron(RonError::Gltf { source, .. })) => {
                assert!(
                    matches!(*source, LoadError::NotGltf { .. }),
                    "{f}: {source:?}"
                )
            }
            other => panic!("{f}: {other:?}"),
        }
    }
}

#[test]
fn a_urdf_gltf_visual_reads_its_buffers_under_the_urdf_trust_root() {
    let dir = tempfile::tempdir().unwrap();
    let pkg = dir.path().join("pkg");
    write(
        &pkg.join("package.xml"),
        "<package><name>pkg</name></package>",
    );
    write(&pkg.join("urdf/r.urdf"), urdf_with_mesh("../meshes/m.gltf"));
    // The buffer climbs out of the glTF's folder but stays inside the package: fine.
    write(&pkg.join("shared/tri.bin"), triangle_bin());
    write(
        &pkg.join("meshes/m.gltf"),
        gltf_with_buffer("../shared/tri.bin"),
    );
    let r = urdf::load(pkg.join("urdf/r.urdf"), &no_ros()).unwrap();
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    assert!(r.scene.get::<armature_scenegraph::MeshRef>(r.root).is_ok());
    // Out of the package: the visual is refused, and the import fails.
    let outside = dir.path().join("outside/tri.bin");
    let is_fifo = bait(&outside);
    write(
        &pkg.join("meshes/m.gltf"),
        gltf_with_buffer("../../outside/tri.bin"),
    );
    let fifo = is_fifo.then(|| outside.clone());
    let u = pkg.join("urdf/r.urdf");
    let e = guarded(fifo, move || mesh_refusal(urdf::load(&u, &no_ros())));
    match e {
        LoadError::UriRefused { uri, .. } => assert_eq!(uri, "../../outside/tri.bin"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_image_uri_naming_a_fifo_or_a_folder_is_not_opened_for_the_summary() {
    // Inside the root, so trusted: the load's own read refuses what is not a regular
    // file, and the summary must not open it either (a FIFO would block).
    let dir = tempfile::tempdir().unwrap();
    let fifo_path = dir.path().join("tex/pipe.png");
    let is_fifo = bait(&fifo_path);
    std::fs::create_dir_all(dir.path().join("tex/folder.png")).unwrap();
    let gltf = dir.path().join("scene.gltf");
    write(
        &gltf,
        r#"{"asset": {"version": "2.0"},
            "images": [{"uri": "tex/pipe.png"}, {"uri": "tex/folder.png"}],
            "nodes": [{}], "scenes": [{"nodes": [0]}], "scene": 0}"#,
    );
    let fifo = is_fifo.then(|| fifo_path.clone());
    let g = gltf.clone();
    let loaded = guarded(fifo, move || load(&g, &LoadOptions::default()))
        .expect("images no texture uses do not fail the load");
    let summary = loaded.gltf.expect("a glTF load has a summary");
    for image in &summary.images {
        if is_fifo || image.uri.as_deref() == Some("tex/folder.png") {
            assert_eq!(image.encoded_bytes, None, "{image:?}");
            assert_eq!(image.header, None, "{image:?}");
        }
    }
}
