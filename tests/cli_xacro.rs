//! `.xacro` files on the command line: `convert robot.urdf.xacro robot.urdf` writes the
//! expansion, `inspect --xacro-arg NAME=VALUE` (with `--package` and
//! `ROS_PACKAGE_PATH` for `$(find)`) poses the links where Pinocchio puts them, and
//! every malformed or hostile file is one error line naming its file and line.

use std::path::{Path, PathBuf};
use std::process::Output;

use armature_testdata::armature_cli;
use std::time::{Duration, Instant};

use serde_json::Value;

fn armature(args: &[&str], env: &[(&str, &str)]) -> Output {
    let cli = armature_cli!().env_remove("ROS_PACKAGE_PATH");
    env.iter().fold(cli, |c, (k, v)| c.env(k, v)).run(args)
}

use armature_testdata::xacro_samples as samples;

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Exit status 1 and one `error:` line containing `needle`.
fn one_error_line(out: &Output, needle: &str) -> String {
    armature_testdata::error_line(out, needle)
}

#[test]
fn convert_writes_the_expansion_as_urdf() {
    let Some(dir) = samples() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out_file = tmp.path().join("pr2.urdf");
    let input = dir.join("pr2/pr2_description/robots/pr2.urdf.xacro");
    let out = armature(
        &[
            "convert",
            input.to_str().unwrap(),
            out_file.to_str().unwrap(),
            "--quiet",
        ],
        &[],
    );
    ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("wrote") && stderr.contains("88 nodes"),
        "{stderr}"
    );
    let written = std::fs::read_to_string(&out_file).unwrap();
    assert!(
        written.starts_with("<?xml version=\"1.0\" ?>\n<!-- ="),
        "{}",
        &written[..80]
    );
    // The same links as ROS xacro's expansion, in the same order.
    let links = |s: &str| -> Vec<String> {
        s.match_indices("<link name=\"")
            .map(|(i, _)| {
                let rest = &s[i + 12..];
                rest[..rest.find('"').unwrap()].to_owned()
            })
            .collect()
    };
    let expected = std::fs::read_to_string(dir.join("expected/pr2.urdf")).unwrap();
    assert_eq!(links(&written), links(&expected));
    // The written URDF loads as URDF.
    let out = armature(
        &["inspect", out_file.to_str().unwrap(), "--json", "--quiet"],
        &[],
    );
    let v: Value = serde_json::from_str(&ok(&out)).unwrap();
    assert_eq!(v["nodes"].as_array().unwrap().len(), 88);
}

#[test]
fn inspect_takes_xacro_args_and_finds_packages_through_ros_package_path() {
    let Some(dir) = samples() else { return };
    let input = dir.join("ros2_control_demos/ros2_control_demo_example_7/urdf/r6bot.urdf.xacro");
    let rpp = dir.join("ros2_control_demos");
    let exp: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("expected/r6bot_prefixed.1.json")).unwrap(),
    )
    .unwrap();
    let joints: serde_json::Map<String, Value> = exp["joints"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|j| j["mimic"].is_null())
        .map(|j| {
            (
                j["name"].as_str().unwrap().to_owned(),
                exp["q"][j["q_index"].as_u64().unwrap() as usize].clone(),
            )
        })
        .collect();
    let joints = Value::Object(joints).to_string();
    let out = armature(
        &[
            "inspect",
            input.to_str().unwrap(),
            "--xacro-arg",
            "prefix=r6_",
            "--json",
            "--quiet",
            "--joints",
            &joints,
        ],
        &[("ROS_PACKAGE_PATH", rpp.to_str().unwrap())],
    );
    let v: Value = serde_json::from_str(&ok(&out)).unwrap();
    let nodes = v["nodes"].as_array().unwrap();
    let links = exp["links"].as_array().unwrap();
    assert_eq!(nodes.len(), links.len());

    for l in links {
        let name = l["name"].as_str().unwrap();
        let node = nodes
            .iter()
            .find(|n| n["name"] == name)
            .unwrap_or_else(|| panic!("no node {name}"));
        for (a, b) in node["world"]
            .as_array()
            .unwrap()
            .iter()
            .zip(l["world"].as_array().unwrap())
        {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!(
                (a - b).abs() <= 1e-5 * b.abs().max(1.0),
                "{name}: {a} vs {b}"
            );
        }
    }
    // Without the package folder, $(find) names the flags that supply it.
    let out = armature(&["inspect", input.to_str().unwrap(), "--quiet"], &[]);
    one_error_line(&out, "--package ros2_control_demo_description=DIR");
    // With --package instead.
    let desc = dir.join("ros2_control_demos/ros2_control_demo_description");
    let ex7 = dir.join("ros2_control_demos/ros2_control_demo_example_7");
    let out = armature(
        &[
            "inspect",
            input.to_str().unwrap(),
            "--package",
            &format!("ros2_control_demo_description={}", desc.display()),
            "--package",
            &format!("ros2_control_demo_example_7={}", ex7.display()),
            "--xacro-arg",
            "prefix:=p_",
            "--json",
            "--quiet",
        ],
        &[],
    );
    let v: Value = serde_json::from_str(&ok(&out)).unwrap();
    assert_eq!(v["nodes"].as_array().unwrap().len(), links.len());
}

#[test]
fn malformed_files_are_one_line_naming_file_and_line() {
    let Some(dir) = samples() else { return };
    for (file, needle) in [
        ("undefined_property", "name 'arm_length' is not defined"),
        ("endless_recursion", "levels deep"),
        ("include_cycle", "include cycle"),
        ("missing_include", "No such file"),
        ("undefined_macro", "unknown macro name: xacro:whel"),
        ("circular_property", "circular variable definition"),
        ("arg_declared_late", "Undefined substitution argument base"),
    ] {
        let path = dir.join(format!("malformed/{file}.urdf.xacro"));
        let start = Instant::now();
        let out = armature(&["inspect", path.to_str().unwrap()], &[]);
        let line = one_error_line(&out, needle);
        assert!(
            line.contains(&format!("{file}.urdf.xacro:")) || file == "missing_include",
            "{line}"
        );
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "{file} took {:?}",
            start.elapsed()
        );
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn hostile_files_are_refused_quickly() {
    let tmp = tempfile::tempdir().unwrap();
    let ns = "xmlns:xacro=\"http://www.ros.org/wiki/xacro\"";
    let recursion = write(
        tmp.path(),
        "r.urdf.xacro",
        &format!(
            "<robot {ns} name=\"r\">\n<xacro:macro name=\"m\"><xacro:m/></xacro:macro>\n<xacro:m/></robot>"
        ),
    );
    let mut laughs = format!(
        "<robot {ns} name=\"r\"><xacro:macro name=\"l0\"><link name=\"x\"/><link name=\"x\"/><link name=\"x\"/><link name=\"x\"/><link name=\"x\"/><link name=\"x\"/><link name=\"x\"/><link name=\"x\"/><link name=\"x\"/><link name=\"x\"/></xacro:macro>\n"
    );
    for i in 1..12 {
        let p = i - 1;
        laughs.push_str(&format!(
            "<xacro:macro name=\"l{i}\">{}</xacro:macro>\n",
            format!("<xacro:l{p}/>").repeat(10)
        ));
    }
    laughs.push_str("<xacro:l11/></robot>");
    let laughs = write(tmp.path(), "l.urdf.xacro", &laughs);
    let cycle = write(
        tmp.path(),
        "c.urdf.xacro",
        &format!("<robot {ns} name=\"r\"><xacro:include filename=\"c.urdf.xacro\"/></robot>"),
    );
    let sub = tmp.path().join("pkg");
    std::fs::create_dir(&sub).unwrap();
    write(&sub, "package.xml", "<package><name>pkg</name></package>");
    write(
        tmp.path(),
        "secret.xacro",
        &format!("<robot {ns}><link name=\"s\"/></robot>"),
    );
    let outside = write(
        &sub,
        "o.urdf.xacro",
        &format!(
            "<robot {ns} name=\"r\">\n\n<xacro:include filename=\"../secret.xacro\"/></robot>"
        ),
    );
    for (file, needle) in [
        (&recursion, "r.urdf.xacro:2:"),
        (&laughs, "elements"),
        (&cycle, "include cycle"),
        (&outside, "o.urdf.xacro:3: refused"),
    ] {
        let start = Instant::now();
        let out = armature(&["inspect", file.to_str().unwrap()], &[]);
        one_error_line(&out, needle);
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "{needle}: {:?}",
            start.elapsed()
        );
    }
    // --allow-outside-root lifts the trust rule.
    let out = armature(
        &[
            "inspect",
            outside.to_str().unwrap(),
            "--allow-outside-root",
            "--json",
            "--quiet",
        ],
        &[],
    );
    ok(&out);
    // A bad --xacro-arg is a usage error.
    let out = armature(
        &[
            "inspect",
            recursion.to_str().unwrap(),
            "--xacro-arg",
            "novalue",
        ],
        &[],
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("NAME=VALUE"));
}
