//! Where `package://NAME/…` looks for package `NAME` outside the trust root: the folders
//! the user named. Both sources are the user's own configuration, so their folders are
//! trusted: `UrdfOptions::package_paths` / `--package NAME=DIR` (by name), and the
//! folders of `ROS_PACKAGE_PATH` (a folder `D` holds package `NAME` when `D/NAME` is a
//! folder or `D` itself is called `NAME`).
//!
//! The environment is passed in ([`PackageSearch::new`]) rather than read here, so the
//! rules can be tested without touching the process environment;
//! [`PackageSearch::from_env`] reads it.

use std::collections::HashMap;
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};

/// The user-named package folders.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct PackageSearch {
    /// Package folders by name (searched first).
    named: HashMap<String, PathBuf>,
    /// The folders of `ROS_PACKAGE_PATH`, in order.
    ros: Vec<PathBuf>,
}

impl PackageSearch {
    /// Named package folders, and the value of `ROS_PACKAGE_PATH` (`None`: not set, or
    /// not to be used).
    pub(crate) fn new(named: HashMap<String, PathBuf>, ros_package_path: Option<&OsStr>) -> Self {
        PackageSearch {
            named,
            ros: ros_package_path
                .map(parse_ros_package_path)
                .unwrap_or_default(),
        }
    }

    /// Named package folders, and `ROS_PACKAGE_PATH` from the environment when
    /// `use_ros_package_path` is set.
    pub(crate) fn from_env(named: HashMap<String, PathBuf>, use_ros_package_path: bool) -> Self {
        let env: Option<OsString> = use_ros_package_path
            .then(|| std::env::var_os("ROS_PACKAGE_PATH"))
            .flatten();
        Self::new(named, env.as_deref())
    }

    /// The folder of package `name`, if the user named one.
    pub(crate) fn find(&self, name: &str) -> Option<PathBuf> {
        if let Some(d) = self.named.get(name) {
            return Some(d.clone());
        }
        for d in &self.ros {
            if d.join(name).is_dir() {
                return Some(d.join(name));
            }
            if d.file_name().is_some_and(|f| f == name) {
                return Some(d.clone());
            }
        }
        None
    }

    /// Every folder the user named (package folders and `ROS_PACKAGE_PATH` entries):
    /// the folders trusted besides the root.
    pub(crate) fn folders(&self) -> Vec<PathBuf> {
        let mut named: Vec<(&String, &PathBuf)> = self.named.iter().collect();
        named.sort();
        named
            .into_iter()
            .map(|(_, d)| d.clone())
            .chain(self.ros.iter().cloned())
            .collect()
    }
}

/// The folders of a `ROS_PACKAGE_PATH` value (`:`-separated; `;` on Windows), empty
/// entries dropped.
pub(crate) fn parse_ros_package_path(value: &OsStr) -> Vec<PathBuf> {
    std::env::split_paths(value)
        .filter(|p| !p.as_os_str().is_empty())
        .collect()
}

/// The `<name>` a folder's `package.xml` declares, if it has one (read with a small size
/// limit; anything unreadable counts as no name).
pub(crate) fn package_xml_name(folder: &Path) -> Option<String> {
    let bytes = super::read_limited(&folder.join("package.xml"), 1 << 20, "package.xml").ok()?;
    let text = std::str::from_utf8(&bytes).ok()?;
    let start = text.find("<name>")? + "<name>".len();
    let len = text[start..].find("</name>")?;
    Some(text[start..start + len].trim().to_owned())
}
