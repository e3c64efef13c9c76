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

fn refused(r: Result<armature_loader::Loaded, LoadError>, uri: &str) {
    match r {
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
    match load(dir.path().join("model.gltf"), &LoadOptions::default()) {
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
