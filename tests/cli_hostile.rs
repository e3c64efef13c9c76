//! Issue 20, "Hostile files, round two", as the CLI meets them: every refusal is one line
//! naming the file on every subcommand, a COLLADA file instancing one node a million
//! times renders (its parts merged) without a partial file left, a trajectory over the
//! size limit is refused from its size, and under an address-space limit (`ulimit -v`)
//! a file the allocator could not hold is refused by the budget instead of aborting.
#![cfg(feature = "cli")]

use std::path::Path;
use std::process::{Command, Output};

use armature_testdata::armature_cli;

use armature_testdata::succeeded_on_adapter;

fn armature(dir: &Path, args: &[&str]) -> Output {
    armature_cli!().current_dir(dir).run(args)
}

/// The run failed with one `error:` line naming `file`; returns the line.
fn refused_naming(out: &Output, file: &str) -> String {
    armature_testdata::sole_error_line(out, file)
}

#[test]
fn gltf_load_errors_name_the_file_on_every_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("cycle.gltf"),
        r#"{"asset": {"version": "2.0"}, "nodes": [{"children": [1]}, {"children": [0]}]}"#,
    )
    .unwrap();
    for args in [
        vec!["inspect", "cycle.gltf"],
        vec!["convert", "cycle.gltf", "out.ron"],
        vec!["render", "cycle.gltf", "-o", "out.png"],
    ] {
        let out = armature(dir.path(), &args);
        let line = refused_naming(&out, "cycle.gltf");
        assert!(
            line.ends_with("the node hierarchy has a cycle through node 0"),
            "{args:?}: {line}"
        );
        // Named once, not once per layer.
        assert_eq!(line.matches("cycle.gltf").count(), 1, "{args:?}: {line}");
    }
    assert!(!dir.path().join("out.ron").exists());
    assert!(!dir.path().join("out.png").exists());
}

/// A COLLADA file whose nodes each instance the next one twice, `levels` deep, the last
/// drawing one triangle: 2^levels instances of it.
fn doubling_dae(levels: usize) -> String {
    let mut nodes = String::new();
    for i in 1..levels {
        nodes.push_str(&format!(
            r##"<node id="n{i}"><instance_node url="#n{}"/><instance_node url="#n{}"/></node>"##,
            i + 1,
            i + 1
        ));
    }
    nodes.push_str(&format!(
        r##"<node id="n{levels}"><translate>1 0 0</translate><instance_geometry url="#g"/></node>"##
    ));
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>2026-01-01T00:00:00</created><modified>2026-01-01T00:00:00</modified><unit meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_nodes>{nodes}</library_nodes>
  <library_visual_scenes><visual_scene id="s"><node id="n0"><instance_node url="#n1"/><instance_node url="#n1"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##
    )
}

#[test]
fn a_collada_file_instancing_one_node_many_times_renders_as_one_primitive() {
    let dir = tempfile::tempdir().unwrap();
    // 2^12 instances of the triangle (the root doubles, then 11 levels).
    std::fs::write(dir.path().join("many.dae"), doubling_dae(12)).unwrap();
    let out = armature(dir.path(), &["inspect", "many.dae", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("strict JSON");
    let mesh = &json["meshes"][0];
    assert_eq!(mesh["primitive_count"], 1, "{mesh}");
    assert_eq!(mesh["vertex_count"], (1 << 12) * 3, "{mesh}");
    let out = armature(
        dir.path(),
        &["render", "many.dae", "-o", "many.png", "--size", "64x64"],
    );
    if !succeeded_on_adapter(&out) {
        return;
    }
    assert!(
        std::fs::metadata(dir.path().join("many.png"))
            .unwrap()
            .len()
            > 0
    );
    // 2^64 instances: refused in one line, and no partial file left behind.
    std::fs::write(dir.path().join("bomb.dae"), doubling_dae(64)).unwrap();
    let out = armature(dir.path(), &["render", "bomb.dae", "-o", "bomb.png"]);
    refused_naming(&out, "bomb.dae");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("partial") || n == "bomb.png")
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

const ARM: &str = r#"<robot name="arm">
  <link name="base"><visual><geometry><box size="1 1 1"/></geometry></visual></link><link name="upper"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
</robot>"#;

#[test]
fn a_trajectory_over_the_size_limit_is_refused_from_its_size() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("arm.urdf"), ARM).unwrap();
    // A sparse file of 2 GiB: never read.
    let big = std::fs::File::create(dir.path().join("big.csv")).unwrap();
    big.set_len(2 << 30).unwrap();
    let out = armature(
        dir.path(),
        &[
            "render",
            "arm.urdf",
            "--trajectory",
            "big.csv",
            "-o",
            "arm.gif",
        ],
    );
    let line = refused_naming(&out, "big.csv");
    assert!(line.contains("over the limit"), "{line}");
    assert!(!dir.path().join("arm.gif").exists());
}

#[cfg(target_os = "linux")]
#[test]
fn under_an_address_space_limit_the_budget_refuses_what_the_allocator_could_not_hold() {
    let dir = tempfile::tempdir().unwrap();
    // Two planes of about 0.94 GB of vertices and indices each: within the 2 GiB
    // default budget, over 60 % of a 2 GB address space.
    std::fs::write(
        dir.path().join("plane.ron"),
        "(version: 1, nodes: [(name: \"floor\", mesh: Plane(size: (1, 1), subdivisions: 4095)), (name: \"wall\", mesh: Plane(size: (1, 1), subdivisions: 4094))])",
    )
    .unwrap();
    let bin = env!("CARGO_BIN_EXE_armature");
    let out = Command::new("sh")
        .current_dir(dir.path())
        .arg("-c")
        .arg(format!(
            "ulimit -v 2000000 && exec '{bin}' inspect plane.ron"
        ))
        .output()
        .unwrap();
    let line = refused_naming(&out, "plane.ron");
    assert!(line.contains("memory budget"), "{line}");
}
