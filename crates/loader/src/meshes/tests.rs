//! Unit tests of the mesh readers, on files written here (values computed by hand).

use std::path::Path;

use glam::Vec3;
use proptest::prelude::*;

use super::*;

fn no_nested(_: &str, _: &Path) -> Result<Vec<u8>, LoadError> {
    panic!("no nested file expected")
}

fn read_as(bytes: &[u8], name: &str, frame: Frame) -> Result<MeshRead, MeshError> {
    let format = MeshFormat::from_extension(name.rsplit('.').next().unwrap()).unwrap();
    read(
        bytes,
        Path::new(name),
        format,
        frame,
        &Budget::new(1 << 30),
        256,
        &mut no_nested,
    )
}

/// Every corner position of every part, placed.
fn placed(read: &MeshRead) -> Vec<Vec3> {
    read.parts
        .iter()
        .flat_map(|p| {
            p.primitive
                .positions
                .iter()
                .map(move |v| p.placement.transform_point3(*v))
        })
        .collect()
}

const ASCII_STL: &str = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 2 0\nendloop\nendfacet\nendsolid t\n";

fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend_from_slice(&[0u8; 12]);
        for v in t {
            for c in v {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

#[test]
fn ascii_and_binary_stl_give_the_same_triangle() {
    let a = read_as(ASCII_STL.as_bytes(), "t.stl", Frame::Rviz).unwrap();
    let b = read_as(
        &binary_stl(&[[[0., 0., 0.], [1., 0., 0.], [0., 2., 0.]]]),
        "t.stl",
        Frame::Rviz,
    )
    .unwrap();
    for r in [&a, &b] {
        assert_eq!(r.parts.len(), 1);
        assert_eq!(
            placed(r),
            vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, 2.0, 0.0)]
        );
        // Counter-clockwise seen from +z: the normal is +z.
        assert!(r.parts[0].primitive.normals.iter().all(|n| *n == Vec3::Z));
        assert!(r.parts[0].material.is_none());
    }
}

#[test]
fn a_binary_stl_whose_header_starts_with_solid_is_read_as_binary() {
    let mut b = binary_stl(&[[[0., 0., 0.], [1., 0., 0.], [0., 2., 0.]]]);
    b[..11].copy_from_slice(b"solid part ");
    let r = read_as(&b, "t.stl", Frame::Rviz).unwrap();
    assert_eq!(
        placed(&r),
        vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, 2.0, 0.0)]
    );
}

#[test]
fn a_truncated_binary_stl_is_malformed() {
    let mut b = binary_stl(&[[[0., 0., 0.], [1., 0., 0.], [0., 2., 0.]]]);
    b.truncate(100);
    assert!(matches!(
        read_as(&b, "t.stl", Frame::Rviz),
        Err(MeshError::Malformed(_))
    ));
}

#[test]
fn obj_parts_take_their_mtl_colours_through_the_open_callback() {
    let obj = b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl red\nf 1 2 3 4\n";
    let mtl = b"newmtl red\nKd 1 0 0\n";
    let mut asked = Vec::new();
    let mut open = |written: &str, base: &Path| -> Result<Vec<u8>, LoadError> {
        asked.push((written.to_owned(), base.to_owned()));
        Ok(mtl.to_vec())
    };
    let r = read(
        obj,
        Path::new("dir/part.obj"),
        MeshFormat::Obj,
        Frame::Rviz,
        &Budget::new(1 << 30),
        256,
        &mut open,
    )
    .unwrap();
    assert_eq!(asked, vec![("m.mtl".to_owned(), "dir".into())]);
    assert_eq!(r.parts.len(), 1);
    // A quad: two triangles.
    assert_eq!(r.parts[0].primitive.positions.len(), 6);
    let m = r.parts[0].material.as_ref().expect("the mtl's material");
    assert_eq!(m.base_color, glam::Vec4::new(1.0, 0.0, 0.0, 1.0));
    assert_eq!(m.name.as_deref(), Some("red"));
}

#[test]
fn an_obj_whose_mtl_is_refused_is_refused() {
    let obj = b"mtllib ../outside.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
    let mut open = |written: &str, _: &Path| -> Result<Vec<u8>, LoadError> {
        Err(LoadError::UriRefused {
            uri: written.to_owned(),
            reason: "outside".into(),
        })
    };
    let r = read(
        obj,
        Path::new("dir/part.obj"),
        MeshFormat::Obj,
        Frame::Rviz,
        &Budget::new(1 << 30),
        256,
        &mut open,
    );
    assert!(matches!(
        r,
        Err(MeshError::Refused(LoadError::UriRefused { .. }))
    ));
}

/// A COLLADA file: one triangle geometry with two material groups, instanced by two
/// nodes (one under a translated and rotated parent, one scaled by a matrix).
fn dae(up: &str, meter: &str) -> String {
    format!(
        r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>2020-01-01T00:00:00</created><modified>2020-01-01T00:00:00</modified><unit name="cm" meter="{meter}"/><up_axis>{up}</up_axis></asset>
  <library_effects>
    <effect id="red-fx"><profile_COMMON><technique sid="t"><phong>
      <diffuse><color>1 0 0 1</color></diffuse></phong></technique></profile_COMMON></effect>
    <effect id="blue-fx"><profile_COMMON><technique sid="t"><lambert>
      <diffuse><color>0 0 1 1</color></diffuse></lambert></technique></profile_COMMON></effect>
  </library_effects>
  <library_materials>
    <material id="red" name="Red"><instance_effect url="#red-fx"/></material>
    <material id="blue" name="Blue"><instance_effect url="#blue-fx"/></material>
  </library_materials>
  <library_geometries>
    <geometry id="g"><mesh>
      <source id="p"><float_array id="pa" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
        <technique_common><accessor source="#pa" count="4" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
      <triangles material="m1" count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
      <polylist material="m2" count="1"><input semantic="VERTEX" source="#v" offset="0"/><vcount>3</vcount><p>0 1 3</p></polylist>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="s">
      <node id="parent"><translate>10 0 0</translate><rotate>0 0 1 90</rotate>
        <node id="child"><instance_geometry url="#g"><bind_material><technique_common>
          <instance_material symbol="m1" target="#red"/><instance_material symbol="m2" target="#blue"/>
        </technique_common></bind_material></instance_geometry></node>
      </node>
      <node id="scaled"><matrix>2 0 0 0 0 2 0 5 0 0 2 0 0 0 0 1</matrix>
        <instance_geometry url="#g"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##
    )
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn collada_nodes_place_each_instance_and_groups_keep_their_materials() {
    let r = read_as(dae("Z_UP", "0.01").as_bytes(), "d.dae", Frame::Rviz).unwrap();
    // Two instances × two groups.
    assert_eq!(r.parts.len(), 4);
    let colors: Vec<Option<glam::Vec4>> = r
        .parts
        .iter()
        .map(|p| p.material.as_ref().map(|m| m.base_color))
        .collect();
    assert_eq!(
        colors,
        vec![
            Some(glam::Vec4::new(1., 0., 0., 1.)),
            Some(glam::Vec4::new(0., 0., 1., 1.)),
            None,
            None
        ]
    );
    assert_eq!(
        r.parts[0].material.as_ref().unwrap().name.as_deref(),
        Some("Red")
    );
    // Under the parent: Rz(90°) then +10 x: (1,0,0) → (10,1,0); (0,1,0) → (9,0,0);
    // then the file's unit, centimetres (as RViz, the unit is kept; the up axis is not).
    let p = &r.parts[0];
    let world: Vec<Vec3> = p
        .primitive
        .positions
        .iter()
        .map(|v| p.placement.transform_point3(*v))
        .collect();
    assert!(close(world[0], Vec3::new(10., 0., 0.) * 0.01));
    assert!(close(world[1], Vec3::new(10., 1., 0.) * 0.01));
    assert!(close(world[2], Vec3::new(9., 0., 0.) * 0.01));
    // The matrix is written row by row: scale 2, then +5 y.
    let p = &r.parts[3];
    let v = p.placement.transform_point3(p.primitive.positions[2]);
    assert!(close(v, Vec3::new(0., 5., 2.) * 0.01), "{v}");
    assert_eq!(r.up_axis, Some(UpAxis::Z));
}

#[test]
fn collada_unit_is_kept_as_rviz_keeps_it_and_the_up_axis_honoured_by_the_specification() {
    let text = dae("Z_UP", "0.01");
    let raw = placed(&read_as(text.as_bytes(), "d.dae", Frame::Rviz).unwrap());
    let spec = placed(&read_as(text.as_bytes(), "d.dae", Frame::Specification).unwrap());
    let unscaled = placed(&read_as(dae("Z_UP", "1").as_bytes(), "d.dae", Frame::Rviz).unwrap());
    assert_eq!(raw.len(), spec.len());
    for ((r, s), u) in raw.iter().zip(&spec).zip(&unscaled) {
        // RViz: centimetres to metres, the axes as written.
        assert!(close(*r, *u * 0.01), "{r} vs {u}");
        // The specification: z up to y up too: (x, y, z) → (x, z, −y).
        let want = Vec3::new(r.x, r.z, -r.y);
        assert!(close(*s, want), "{s} vs {want}");
    }
    let y_up =
        placed(&read_as(dae("Y_UP", "1").as_bytes(), "d.dae", Frame::Specification).unwrap());
    let y_raw = placed(&read_as(dae("Y_UP", "1").as_bytes(), "d.dae", Frame::Rviz).unwrap());
    assert_eq!(y_up, y_raw);
}

/// The turn `--collada-up-axis honor` gives a mesh inside a URDF, by the COLLADA
/// specification's axes: Y_UP's up (+y) becomes +z and its viewer axis (+z) −y; X_UP's
/// up (+x) becomes +z and its right (−y) +x.
#[test]
fn declared_up_axes_turn_to_z_up() {
    let y = UpAxis::Y.to_z_up();
    assert!(close(y.transform_vector3(Vec3::Y), Vec3::Z));
    assert!(close(y.transform_vector3(Vec3::Z), -Vec3::Y));
    assert!(close(y.transform_vector3(Vec3::X), Vec3::X));
    let x = UpAxis::X.to_z_up();
    assert!(close(x.transform_vector3(Vec3::X), Vec3::Z));
    assert!(close(x.transform_vector3(-Vec3::Y), Vec3::X));
    assert!(close(x.transform_vector3(Vec3::Z), -Vec3::Y));
    assert_eq!(UpAxis::Z.to_z_up(), glam::Affine3A::IDENTITY);
    let read = read_as(dae("Y_UP", "1").as_bytes(), "d.dae", Frame::Rviz).unwrap();
    assert_eq!(read.up_axis.map(UpAxis::name), Some("Y_UP"));
    let stl = read_as(ASCII_STL.as_bytes(), "t.stl", Frame::Rviz).unwrap();
    assert_eq!(stl.up_axis, None);
}

#[test]
fn collada_1_4_0_reads_like_1_4_1() {
    let text = dae("Y_UP", "1").replace("version=\"1.4.1\"", "version=\"1.4.0\"");
    assert_eq!(
        read_as(text.as_bytes(), "d.dae", Frame::Rviz)
            .unwrap()
            .parts
            .len(),
        4
    );
}

#[test]
fn collada_bad_indices_and_cycles_are_malformed_not_panics() {
    let text = dae("Y_UP", "1").replace("<p>0 1 2</p>", "<p>0 1 9</p>");
    assert!(matches!(
        read_as(text.as_bytes(), "d.dae", Frame::Rviz),
        Err(MeshError::Malformed(m)) if m.contains("index 9")
    ));
    let cyclic = dae("Y_UP", "1").replace(
        r##"<node id="scaled">"##,
        r##"<node id="loop"><instance_node url="#loop"/></node><node id="scaled">"##,
    );
    let r = read_as(cyclic.as_bytes(), "d.dae", Frame::Rviz);
    assert!(matches!(
        r,
        Err(MeshError::Malformed(m)) if m.contains("instance_node")
    ));
    let deep = format!(
        "<COLLADA>{}{}</COLLADA>",
        "<a>".repeat(300),
        "</a>".repeat(300)
    );
    assert!(matches!(
        read_as(deep.as_bytes(), "d.dae", Frame::Rviz),
        Err(MeshError::Malformed(_))
    ));
}

#[test]
fn the_budget_is_checked_before_parsing_and_building() {
    let text = dae("Y_UP", "1");
    let r = read(
        text.as_bytes(),
        Path::new("d.dae"),
        MeshFormat::Collada,
        Frame::Rviz,
        &Budget::new(1000),
        256,
        &mut no_nested,
    );
    assert!(matches!(r, Err(MeshError::Budget(b)) if b.limit == 1000));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Whatever the bytes, each reader returns parts or an error, never panics.
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400), cut in 0usize..3000) {
        for name in ["x.stl", "x.obj", "x.dae"] {
            let _ = read_as(&bytes, name, Frame::Specification);
        }
        // Truncations and byte flips of a valid COLLADA file.
        let text = dae("Z_UP", "0.5");
        let mut b = text.as_bytes().to_vec();
        b.truncate(cut.min(b.len()));
        let _ = read_as(&b, "x.dae", Frame::Specification);
        let mut flipped = text.into_bytes();
        if !bytes.is_empty() {
            let i = cut % flipped.len();
            flipped[i] = bytes[0];
        }
        let _ = read_as(&flipped, "x.dae", Frame::Specification);
    }
}
