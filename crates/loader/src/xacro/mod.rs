//! xacro (`.xacro`, `.urdf.xacro`): robot descriptions with properties, macros,
//! includes and arguments, expanded natively exactly as ROS xacro 2.x expands them,
//! then loaded as URDF (feature `urdf`).
//!
//! * [`expand`] turns a xacro file into the URDF text ROS's `xacro` prints (same
//!   elements, attributes and numbers; Python's `str()` of every value: `2.0`, `1e-05`,
//!   `True`). [`crate::load`] of a `.xacro` file expands it, then imports the URDF.
//! * The language is xacro's: `xacro:property` (values, blocks, `scope`, lazy
//!   evaluation, `lazy_eval`, `default`, `remove`), `${…}` expressions in the Python
//!   subset descriptions use (evaluated by a small interpreter here, never by running
//!   Python), `$(arg)`, `$(find)`, `$(env)`, `$(optenv)`, `$(eval)`, `$(cwd)`, macros with
//!   defaults, `^`/`^|` forwarding and `*`/`**` block parameters, `xacro:insert_block`,
//!   `xacro:include` (with `ns=`, `optional=`, wildcards in the file name),
//!   `xacro:if`/`xacro:unless`, `xacro:arg`, `xacro:element`, `xacro:attribute`,
//!   `xacro:call`, `$${…}` escapes, `xacro.load_yaml` with unit tags, and
//!   `<!-- xacro:eval-comments -->`.
//! * Arguments come from [`LoadOptions::xacro_args`] (the CLI's `--xacro-arg NAME=VALUE`),
//!   then from each `xacro:arg`'s default at its first declaration.
//! * `$(find PKG)` resolves as `package://` does: [`LoadOptions::package_paths`] (the
//!   CLI's `--package NAME=DIR`), `ROS_PACKAGE_PATH`, then the trust root (the nearest
//!   folder above the file holding a `package.xml`). Every file an include or
//!   `load_yaml` opens must lie inside the root or a package folder found this way
//!   ([`LoadOptions::allow_outside_root`] lifts that).
//! * Bounded: macros nest at most 1000 levels (ROS xacro stops at about 247), at most
//!   4096 files are read and includes nest at most 100 levels (a file may include
//!   itself while a condition stops it), the expansion holds at most 2²⁰ elements and is charged to
//!   the load's memory budget ([`Limits::max_memory_bytes`](crate::Limits)); a macro
//!   calling itself forever, an include cycle or an exponential blow-up is an error.
//! * Errors ([`XacroError`]) name the file, the line and the property or macro.
//!
//! ```no_run
//! use armature_loader::{LoadOptions, xacro};
//!
//! let mut opts = LoadOptions::default();
//! opts.xacro_args.insert("prefix".into(), "left_".into());
//! let expanded = xacro::expand("robot.urdf.xacro", &opts)?;
//! std::fs::write("robot.urdf", &expanded.urdf)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod eval;
mod expr;
mod process;
mod scope;
mod subst;
mod value;
mod xml;
mod yaml;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

use crate::error::LoadError;
use crate::loaded::Loaded;
use crate::options::LoadOptions;

// The error type lives beside the other nested load errors (`LoadError::Xacro` holds it).
pub use crate::error::XacroError;

/// The result of expanding a xacro file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Expansion {
    /// The expanded document, as ROS's `xacro` prints it.
    pub urdf: String,
    /// Every file read (the top file first, then includes and YAML files).
    pub files: Vec<PathBuf>,
    /// Warnings (`xacro.warning()`, deprecated names, redefined globals), each naming
    /// its file and line.
    pub warnings: Vec<String>,
}

/// Stack of the thread the expansion runs on: deep macro recursion is bounded by
/// [`process::MAX_MACRO_DEPTH`], not by the caller's stack.
const STACK_BYTES: usize = 256 << 20;

/// Expands the xacro file at `path` with `opts`' arguments, packages, trust rules and
/// limits; `$(env)` and `$(optenv)` read the process environment.
pub fn expand(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Expansion, XacroError> {
    expand_with_env(path, opts, |name| std::env::var(name).ok())
}

/// [`expand`], with `$(env VAR)` and `$(optenv VAR)` reading `env` instead of the
/// process environment.
pub fn expand_with_env(
    path: impl AsRef<Path>,
    opts: &LoadOptions,
    env: impl Fn(&str) -> Option<String> + Send + Sync,
) -> Result<Expansion, XacroError> {
    expand_charged(path.as_ref(), opts, &env).map(|(e, _)| e)
}

/// Expands, returning also the memory-budget bytes the expansion used.
fn expand_charged(
    path: &Path,
    opts: &LoadOptions,
    env: &(dyn Fn(&str) -> Option<String> + Send + Sync),
) -> Result<(Expansion, u64), XacroError> {
    let run = || {
        let mut p = process::Processor::new(path, opts, env);
        let urdf = p.run(path).map_err(|e| *e)?;
        let used = opts.limits.max_memory_bytes - p.budget.left();
        Ok((
            Expansion {
                urdf,
                files: std::mem::take(&mut p.files),
                warnings: std::mem::take(&mut p.warnings),
            },
            used,
        ))
    };
    std::thread::scope(|s| {
        match std::thread::Builder::new()
            .name("xacro".into())
            .stack_size(STACK_BYTES)
            .spawn_scoped(s, run)
        {
            Ok(handle) => handle.join().unwrap_or_else(|_| {
                Err(XacroError {
                    file: path.to_owned(),
                    line: 0,
                    message: "the xacro expansion failed unexpectedly".into(),
                })
            }),
            Err(_) => run(),
        }
    })
}

/// Expands a xacro file and imports the result as URDF ([`crate::urdf::load`] for
/// xacro): `opts.load` gives the arguments, packages, trust rules and limits; mesh paths
/// resolve against the xacro file's folder, under the same trust root; the URDF import
/// gets what is left of the memory budget. The expansion's warnings come first in
/// [`Imported::warnings`](crate::urdf::Imported::warnings).
#[cfg(feature = "urdf")]
pub fn load_urdf(
    path: impl AsRef<Path>,
    opts: &crate::urdf::UrdfOptions,
) -> Result<crate::urdf::Imported, LoadError> {
    let path = path.as_ref();
    let (expansion, used) = expand_charged(path, &opts.load, &|name| std::env::var(name).ok())?;
    let mut urdf_opts = opts.clone();
    let limits = &mut urdf_opts.load.limits;
    limits.max_memory_bytes = limits.max_memory_bytes.saturating_sub(used);
    if urdf_opts.load.root.is_none() {
        urdf_opts.load.root = Some(crate::trust::urdf_root_for_file(path));
    }
    let mut imported = crate::urdf::from_str(
        &expansion.urdf,
        Some(crate::paths::base_folder(path)),
        &urdf_opts,
    )?;
    let mut warnings = expansion.warnings;
    warnings.append(&mut imported.warnings);
    imported.warnings = warnings;
    Ok(imported)
}

/// [`crate::load`] of a `.xacro` file.
#[cfg(feature = "urdf")]
pub(crate) fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded, LoadError> {
    load_urdf(path, &crate::urdf::UrdfOptions::for_load(opts))
        .map(crate::urdf::Imported::into_loaded)
}
