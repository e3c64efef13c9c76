//! Every xacro case of ../shared/xacro-samples expands to the URDF ROS xacro 2.1.1
//! expands it to (compared as the samples' `xml_canon.py` compares: elements in order,
//! attributes unordered, values split on whitespace, numbers within 1e-9 relative), its
//! links are where Pinocchio puts them in three configurations, and every malformed
//! case is one line of error while its twin expands.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use armature_loader::LoadOptions;
use armature_loader::urdf::{self, UrdfOptions};
use armature_loader::xacro;
use armature_scenegraph::glam::Mat4;
use quick_xml::events::Event;
use serde_json::Value;

use armature_testdata::xacro_samples as samples;

/// A canonical element: tag, attributes (tokens), text tokens, child elements.
#[derive(Debug)]
struct Canon {
    tag: String,
    attrs: BTreeMap<String, Vec<String>>,
    text: Vec<String>,
    children: Vec<Canon>,
}

fn canon(xml: &str) -> Canon {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut stack: Vec<(Canon, String)> = Vec::new();
    loop {
        let ev = reader.read_event().expect("well-formed XML");
        match ev {
            Event::Start(ref s) | Event::Empty(ref s) => {
                let mut attrs = BTreeMap::new();
                for a in s.attributes() {
                    let a = a.unwrap();
                    let k = String::from_utf8(a.key.as_ref().to_vec()).unwrap();
                    if k == "xmlns" || k.starts_with("xmlns:") {
                        continue;
                    }
                    let v = a
                        .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                        .unwrap();
                    attrs.insert(k, v.split_whitespace().map(str::to_owned).collect());
                }
                let el = Canon {
                    tag: String::from_utf8(s.name().as_ref().to_vec()).unwrap(),
                    attrs,
                    text: Vec::new(),
                    children: Vec::new(),
                };
                if matches!(ev, Event::Empty(_)) {
                    stack.last_mut().unwrap().0.children.push(el);
                } else {
                    stack.push((el, String::new()));
                }
            }
            Event::End(_) => {
                let (mut el, text) = stack.pop().unwrap();
                el.text = text.split_whitespace().map(str::to_owned).collect();
                match stack.last_mut() {
                    Some(p) => p.0.children.push(el),
                    None => return el,
                }
            }
            Event::Text(t) => {
                if let Some(top) = stack.last_mut() {
                    top.1.push(' ');
                    top.1.push_str(&t.decode().unwrap());
                }
            }
            Event::GeneralRef(r) => {
                if let Some(top) = stack.last_mut() {
                    let s = match &*r.decode().unwrap() {
                        "lt" => "<",
                        "gt" => ">",
                        "amp" => "&",
                        "quot" => "\"",
                        "apos" => "'",
                        other => panic!("entity {other}"),
                    };
                    top.1.push_str(s);
                }
            }
            Event::CData(c) => {
                if let Some(top) = stack.last_mut() {
                    top.1.push(' ');
                    top.1.push_str(std::str::from_utf8(&c).unwrap());
                }
            }
            Event::Eof => panic!("no root element"),
            _ => {}
        }
    }
}

fn tok_eq(a: &str, b: &str) -> bool {
    if a == b {
        return true;
    }
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) if !a.contains(char::is_alphabetic) || a.contains(['e', 'E']) => {
            if x.is_infinite() || y.is_infinite() {
                return x == y;
            }
            (x - y).abs() <= 1e-9 * x.abs().max(y.abs()) + 1e-12
        }
        _ => false,
    }
}

fn toks_eq(a: &[String], b: &[String]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| tok_eq(x, y))
}

/// The first difference, as a path, or `None`.
fn diff(e: &Canon, a: &Canon, path: &str) -> Option<String> {
    let here = format!(
        "{path}/{}{}",
        e.tag,
        e.attrs
            .get("name")
            .map_or_else(String::new, |n| format!("[@name='{}']", n.join(" ")))
    );
    if e.tag != a.tag {
        return Some(format!("{path}: <{}> expected, got <{}>", e.tag, a.tag));
    }
    let ek: Vec<&String> = e.attrs.keys().collect();
    let ak: Vec<&String> = a.attrs.keys().collect();
    if ek != ak {
        return Some(format!("{here}: attributes {ek:?} expected, got {ak:?}"));
    }
    for (k, v) in &e.attrs {
        if !toks_eq(v, &a.attrs[k]) {
            return Some(format!("{here}/@{k}: {v:?} expected, got {:?}", a.attrs[k]));
        }
    }
    if !toks_eq(&e.text, &a.text) {
        return Some(format!(
            "{here}/text(): {:?} expected, got {:?}",
            e.text, a.text
        ));
    }
    for (x, y) in e.children.iter().zip(&a.children) {
        if let Some(d) = diff(x, y, &here) {
            return Some(d);
        }
    }
    if e.children.len() != a.children.len() {
        return Some(format!(
            "{here}: {} child elements expected, got {}",
            e.children.len(),
            a.children.len()
        ));
    }
    None
}

/// The options and environment of a case (`find`, `args`, `env`, `flags`).
fn case_options(dir: &Path, cases: &Value, case: &Value) -> (LoadOptions, HashMap<String, String>) {
    let description = &cases["descriptions"][case["description"].as_str().unwrap()];
    let mut opts = LoadOptions {
        ignore_ros_package_path: true,
        ..Default::default()
    };
    match case["find"].as_str().unwrap() {
        // ROS_PACKAGE_PATH is the process's; its equivalent here names each package
        // (tests/cli_xacro.rs runs a case through the variable itself).
        "package" | "ros_package_path" => {
            for (name, folder) in description["packages"].as_object().unwrap() {
                opts.package_paths
                    .insert(name.clone(), dir.join(folder.as_str().unwrap()));
            }
        }
        _ => {}
    }
    if let Some(args) = case["args"].as_object() {
        for (k, v) in args {
            opts.xacro_args
                .insert(k.clone(), v.as_str().unwrap().to_owned());
        }
    }
    if let Some(flags) = case["flags"].as_array() {
        opts.allow_outside_root = flags.iter().any(|f| f == "--allow-outside-root");
    }
    let env = case["env"]
        .as_object()
        .map(|e| {
            e.iter()
                .map(|(k, v)| (k.clone(), v.as_str().unwrap().to_owned()))
                .collect()
        })
        .unwrap_or_default();
    (opts, env)
}

fn cases(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("cases.json")).unwrap()).unwrap()
}

#[test]
fn every_case_expands_as_ros_xacro_does() {
    let Some(dir) = samples() else { return };
    let cases = cases(&dir);
    let list = cases["cases"].as_array().unwrap();
    assert!(list.len() >= 14);
    let mut failures = Vec::new();
    for case in list {
        let id = case["id"].as_str().unwrap();
        let (opts, env) = case_options(&dir, &cases, case);
        let file = dir.join(case["file"].as_str().unwrap());
        let got = match xacro::expand_with_env(&file, &opts, |k| env.get(k).cloned()) {
            Ok(e) => e,
            Err(e) => {
                failures.push(format!("{id}: {e}"));
                continue;
            }
        };
        let expected = std::fs::read_to_string(dir.join(format!("expected/{id}.urdf")))
            .unwrap()
            .replace("@XACRO_SAMPLES@", &dir.display().to_string());
        if let Some(d) = diff(&canon(&expected), &canon(&got.urdf), "") {
            failures.push(format!("{id}: {d}"));
            continue;
        }
        // The poses of every link, in three configurations.
        let imported = urdf::from_str(
            &got.urdf,
            Some(file.parent().unwrap()),
            &UrdfOptions {
                load_meshes: false,
                ..Default::default()
            },
        )
        .unwrap_or_else(|e| panic!("{id}: {e}"));
        for config in ["zero", "1", "2"] {
            let exp: Value = serde_json::from_str(
                &std::fs::read_to_string(dir.join(format!("expected/{id}.{config}.json"))).unwrap(),
            )
            .unwrap();
            let mut robot = imported.robot().unwrap();
            let mut q = robot.positions().to_vec();
            for j in exp["joints"].as_array().unwrap() {
                if !j["mimic"].is_null() {
                    continue;
                }
                let name = j["name"].as_str().unwrap();
                let i = robot.joints()[robot.joint(name).unwrap()].q_index.unwrap();
                q[i] = exp["q"][j["q_index"].as_u64().unwrap() as usize]
                    .as_f64()
                    .unwrap() as f32;
            }
            robot.set_positions_unchecked(&q).unwrap();
            let poses = robot.forward_kinematics().to_vec();
            for l in exp["links"].as_array().unwrap() {
                let name = l["name"].as_str().unwrap();
                let li = robot
                    .link(name)
                    .unwrap_or_else(|| panic!("{id}: no link {name}"));
                let got = Mat4::from(poses[li]).to_cols_array();
                for (k, w) in l["world"].as_array().unwrap().iter().enumerate() {
                    let w = w.as_f64().unwrap() as f32;
                    assert!(
                        (got[k] - w).abs() <= 1e-5 * w.abs().max(1.0),
                        "{id}.{config}: link {name} entry {k}: {} vs {w}",
                        got[k]
                    );
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn malformed_cases_fail_in_one_line_and_their_twins_expand() {
    let Some(dir) = samples() else { return };
    let cases = cases(&dir);
    for case in cases["malformed"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let (opts, env) = case_options(&dir, &cases, case);
        let file = dir.join(case["file"].as_str().unwrap());
        let err = xacro::expand_with_env(&file, &opts, |k| env.get(k).cloned())
            .expect_err(id)
            .to_string();
        assert!(!err.contains('\n'), "{id}: {err}");
        assert!(err.contains(".xacro:"), "{id}: names the file: {err}");
        let (opts, env) = case_options(&dir, &cases, &{
            let mut c = case.clone();
            let twin = case["twin"].clone();
            c["args"] = twin["args"].clone();
            c["env"] = twin["env"].clone();
            c
        });
        xacro::expand_with_env(&file, &opts, |k| env.get(k).cloned())
            .unwrap_or_else(|e| panic!("{id} twin: {e}"));
    }
}
