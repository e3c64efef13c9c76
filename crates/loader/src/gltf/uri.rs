//! Resolving the URIs a glTF file names for its buffers and images, under the trust
//! rules.
//!
//! * `data:` URIs (base64) are decoded in memory, after checking the decoded size
//!   against the limits.
//! * Everything else is percent-decoded and handed to the load's trust policy (the one
//!   every format shares, `crate::trust`): it must be a relative reference to a file
//!   inside the trust root (by default the loaded file's folder); absolute paths,
//!   `file:` URIs and `..` segments that climb out of the root are refused with
//!   [`LoadError::UriRefused`], unless [`LoadOptions::allow_outside_root`] is set. Other
//!   schemes (`http:`, `https:`, …) are always refused: the loader never touches the
//!   network.
//! * The root check is done twice: lexically on the URI, and on the canonical path of
//!   the file found, so a symbolic link inside the root cannot lead out of it either.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use base64::Engine;

use crate::error::{LoadError, Result};
use crate::options::LoadOptions;
use crate::trust::{Reference, Session, read_limited};

/// A URI, classified.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Uri<'a> {
    /// `data:[mime][;base64],payload`.
    Data {
        /// The media type (may be empty).
        mime: &'a str,
        /// The payload after the comma.
        payload: &'a str,
        /// `;base64` was given.
        base64: bool,
    },
    /// A file, relative to the base folder or (when allowed) absolute.
    File(PathBuf),
}

/// Where and how external files may be read.
#[derive(Clone, Debug)]
pub struct Resolver<'o> {
    /// The folder relative URIs resolve against; `None` when loading bytes without one.
    pub base: Option<PathBuf>,
    /// The load's trust policy, limits and budget.
    pub(crate) session: &'o Session,
    /// The options (limits, images).
    pub options: &'o LoadOptions,
}

fn refused(uri: &str, reason: impl Into<String>) -> LoadError {
    LoadError::UriRefused {
        uri: short(uri),
        reason: reason.into(),
    }
}

/// The URI for messages: data URIs are cut after their header.
pub(crate) fn short(uri: &str) -> String {
    if uri.len() > 80 {
        let cut = (0..=80)
            .rev()
            .find(|&i| uri.is_char_boundary(i))
            .unwrap_or(0);
        format!("{}…", &uri[..cut])
    } else {
        uri.to_owned()
    }
}

/// Classifies a URI and applies the scheme and absolute-path rules (not yet the root
/// rule, which needs the base folder).
pub(crate) fn classify<'a>(uri: &'a str, allow_outside_root: bool) -> Result<Uri<'a>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest.split_once(',').ok_or_else(|| LoadError::BadUri {
            uri: short(uri),
            reason: "a data URI needs a comma before its payload".into(),
        })?;
        let (mime, base64) = match header.strip_suffix(";base64") {
            Some(m) => (m, true),
            None => (header, false),
        };
        return Ok(Uri::Data {
            mime,
            payload,
            base64,
        });
    }
    // Strip a fragment or query: they never name a different file.
    let path_part = uri.split(['#', '?']).next().unwrap_or("");
    match crate::trust::scheme(path_part) {
        // `C:\…` or `C:/…`: a Windows drive letter, i.e. an absolute path.
        Some(s) if s.len() == 1 && !allow_outside_root => {
            return Err(refused(
                uri,
                "absolute paths are not allowed (use a path relative to the file)",
            ));
        }
        Some(s) if s.len() == 1 => {}
        Some(s) if s.eq_ignore_ascii_case("file") => {
            if !allow_outside_root {
                return Err(refused(
                    uri,
                    "file: URIs are not allowed (use a path relative to the file)",
                ));
            }
            let rest = &path_part[5..];
            let rest = rest
                .strip_prefix("//localhost")
                .or_else(|| rest.strip_prefix("//"))
                .unwrap_or(rest);
            return Ok(Uri::File(PathBuf::from(decode_path(uri, rest)?)));
        }
        Some(s) => {
            return Err(refused(
                uri,
                format!(
                    "the {s}: scheme is not allowed; Armature only reads local files and data: URIs, never the network"
                ),
            ));
        }
        None => {}
    }
    if path_part.is_empty() {
        return Err(LoadError::BadUri {
            uri: short(uri),
            reason: "the URI is empty".into(),
        });
    }
    let decoded = decode_path(uri, path_part)?;
    if (decoded.starts_with('/') || decoded.starts_with('\\') || Path::new(&decoded).is_absolute())
        && !allow_outside_root
    {
        return Err(refused(
            uri,
            "absolute paths are not allowed (use a path relative to the file)",
        ));
    }
    if decoded.contains('\0') {
        return Err(LoadError::BadUri {
            uri: short(uri),
            reason: "the path contains a NUL character".into(),
        });
    }
    Ok(Uri::File(PathBuf::from(decoded)))
}

fn decode_path(uri: &str, path: &str) -> Result<String> {
    percent_encoding::percent_decode_str(path)
        .decode_utf8()
        .map(Cow::into_owned)
        .map_err(|_| LoadError::BadUri {
            uri: short(uri),
            reason: "percent-encoded bytes are not UTF-8".into(),
        })
}

/// The decoded size of a base64 payload, from its length alone.
fn base64_decoded_len(payload: &str) -> u64 {
    let n = payload.trim_end_matches('=').len() as u64;
    n * 3 / 4
}

impl Resolver<'_> {
    /// Resolves a file URI (already classified and decoded) to the path to open,
    /// through the load's trust policy.
    pub fn file_path(&self, uri: &str, path: &Path) -> Result<PathBuf> {
        let reference = if path.is_absolute() {
            Reference::Absolute(path.to_owned())
        } else {
            Reference::Relative(path.to_owned())
        };
        Ok(self
            .session
            .policy
            .resolve(&short(uri), &reference, self.base.as_deref())?)
    }

    /// Reads the data a URI names, at most `max` bytes: a data URI is decoded, a file is
    /// read after checking its size. `need` is the number of bytes the caller requires
    /// (a buffer's `byteLength`), checked before reading.
    ///
    /// Returns `Err` for refused or malformed URIs and unreadable files.
    pub fn read(&self, uri: &str, max: u64, what: &str) -> Result<Vec<u8>> {
        match classify(uri, self.options.allow_outside_root)? {
            Uri::Data {
                payload, base64, ..
            } => {
                if !base64 {
                    let decoded =
                        percent_encoding::percent_decode_str(payload).collect::<Vec<u8>>();
                    return Ok(decoded);
                }
                let estimated = base64_decoded_len(payload);
                if estimated > max {
                    return Err(LoadError::limit(
                        format!("{what} (data URI)"),
                        estimated,
                        max,
                        "bytes",
                    ));
                }
                let engine = base64::engine::GeneralPurpose::new(
                    &base64::alphabet::STANDARD,
                    base64::engine::GeneralPurposeConfig::new()
                        .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent)
                        .with_decode_allow_trailing_bits(true),
                );
                engine
                    .decode(payload.trim())
                    .map_err(|e| LoadError::BadUri {
                        uri: short(uri),
                        reason: format!("bad base64 data: {e}"),
                    })
            }
            Uri::File(rel) => {
                let path = self.file_path(uri, &rel)?;
                read_file_limited(&path, max, what)
            }
        }
    }

    /// The media type of a data URI, if `uri` is one.
    pub fn data_mime(uri: &str) -> Option<&str> {
        match classify(uri, false) {
            Ok(Uri::Data { mime, .. }) => Some(mime),
            _ => None,
        }
    }
}

/// Reads a whole regular file after checking (from its metadata) that its size is at
/// most `max`.
pub(crate) fn read_file_limited(path: &Path, max: u64, what: &str) -> Result<Vec<u8>> {
    Ok(read_limited(path, max, what)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemes_and_absolute_paths_are_refused() {
        for uri in [
            "http://example.com/a.bin",
            "https://x/y.png",
            "ftp://a",
            "file:///etc/passwd",
            "/etc/passwd",
            "C:/x.bin",
            "C:\\x.bin",
            "\\\\server\\share",
        ] {
            assert!(
                matches!(classify(uri, false), Err(LoadError::UriRefused { .. })),
                "{uri}"
            );
        }
        assert!(matches!(
            classify("http://x", true),
            Err(LoadError::UriRefused { .. })
        ));
        assert_eq!(
            classify("file:///tmp/a%20b.bin", true).unwrap(),
            Uri::File("/tmp/a b.bin".into())
        );
    }

    #[test]
    fn relative_paths_are_percent_decoded() {
        assert_eq!(
            classify("tex/My%20Image.png", false).unwrap(),
            Uri::File("tex/My Image.png".into())
        );
        assert_eq!(
            classify("a.bin#frag", false).unwrap(),
            Uri::File("a.bin".into())
        );
    }

    #[test]
    fn data_uris_are_split() {
        assert_eq!(
            classify("data:application/gltf-buffer;base64,AAAA", false).unwrap(),
            Uri::Data {
                mime: "application/gltf-buffer",
                payload: "AAAA",
                base64: true
            }
        );
    }

    #[test]
    fn dot_dot_is_checked_against_the_root() {
        let opts = LoadOptions::default();
        let session = Session::new(Some(Path::new("/data/models")), &opts);
        let r = Resolver {
            base: Some("/data/models".into()),
            session: &session,
            options: &opts,
        };
        assert!(matches!(
            r.file_path("../x.bin", Path::new("../x.bin")),
            Err(LoadError::UriRefused { .. })
        ));
        assert_eq!(
            r.file_path("sub/../x.bin", Path::new("sub/../x.bin"))
                .unwrap(),
            PathBuf::from("/data/models/x.bin")
        );
        // A file in a subfolder may climb back up as far as the root.
        let r = Resolver {
            base: Some("/data/models/sub".into()),
            session: &session,
            options: &opts,
        };
        assert_eq!(
            r.file_path("../x.bin", Path::new("../x.bin")).unwrap(),
            PathBuf::from("/data/models/x.bin")
        );
        assert!(
            r.file_path("../../x.bin", Path::new("../../x.bin"))
                .is_err()
        );
    }
}
