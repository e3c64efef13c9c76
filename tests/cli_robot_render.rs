//! `armature render` and `armature view` on robots: `--joints`, `--package NAME=DIR` and
//! `--quiet` (the shared flags of every subcommand that reads files).

use std::path::Path;
use std::process::Output;

use armature_testdata::armature_cli;

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

/// A one-joint arm in `robot/` whose mesh is `package://parts/m.stl`, in a package
/// folder elsewhere; returns the URDF and the `--package` value.
fn pkg_arm(tmp: &Path) -> (String, String) {
    let robot = tmp.join("robot");
    let parts = tmp.join("elsewhere/parts");
    std::fs::create_dir_all(&robot).unwrap();
    std::fs::create_dir_all(&parts).unwrap();
    std::fs::write(
        parts.join("m.stl"),
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    )
    .unwrap();
    let urdf = robot.join("arm.urdf");
    std::fs::write(
        &urdf,
        "<robot name='arm'><link name='base'/>
  <link name='fore'><visual><geometry><mesh filename='package://parts/m.stl'/></geometry></visual></link>
  <joint name='j1' type='revolute'><parent link='base'/><child link='fore'/>
    <origin xyz='0 0 1'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>
</robot>",
    )
    .unwrap();
    (
        urdf.to_str().unwrap().to_owned(),
        format!("parts={}", parts.display()),
    )
}

#[test]
fn render_and_view_take_the_shared_flags() {
    for sub in ["render", "view"] {
        let help = armature(&[sub, "--help"]);
        let text = String::from_utf8_lossy(&help.stdout);
        assert!(
            text.contains("--package <NAME=DIR>")
                && text.contains("--quiet")
                && text.contains("--joints <JSON>"),
            "{sub}: {text}"
        );
    }
}

#[test]
fn render_takes_joints_and_packages() {
    let tmp = tempfile::tempdir().unwrap();
    let (urdf, package) = pkg_arm(tmp.path());
    let png = |n: &str| tmp.path().join(n).to_str().unwrap().to_owned();
    let run = |out: &str, joints: &str| {
        armature(&[
            "render",
            &urdf,
            "-o",
            out,
            "--size",
            "48x32",
            "--software",
            "--samples",
            "1",
            "--package",
            &package,
            "--joints",
            joints,
            "--orbit",
            "0,60",
        ])
    };
    let a = run(&png("a.png"), r#"{"j1": -1}"#);
    if String::from_utf8_lossy(&a.stderr).contains("no GPU adapter found")
        && std::env::var_os("CI").is_none()
    {
        eprintln!("skipping: no adapter");
        return;
    }
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = run(&png("b.png"), r#"{"j1": 1}"#);
    assert!(b.status.success());
    // The triangle turned by 2 rad about the vertical: another image.
    assert_ne!(
        std::fs::read(png("a.png")).unwrap(),
        std::fs::read(png("b.png")).unwrap()
    );
    let bad = run(&png("c.png"), r#"{"j1": 5}"#);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--joints"));
}

/// `armature render part.dae`: a mesh file draws on its own.
#[test]
fn render_draws_a_mesh_file_on_its_own() {
    let tmp = tempfile::tempdir().unwrap();
    let stl = tmp.path().join("part.stl");
    std::fs::write(
        &stl,
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    )
    .unwrap();
    let png = tmp.path().join("part.png");
    let out = armature(&[
        "render",
        stl.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--size",
        "32x24",
        "--software",
        "--samples",
        "1",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    if err.contains("no GPU adapter found") && std::env::var_os("CI").is_none() {
        eprintln!("skipping: no adapter");
        return;
    }
    assert!(out.status.success(), "{err}");
    assert!(err.contains("1 triangle,"), "{err}");
    assert!(png.is_file());
}
