//! The one trust policy for every file a load opens, whatever the format.
//!
//! A load has one **trust root**: the folder of the top file, or for a URDF the nearest
//! ancestor folder holding a `package.xml` (the file's ROS package), else its folder
//! ([`root_for_file`], [`urdf_root_for_file`]). Every file the load opens afterwards — glTF
//! buffers and images, RON includes and meshes, URDF meshes, meshes inside included URDFs
//! and glTF visuals — must resolve, **after following symbolic links** (canonical paths),
//! inside that root or inside a folder the user named (`--package NAME=DIR`,
//! `UrdfOptions::package_paths`, the folders of `ROS_PACKAGE_PATH`: the user's own
//! configuration, so trusted). See [`TrustPolicy::resolve`].
//!
//! * A reference written inside a file is classified first ([`classify_path`]): relative
//!   paths, absolute paths (also `C:\…`), `file:` URIs, `package://NAME/rest`, and other
//!   schemes. Absolute paths and `file:` URIs are refused unless
//!   [`LoadOptions::allow_outside_root`](crate::LoadOptions::allow_outside_root) is set;
//!   other schemes (`http:`, …) are always refused: nothing is ever fetched.
//! * `..` may climb inside the root, never out of it (checked lexically, then on the
//!   canonical path).
//! * `package://NAME/rest` resolves through the user-named package folders, then
//!   `ROS_PACKAGE_PATH`, then inside the root only (the root itself when it is package
//!   `NAME`, `root/NAME`, or `root/rest`); resolution never walks above the root, and
//!   `rest` may not climb out of the package folder.
//!
//! The module also holds the two other guards every format shares: [`read`] (a file's
//! size is checked from its metadata before anything is read or allocated) and
//! [`budget`] (one memory budget per load).

pub(crate) mod budget;
pub(crate) mod package;
pub(crate) mod read;

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

use crate::options::{Limits, LoadOptions};

pub(crate) use budget::Budget;
pub use budget::BudgetError;
pub(crate) use package::PackageSearch;
pub use read::ReadError;
pub(crate) use read::read_limited;

/// A reference to another file, as written inside a file, classified.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Reference {
    /// A path relative to the referring file's folder.
    Relative(PathBuf),
    /// An absolute path (also a `file:` URI or a Windows drive path).
    Absolute(PathBuf),
    /// `package://NAME/rest`.
    Package {
        /// The package's name.
        name: String,
        /// The path inside the package (may be empty).
        rest: PathBuf,
    },
}

/// Why a reference was refused or could not be resolved.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrustError {
    /// The trust rules refuse the reference (absolute path, `file:` URI, other scheme,
    /// `..` leaving the root, a link leading out of it).
    #[error("refused {reference:?}: {reason}")]
    Refused {
        /// The reference as written in the file.
        reference: String,
        /// Why, and what lifts the rule when something does.
        reason: String,
    },
    /// The reference is malformed (empty, a NUL character).
    #[error("bad reference {reference:?}: {reason}")]
    Bad {
        /// The reference as written.
        reference: String,
        /// What is wrong.
        reason: String,
    },
    /// A relative reference in a file read from bytes or a string, without a folder.
    #[error(
        "{reference:?} is relative, but the file was read without a folder to resolve it against: load it from its path"
    )]
    NoBaseFolder {
        /// The reference as written.
        reference: String,
    },
    /// `package://NAME/…` names a package found neither in the user-named folders nor
    /// inside the trust root.
    ///
    /// The message gives the command line's remedies (`--package NAME=DIR`, or the
    /// `ROS_PACKAGE_PATH` environment variable). A library user names the folder in
    /// [`LoadOptions::package_paths`](crate::LoadOptions::package_paths) or
    /// `UrdfOptions::package_paths` (with the `urdf` feature), or leaves
    /// `ROS_PACKAGE_PATH` on (it is unless
    /// [`LoadOptions::ignore_ros_package_path`](crate::LoadOptions::ignore_ros_package_path)
    /// or `UrdfOptions::use_ros_package_path` says otherwise).
    #[error(
        "package {name:?} not found inside the root folder {root}, for {reference:?} (name its folder with --package {name}=DIR, or add the folder that holds it to ROS_PACKAGE_PATH)"
    )]
    PackageNotFound {
        /// The package's name.
        name: String,
        /// The reference as written.
        reference: String,
        /// The trust root that was searched.
        root: String,
    },
}

impl TrustError {
    /// The reference as written in the file.
    pub fn reference(&self) -> &str {
        match self {
            TrustError::Refused { reference, .. }
            | TrustError::Bad { reference, .. }
            | TrustError::NoBaseFolder { reference }
            | TrustError::PackageNotFound { reference, .. } => reference,
        }
    }

    fn refused(reference: &str, reason: impl Into<String>) -> Self {
        TrustError::Refused {
            reference: reference.to_owned(),
            reason: reason.into(),
        }
    }
}

const LIFT: &str = "pass --allow-outside-root (LoadOptions::allow_outside_root) to allow it";

/// The scheme of a URI (`http` for `http://…`), if it has one.
pub(crate) fn scheme(reference: &str) -> Option<&str> {
    let colon = reference.find(':')?;
    let s = &reference[..colon];
    let mut chars = s.chars();
    let first = chars.next()?;
    (first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.')))
    .then_some(s)
}

/// Classifies a plain path reference (URDF `filename`, RON paths): no percent-decoding.
/// `file:` URIs become [`Reference::Absolute`]; every scheme other than `file:` and
/// `package:` is refused here, whatever the options.
pub(crate) fn classify_path(reference: &str) -> Result<Reference, TrustError> {
    if reference.is_empty() {
        return Err(TrustError::Bad {
            reference: String::new(),
            reason: "the path is empty".into(),
        });
    }
    if reference.contains('\0') {
        return Err(TrustError::Bad {
            reference: reference.to_owned(),
            reason: "the path contains a NUL character".into(),
        });
    }
    if let Some(rest) = reference.strip_prefix("package://") {
        let rest = rest.trim_start_matches('/');
        let (name, sub) = rest.split_once('/').unwrap_or((rest, ""));
        if name.is_empty() || name == "." || name == ".." {
            return Err(TrustError::Bad {
                reference: reference.to_owned(),
                reason: "package:// needs a package name".into(),
            });
        }
        return Ok(Reference::Package {
            name: name.to_owned(),
            rest: PathBuf::from(sub),
        });
    }
    match scheme(reference) {
        // `C:\…` or `C:/…`: a Windows drive letter.
        Some(s) if s.len() == 1 => return Ok(Reference::Absolute(PathBuf::from(reference))),
        Some(s) if s.eq_ignore_ascii_case("file") => {
            let rest = &reference[5..];
            let rest = rest
                .strip_prefix("//localhost")
                .or_else(|| rest.strip_prefix("//"))
                .unwrap_or(rest);
            return Ok(Reference::Absolute(PathBuf::from(rest)));
        }
        Some(s) => {
            return Err(TrustError::refused(
                reference,
                format!(
                    "the {s}: scheme is not allowed; Armature only reads local files, never the network"
                ),
            ));
        }
        None => {}
    }
    let p = Path::new(reference);
    if reference.starts_with('/') || reference.starts_with('\\') || p.is_absolute() {
        Ok(Reference::Absolute(p.to_owned()))
    } else {
        Ok(Reference::Relative(p.to_owned()))
    }
}

/// `path` with `.` removed and `..` applied lexically; `None` when `..` climbs above the
/// start of a relative path (`/..` is `/`).
pub(crate) fn normalize(path: &Path) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    let mut depth = 0usize;
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if depth == 0 {
                    if out.has_root() {
                        continue;
                    }
                    return None;
                }
                out.pop();
                depth -= 1;
            }
            Component::Normal(n) => {
                out.push(n);
                depth += 1;
            }
            other => out.push(other.as_os_str()),
        }
    }
    Some(out)
}

/// An absolute, lexically normalised form of `path` (no file system access).
fn absolute(path: &Path) -> PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
    normalize(&abs).unwrap_or(abs)
}

/// The canonical form of an existing folder, else its absolute normalised form. The empty
/// path (the folder of a bare file name such as `part.obj`) is the current folder.
fn canonical_or_absolute(path: &Path) -> PathBuf {
    let path = if path.as_os_str().is_empty() {
        Path::new(".")
    } else {
        path
    };
    path.canonicalize().unwrap_or_else(|_| absolute(path))
}

/// The trust root of a URDF file: its package, the nearest folder at or above the
/// file's own holding a `package.xml`, else the file's folder. Only file metadata is read
/// on the way up.
#[cfg(feature = "urdf")]
pub(crate) fn urdf_root_for_file(path: &Path) -> PathBuf {
    urdf_root_for_folder(crate::paths::base_folder(path))
}

/// The trust root of URDF text read with `folder` as its base (see
/// [`urdf_root_for_file`]).
#[cfg(feature = "urdf")]
pub(crate) fn urdf_root_for_folder(folder: &Path) -> PathBuf {
    let start = canonical_or_absolute(folder);
    let mut dir = Some(start.as_path());
    while let Some(d) = dir {
        if d.join("package.xml").is_file() {
            return d.to_owned();
        }
        dir = d.parent();
    }
    folder.to_owned()
}

/// What one load shares with every file it opens, nested ones included: the trust
/// policy (one root for the whole load), the limits and the memory budget.
#[derive(Debug)]
pub(crate) struct Session {
    /// Where files may come from.
    pub policy: TrustPolicy,
    /// The limits of every file.
    pub limits: Limits,
    /// The load's memory budget.
    pub budget: Budget,
}

impl Session {
    /// A session with this trust root (`None`: bytes without a folder); packages from
    /// the options (and `ROS_PACKAGE_PATH` unless they say not to).
    pub(crate) fn new(root: Option<&Path>, opts: &LoadOptions) -> Self {
        Self::with_packages(
            root,
            opts,
            opts.package_paths.clone(),
            !opts.ignore_ros_package_path,
        )
    }

    /// A session with explicit package folders.
    pub(crate) fn with_packages(
        root: Option<&Path>,
        opts: &LoadOptions,
        packages: HashMap<String, PathBuf>,
        use_ros_package_path: bool,
    ) -> Self {
        let root = opts.root.as_deref().or(root);
        let policy = TrustPolicy::with_root(root, opts.allow_outside_root)
            .with_packages(PackageSearch::from_env(packages, use_ros_package_path));
        Session {
            policy,
            limits: opts.limits,
            budget: Budget::new(opts.limits.max_memory_bytes),
        }
    }

    /// Reads a file of at most [`Limits::max_file_bytes`].
    pub(crate) fn read(&self, path: &Path, what: &str) -> Result<Vec<u8>, ReadError> {
        read_limited(path, self.limits.max_file_bytes, what)
    }
}

/// Where a load may read files from: one trust root and the folders the user named.
#[derive(Clone, Debug)]
pub(crate) struct TrustPolicy {
    /// The root, absolute and normalised (lexical checks); `None` when loading bytes
    /// without a folder (only the trusted folders are then inside).
    root: Option<PathBuf>,
    /// The root, canonical (link checks).
    root_canonical: Option<PathBuf>,
    /// Folders the user named, each as (absolute, canonical).
    trusted: Vec<(PathBuf, PathBuf)>,
    /// Package search for `package://`.
    packages: PackageSearch,
    /// The rules are lifted (absolute paths, `file:` and `..` out of the root allowed).
    allow_outside_root: bool,
}

impl TrustPolicy {
    /// A policy with this trust root.
    #[cfg(test)]
    pub(crate) fn new(root: &Path, allow_outside_root: bool) -> Self {
        Self::with_root(Some(root), allow_outside_root)
    }

    /// A policy with this trust root, or none (bytes loaded without a folder).
    pub(crate) fn with_root(root: Option<&Path>, allow_outside_root: bool) -> Self {
        TrustPolicy {
            root: root.map(absolute),
            root_canonical: root.map(canonical_or_absolute),
            trusted: Vec::new(),
            packages: PackageSearch::default(),
            allow_outside_root,
        }
    }

    /// The policy with `package://` resolved through `packages`; every folder they name
    /// becomes trusted.
    pub(crate) fn with_packages(mut self, packages: PackageSearch) -> Self {
        for d in packages.folders() {
            self.trust(&d);
        }
        self.packages = packages;
        self
    }

    /// Trusts one more folder the user named.
    pub(crate) fn trust(&mut self, folder: &Path) {
        let pair = (absolute(folder), canonical_or_absolute(folder));
        if !self.trusted.contains(&pair) {
            self.trusted.push(pair);
        }
    }

    fn root_display(&self) -> String {
        match &self.root_canonical {
            Some(r) => r.display().to_string(),
            None => "(none: the file was read without a folder)".to_owned(),
        }
    }

    /// Inside the root or a trusted folder, by name (either the folder's own name or
    /// its canonical one: the referring file's folder may be either).
    fn inside_lexically(&self, p: &Path) -> bool {
        [&self.root, &self.root_canonical]
            .into_iter()
            .flatten()
            .any(|r| p.starts_with(r))
            || self
                .trusted
                .iter()
                .any(|(a, c)| p.starts_with(a) || p.starts_with(c))
    }

    /// Inside a package folder the policy accepts: a folder the user named (`--package`,
    /// `ROS_PACKAGE_PATH`) or a root that is a ROS package (it holds a `package.xml`).
    fn inside_package_folder(&self, p: &Path) -> bool {
        let root_is_package = |r: &PathBuf| r.join("package.xml").is_file() && p.starts_with(r);
        self.trusted
            .iter()
            .any(|(a, c)| p.starts_with(a) || p.starts_with(c))
            || [&self.root, &self.root_canonical]
                .into_iter()
                .flatten()
                .any(root_is_package)
    }

    fn inside_canonically(&self, p: &Path) -> bool {
        self.root_canonical
            .as_ref()
            .is_some_and(|r| p.starts_with(r))
            || self.trusted.iter().any(|(_, c)| p.starts_with(c))
    }

    /// Resolves a reference written inside a file whose folder is `base` (`None`: read
    /// from bytes without a folder) to the path to open.
    ///
    /// When the file exists, the returned path is canonical (links followed) and was
    /// checked to lie inside the root or a trusted folder. When it does not exist, the
    /// lexical path is returned, so that opening it reports the missing file.
    pub(crate) fn resolve(
        &self,
        written: &str,
        reference: &Reference,
        base: Option<&Path>,
    ) -> Result<PathBuf, TrustError> {
        let lexical = match reference {
            Reference::Absolute(p) if self.allow_outside_root => return Ok(p.clone()),
            Reference::Absolute(p) => match normalize(p) {
                // What xacro's `$(find PKG)` writes: an absolute path under a package
                // folder the policy accepts is inside, absolute or not.
                Some(n) if self.inside_package_folder(&n) => n,
                _ => {
                    return Err(TrustError::refused(
                        written,
                        format!(
                            "absolute paths and file: URIs are not allowed inside a file, except under a ROS package folder (use a path relative to it, or {LIFT})"
                        ),
                    ));
                }
            },
            Reference::Relative(rel) => {
                let base = base.ok_or_else(|| TrustError::NoBaseFolder {
                    reference: written.to_owned(),
                })?;
                // `..` is applied the way the operating system applies it: after the
                // links of the referring file's folder are followed. (Applying it to a
                // folder reached through a link, such as a linked checkout, would both
                // refuse files that are inside and name a different file.)
                let full = normalize(&canonical_or_absolute(base).join(rel));
                match full {
                    Some(f) if self.allow_outside_root || self.inside_lexically(&f) => f,
                    _ => {
                        return Err(TrustError::refused(
                            written,
                            format!(
                                "`..` leads outside the root folder {} ({LIFT})",
                                self.root_display()
                            ),
                        ));
                    }
                }
            }
            Reference::Package { name, rest } => self.package(written, name, rest)?,
        };
        self.canonical_inside(written, lexical)
    }

    /// Classifies a plain path reference ([`classify_path`]) and resolves it. (The
    /// mesh-file readers use it; the trust tests check path resolution through it in
    /// every build.)
    #[cfg(any(feature = "mesh-files", test))]
    pub(crate) fn resolve_path(
        &self,
        written: &str,
        base: Option<&Path>,
    ) -> Result<PathBuf, TrustError> {
        self.resolve(written, &classify_path(written)?, base)
    }

    /// The canonical path of `lexical` when it exists (checked to be inside), else
    /// `lexical` itself.
    fn canonical_inside(&self, written: &str, lexical: PathBuf) -> Result<PathBuf, TrustError> {
        let Ok(canonical) = lexical.canonicalize() else {
            return Ok(lexical);
        };
        if self.allow_outside_root || self.inside_canonically(&canonical) {
            return Ok(canonical);
        }
        Err(TrustError::refused(
            written,
            format!(
                "it resolves (through a symbolic link) to {}, outside the root folder {} ({LIFT})",
                canonical.display(),
                self.root_display()
            ),
        ))
    }

    fn package(&self, written: &str, name: &str, rest: &Path) -> Result<PathBuf, TrustError> {
        let rest_n = match normalize(rest) {
            Some(r) => r,
            None if self.allow_outside_root => rest.to_owned(),
            None => {
                return Err(TrustError::refused(
                    written,
                    format!("`..` leads outside the package {name:?} ({LIFT})"),
                ));
            }
        };
        if let Some(dir) = self.packages.find(name) {
            return Ok(dir.join(rest_n));
        }
        // Inside the root only, never above it.
        let Some(root) = &self.root else {
            return Err(TrustError::PackageNotFound {
                name: name.to_owned(),
                reference: written.to_owned(),
                root: self.root_display(),
            });
        };
        let root_is_package = root.file_name().is_some_and(|f| f == name)
            || package::package_xml_name(root).as_deref() == Some(name);
        if root_is_package {
            return Ok(root.join(rest_n));
        }
        if root.join(name).is_dir() {
            return Ok(root.join(name).join(rest_n));
        }
        // Description packages copied without their package folder (example-robot-data);
        // when the path's first folder is there but the file is not, the file is missing
        // (reported as such when it is opened), not the package.
        let first_folder = rest_n
            .components()
            .next()
            .is_some_and(|c| rest_n.components().nth(1).is_some() && root.join(c).is_dir());
        if !rest_n.as_os_str().is_empty() && (root.join(&rest_n).exists() || first_folder) {
            return Ok(root.join(rest_n));
        }
        Err(TrustError::PackageNotFound {
            name: name.to_owned(),
            reference: written.to_owned(),
            root: self.root_display(),
        })
    }
}

#[cfg(test)]
mod tests;
