"""Issue 21 from Python: `armature.load`'s keyword arguments for the CLI's loading flags
(`collada_up_axis`, `collision`, `variant`, `mjcf_groups`), validated as the library
validates them, and joint refusals in the library's (the CLI's) words."""

import pathlib

import numpy as np
import pytest

import armature

# One triangle (0,0,0), (1,0,0), (0,2,3) in units of `meter` metres, declaring `up`.
DAE = """<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>2020-01-01T00:00:00</created><modified>2020-01-01T00:00:00</modified><unit name="u" meter="{meter}"/><up_axis>{up}</up_axis></asset>
  <library_geometries>
    <geometry id="g"><mesh>
      <source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 2 3</float_array>
        <technique_common><accessor source="#pa" count="3" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
      <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"""


def write(dir: pathlib.Path, name: str, text: str) -> pathlib.Path:
    p = dir / name
    p.write_text(text)
    return p


def bounds(s):
    lo, hi = s.bounds()
    return np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)


def test_collada_up_axis_rviz_draws_raw_axes_and_honor_turns_z_up_keeping_the_unit(tmp_path):
    write(tmp_path, "head.dae", DAE.format(meter="0.01", up="Y_UP"))
    urdf = write(
        tmp_path,
        "bot.urdf",
        '<robot name="bot"><link name="head"><visual><geometry>'
        '<mesh filename="head.dae"/></geometry></visual></link></robot>',
    )
    # The default is RViz's: raw coordinates, centimetres scaled to metres.
    for s in (armature.load(urdf, quiet=True), armature.load(urdf, collada_up_axis="rviz", quiet=True)):
        lo, hi = bounds(s)
        np.testing.assert_allclose(lo, [0, 0, 0], atol=1e-6)
        np.testing.assert_allclose(hi, [0.01, 0.02, 0.03], atol=1e-6)
        assert any("--collada-up-axis honor" in w for w in s.warnings), s.warnings
    # Honoured: Y_UP -> z-up, (x, y, z) -> (x, -z, y), the unit kept; no hint.
    s = armature.load(urdf, collada_up_axis="honor")
    lo, hi = bounds(s)
    np.testing.assert_allclose(lo, [0, -0.03, 0], atol=1e-6)
    np.testing.assert_allclose(hi, [0.01, 0, 0.02], atol=1e-6)
    assert s.warnings == []
    # Anything else is the library's refusal, naming both values.
    with pytest.raises(armature.LoadError, match='rviz or honor .*not "z_up"'):
        armature.load(urdf, collada_up_axis="z_up")
    with pytest.raises(TypeError):
        armature.load(urdf, collada_up_axis=1)


def test_collision_draws_each_links_collision_geometry_instead_of_its_visuals(tmp_path):
    urdf = write(
        tmp_path,
        "bot.urdf",
        '<robot name="bot"><link name="base">'
        '<visual><geometry><box size="1 1 1"/></geometry></visual>'
        '<collision><origin xyz="0 0 1"/><geometry><box size="4 2 2"/></geometry></collision>'
        "</link></robot>",
    )
    lo, hi = bounds(armature.load(urdf))
    np.testing.assert_allclose(lo, [-0.5, -0.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(hi, [0.5, 0.5, 0.5], atol=1e-6)
    lo, hi = bounds(armature.load(urdf, collision=True))
    np.testing.assert_allclose(lo, [-2, -1, 0], atol=1e-6)
    np.testing.assert_allclose(hi, [2, 1, 2], atol=1e-6)
    # A robot without collision geometry has nothing to draw then.
    bare = write(
        tmp_path,
        "bare.urdf",
        '<robot name="b"><link name="a"><visual><geometry><box size="1 1 1"/></geometry></visual></link></robot>',
    )
    assert armature.load(bare, collision=True).bounds() is None


VARIANTS = """{
  "asset": {"version": "2.0"},
  "extensionsUsed": ["KHR_materials_variants"],
  "extensions": {"KHR_materials_variants": {"variants": [{"name": "red"}, {"name": "blue"}]}},
  "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "materials": [{"name": "plain"}, {"name": "red"}, {"name": "blue"}],
  "meshes": [{"primitives": [
    {"attributes": {"POSITION": 0}, "material": 0,
     "extensions": {"KHR_materials_variants": {"mappings": [
       {"material": 1, "variants": [0]}, {"material": 2, "variants": [1]}]}}}
  ]}],
  "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}]
}"""


def test_variant_selects_a_material_variant_and_an_unknown_one_is_refused(tmp_path):
    path = write(tmp_path, "v.gltf", VARIANTS)

    def material(s):
        doc = s.inspect()
        return [p["material"] for m in doc["meshes"] for p in m["primitives"]]

    plain = material(armature.load(path))
    blue = material(armature.load(path, variant="blue"))
    assert plain != blue
    assert blue == material(armature.load(path, variant="blue"))
    with pytest.raises(armature.LoadError, match="green"):
        armature.load(path, variant="green")


MJCF = """<mujoco><worldbody>
  <geom name="visual" type="box" size="1 1 1" group="1"/>
  <geom name="collider" type="box" size="3 3 3" group="3"/>
</worldbody></mujoco>"""


def test_mjcf_groups_keeps_those_geom_groups_and_is_refused_for_other_files(tmp_path):
    xml = write(tmp_path, "m.xml", MJCF)
    np.testing.assert_allclose(bounds(armature.load(xml))[1], [3, 3, 3], atol=1e-6)
    np.testing.assert_allclose(bounds(armature.load(xml, mjcf_groups=[0, 1, 2]))[1], [1, 1, 1], atol=1e-6)
    urdf = write(tmp_path, "r.urdf", '<robot name="r"><link name="a"/></robot>')
    with pytest.raises(armature.LoadError, match="mjcf_groups applies to MJCF models.*URDF"):
        armature.load(urdf, mjcf_groups=[0])


def test_joint_refusals_are_the_librarys_a_mimic_names_its_leader_and_no_movable_joints_says_so(tmp_path):
    urdf = write(
        tmp_path,
        "grip.urdf",
        """<robot name="grip"><link name="base"/><link name="left"/><link name="right"/><link name="tip"/>
  <joint name="finger" type="prismatic"><parent link="base"/><child link="left"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="finger_mirror" type="prismatic"><parent link="base"/><child link="right"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/><mimic joint="finger"/></joint>
  <joint name="weld" type="fixed"><parent link="left"/><child link="tip"/></joint>
</robot>""",
    )
    s = armature.load(urdf)
    cases = {
        "finger_mirror": 'joint "finger_mirror" mimics "finger" and follows it: set "finger" instead',
        "weld": 'joint "weld" is fixed: it has no position to set',
        "thumb": 'the scene has no joint named "thumb" (movable joints: finger)',
    }
    for name, message in cases.items():
        with pytest.raises(ValueError) as e:
            s.set_joints({name: 0.01})
        assert str(e.value) == message
    fixed = write(
        tmp_path,
        "fixed.urdf",
        '<robot name="f"><link name="a"/><link name="b"/><joint name="w" type="fixed">'
        '<parent link="a"/><child link="b"/></joint></robot>',
    )
    with pytest.raises(ValueError) as e:
        armature.load(fixed).set_joints({"elbow": 1.0})
    assert str(e.value) == 'the scene has no joint named "elbow" (it has no movable joints)'
