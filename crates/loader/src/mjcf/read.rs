//! Reading an MJCF document: the main file and every `<include file=…>`, spliced in
//! place of the include (the children of the included file's `<mujoco>` root), as
//! MuJoCo does before it reads anything else. Include paths are relative to the main
//! file's folder, nested includes too; when a file is not there, the including file's
//! folder is tried (MuJoCo 4.2 does the same). Every file goes through the load's trust
//! policy and size limit, its bytes are charged to the memory budget (so a file that
//! includes another many times over cannot blow up), nesting across files is bounded by
//! [`Limits::max_xml_depth`](crate::Limits::max_xml_depth), and a cycle is an error
//! naming the chain.

use std::path::{Path, PathBuf};

use super::MjcfError;
use super::xml::{self, Element};
use crate::trust::{ReadError, Session};

/// How many bytes of memory the tree of one byte of XML text is charged as.
const TREE_BYTES_PER_TEXT_BYTE: u64 = 8;

/// A model's element tree with its includes spliced in, and the files it came from.
pub(crate) struct Document {
    /// The `<mujoco>` root.
    pub(crate) root: Element,
    /// Each file's name for messages, by [`Element::file`].
    pub(crate) files: Vec<String>,
    /// The main file's folder (`None` for text without a folder).
    pub(crate) main_dir: Option<PathBuf>,
}

impl Document {
    /// An [`MjcfError::Invalid`] about `el`.
    pub(crate) fn invalid(&self, el: &Element, message: impl Into<String>) -> MjcfError {
        MjcfError::Invalid {
            file: self.files[el.file].clone(),
            line: el.line,
            element: describe(el),
            message: message.into(),
        }
    }
}

/// `<tag name="…">`, or `<tag>` without a name (`<include file="…">` for includes).
pub(crate) fn describe(el: &Element) -> String {
    for key in ["name", "file"] {
        if let Some(v) = el.attr(key) {
            return format!("<{} {key}=\"{v}\">", el.name);
        }
    }
    format!("<{}>", el.name)
}

/// Reads the document of `text` (named `name`; its folder `dir`, which is the main
/// folder includes resolve against).
pub(crate) fn document(
    text: &str,
    name: &str,
    dir: Option<&Path>,
    own_path: Option<PathBuf>,
    session: &Session,
) -> Result<Document, MjcfError> {
    let max_depth = session.limits.max_xml_depth;
    charge(session, name, text.len())?;
    let invalid = |message: String| MjcfError::Invalid {
        file: name.to_owned(),
        line: 0,
        element: "the file".into(),
        message,
    };
    let mut root = xml::parse(text, 0, max_depth).map_err(invalid)?;
    if root.name != "mujoco" {
        return Err(MjcfError::Invalid {
            file: name.to_owned(),
            line: root.line,
            element: describe(&root),
            message: "the root element of an MJCF file is <mujoco>".into(),
        });
    }
    let mut reader = Includes {
        session,
        main_dir: dir.map(Path::to_owned),
        files: vec![name.to_owned()],
        dirs: vec![dir.map(Path::to_owned)],
        chain: own_path.into_iter().collect(),
        max_depth,
    };
    reader.expand(&mut root, 1)?;
    Ok(Document {
        root,
        files: reader.files,
        main_dir: dir.map(Path::to_owned),
    })
}

fn charge(session: &Session, name: &str, len: usize) -> Result<(), MjcfError> {
    session
        .budget
        .charge(
            || format!("the element tree of {name}"),
            (len as u64).saturating_mul(TREE_BYTES_PER_TEXT_BYTE),
        )
        .map_err(|source| MjcfError::Budget {
            file: name.to_owned(),
            source,
        })
}

struct Includes<'a> {
    session: &'a Session,
    main_dir: Option<PathBuf>,
    files: Vec<String>,
    /// Each file's folder, by file index.
    dirs: Vec<Option<PathBuf>>,
    /// The canonical paths of the files being included, outermost first.
    chain: Vec<PathBuf>,
    max_depth: usize,
}

impl Includes<'_> {
    fn invalid(&self, el: &Element, message: String) -> MjcfError {
        MjcfError::Invalid {
            file: self.files[el.file].clone(),
            line: el.line,
            element: describe(el),
            message,
        }
    }

    /// Replaces every `<include>` below `el` (at nesting `depth`) by its file's content.
    fn expand(&mut self, el: &mut Element, depth: usize) -> Result<(), MjcfError> {
        if !el.children.iter().any(|c| c.name == "include") {
            for c in &mut el.children {
                self.expand(c, depth + 1)?;
            }
            return Ok(());
        }
        let children = std::mem::take(&mut el.children);
        let mut out = Vec::with_capacity(children.len());
        for mut c in children {
            if c.name == "include" {
                let included = self.include(&c, depth)?;
                out.extend(included);
            } else {
                self.expand(&mut c, depth + 1)?;
                out.push(c);
            }
        }
        el.children = out;
        Ok(())
    }

    /// The elements `<include>` stands for, expanded.
    fn include(&mut self, inc: &Element, depth: usize) -> Result<Vec<Element>, MjcfError> {
        let Some(written) = inc.attr("file") else {
            return Err(self.invalid(inc, "an include needs a file attribute".into()));
        };
        if !inc.children.is_empty() {
            return Err(self.invalid(inc, "an include has no child elements".into()));
        }
        let path = self.resolve(inc, written)?;
        let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
        if let Some(i) = self.chain.iter().position(|p| *p == canonical) {
            let names: Vec<String> = self.chain[i..]
                .iter()
                .chain(std::iter::once(&canonical))
                .map(|p| p.display().to_string())
                .collect();
            return Err(self.invalid(inc, format!("include cycle: {}", names.join(" includes "))));
        }
        let bytes = self
            .session
            .read(&path, "MJCF include")
            .map_err(|e| match e {
                ReadError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
                    self.invalid(
                        inc,
                        format!(
                            "the included file {} does not exist (include paths are relative to the main file's folder)",
                            path.display()
                        ),
                    )
                }
                e => self.invalid(inc, format!("cannot read the included file: {e}")),
            })?;
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            self.invalid(
                inc,
                format!("the included file {} is not UTF-8: {e}", path.display()),
            )
        })?;
        let name = path.display().to_string();
        charge(self.session, &name, text.len())?;
        let file = self.files.len();
        self.files.push(name.clone());
        self.dirs.push(path.parent().map(Path::to_owned));
        let left = self.max_depth.saturating_sub(depth);
        let root = xml::parse(text, file, left.max(1)).map_err(|m| MjcfError::Invalid {
            file: name.clone(),
            line: 0,
            element: "the included file".into(),
            message: if m.contains("deeper than") {
                format!(
                    "{m} (with the including elements: at most {} levels in all)",
                    self.max_depth
                )
            } else {
                m
            },
        })?;
        if root.name != "mujoco" {
            return Err(MjcfError::Invalid {
                file: name,
                line: root.line,
                element: describe(&root),
                message: "the root element of an included MJCF file is <mujoco>".into(),
            });
        }
        self.chain.push(canonical);
        let mut root = root;
        let result = self.expand(&mut root, depth);
        self.chain.pop();
        result?;
        Ok(root.children)
    }

    /// The path of an include: relative to the main file's folder, else to the including
    /// file's folder, through the trust policy.
    fn resolve(&self, inc: &Element, written: &str) -> Result<PathBuf, MjcfError> {
        let refused = |source| MjcfError::Refused {
            file: self.files[inc.file].clone(),
            line: inc.line,
            element: describe(inc),
            source: Box::new(source),
        };
        let policy = &self.session.policy;
        let main = policy
            .resolve_path(written, self.main_dir.as_deref())
            .map_err(refused)?;
        if main.is_file() {
            return Ok(main);
        }
        if let Some(Some(dir)) = self.dirs.get(inc.file)
            && Some(dir) != self.main_dir.as_ref()
        {
            let here = policy.resolve_path(written, Some(dir)).map_err(refused)?;
            if here.is_file() {
                return Ok(here);
            }
        }
        Ok(main)
    }
}
