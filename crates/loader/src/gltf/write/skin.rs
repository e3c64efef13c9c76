//! Writing skins: the skinning attributes of primitives (JOINTS_n as unsigned shorts,
//! WEIGHTS_n as floats), every skin of the scene's assets with its inverse bind matrices,
//! and each mesh node's `skin`.
//!
//! A skin with a joint that is not a node of the scene
//! ([`SkinJoint::Fixed`]) is not written (glTF joints are nodes), nor is a node's
//! [`SkinRef`] to it; each is a warning naming it.

use std::collections::HashMap;

use armature_scenegraph::{NodeId, Primitive, Scene, SkinJoint, SkinRef};
use serde_json::{Map, Value, json};

use super::{ARRAY_BUFFER, Builder, FLOAT, UNSIGNED_SHORT};

impl Builder {
    /// JOINTS_0/WEIGHTS_0 (and JOINTS_1/WEIGHTS_1) of `p` into `attrs`.
    pub(super) fn skin_attributes(&mut self, p: &Primitive, attrs: &mut Map<String, Value>) {
        let sets = [
            ("JOINTS_0", &p.joints, "WEIGHTS_0", &p.weights),
            ("JOINTS_1", &p.joints_1, "WEIGHTS_1", &p.weights_1),
        ];
        for (jname, joints, wname, weights) in sets {
            if joints.is_empty() || weights.is_empty() {
                continue;
            }
            attrs.insert(jname.into(), json!(self.joint_indices(joints)));
            let w: Vec<[f32; 4]> = weights.iter().map(|v| v.to_array()).collect();
            attrs.insert(wname.into(), json!(self.floats(&w, false)));
        }
    }

    /// A VEC4 accessor of unsigned shorts.
    fn joint_indices(&mut self, joints: &[[u16; 4]]) -> usize {
        let bytes: Vec<u8> = joints
            .iter()
            .flatten()
            .flat_map(|j| j.to_le_bytes())
            .collect();
        let view = self.view(&bytes, Some(ARRAY_BUFFER));
        self.accessors.push(json!({
            "bufferView": view, "componentType": UNSIGNED_SHORT,
            "count": joints.len(), "type": "VEC4"
        }));
        self.accessors.len() - 1
    }

    /// Every skin whose joints are all written nodes, in asset order.
    pub(super) fn write_skins(&mut self, scene: &Scene, index: &HashMap<NodeId, usize>) {
        for (id, skin) in scene.assets.skins.iter() {
            let name = skin.name.as_deref().unwrap_or("(unnamed)");
            let joints: Option<Vec<usize>> = skin
                .joints
                .iter()
                .map(|j| match j {
                    SkinJoint::Node(n) => index.get(n).copied(),
                    SkinJoint::Fixed(_) => None,
                })
                .collect();
            let Some(joints) = joints.filter(|j| !j.is_empty()) else {
                self.warnings.push(format!(
                    "skin {name}: not written: some joint is not a node of the scene (glTF joints are nodes)"
                ));
                continue;
            };
            let ibm: Vec<[f32; 16]> = (0..joints.len())
                .map(|j| skin.inverse_bind(j).to_cols_array())
                .collect();
            let bytes: Vec<u8> = ibm.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
            let view = self.view(&bytes, None);
            self.accessors.push(json!({
                "bufferView": view, "componentType": FLOAT, "count": ibm.len(), "type": "MAT4"
            }));
            let mut s = json!({"joints": joints, "inverseBindMatrices": self.accessors.len() - 1});
            if let Some(n) = &skin.name {
                s["name"] = json!(n);
            }
            if let Some(k) = skin.skeleton.and_then(|k| index.get(&k)) {
                s["skeleton"] = json!(k);
            }
            self.skin_index.insert(id, self.skins.len());
            self.skins.push(s);
        }
    }

    /// A node's `skin`, or a warning when its skin was not written.
    pub(super) fn node_skin(
        &mut self,
        n: &mut Map<String, Value>,
        scene: &Scene,
        id: NodeId,
        i: usize,
    ) {
        let Ok(SkinRef(s)) = scene.get::<SkinRef>(id) else {
            return;
        };
        match self.skin_index.get(s) {
            Some(k) if n.contains_key("mesh") => {
                n.insert("skin".into(), json!(k));
            }
            _ => self.warnings.push(format!(
                "node {i}: its skin is not written (see the skin's warning); the mesh is written unskinned"
            )),
        }
    }
}
