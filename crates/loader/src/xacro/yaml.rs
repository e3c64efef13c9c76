//! `xacro.load_yaml(file)`: a YAML file as xacro's Python reads it (PyYAML's
//! `safe_load`: YAML 1.1 scalars — `yes`/`no`/`on`/`off` are booleans, `1e3` is text,
//! `1.0e+3` a float, `0o17`/`017` octal — with xacro's unit tags `!radians`, `!degrees`,
//! `!meters`, `!millimeters`, `!foot`, `!inches`, whose value is an expression). Dicts
//! allow `d.key` as well as `d['key']`. Parsed with yaml-rust2's event parser into
//! shared values (an alias is not copied, so alias bombs cost nothing until printed, and
//! printing is size-limited).

use std::collections::HashMap;
use std::rc::Rc;

use yaml_rust2::parser::{Event, Parser, Tag};
use yaml_rust2::scanner::TScalarStyle;

use super::eval::{Env, dict_insert};
use super::process::{Processor, R};
use super::value::{Dict, Value};

/// Deepest nesting of YAML collections.
const MAX_YAML_DEPTH: usize = 256;
/// Most events (scalars, collections, aliases) one YAML file may have.
const MAX_YAML_EVENTS: usize = 4 << 20;

enum Frame {
    Seq(Vec<Value>, usize),
    Map(Dict, Option<Value>, usize),
}

impl Processor<'_> {
    /// Loads a YAML file named relative to the file being read.
    pub(crate) fn load_yaml(&mut self, name: &str) -> R<Value> {
        let path = self.abs_filename(name);
        let text = self.read_file(&path, std::path::Path::new(name), "the YAML file")?;
        self.filestack.push(path.clone());
        let r = self.parse_yaml(&text, &path.display().to_string());
        self.filestack.pop();
        r
    }

    fn parse_yaml(&mut self, text: &str, file: &str) -> R<Value> {
        let mut parser = Parser::new_from_str(text);
        let mut stack: Vec<Frame> = Vec::new();
        let mut anchors: HashMap<usize, Value> = HashMap::new();
        let mut result: Option<Value> = None;
        let mut documents = 0;
        let mut events = 0usize;
        loop {
            let (event, mark) = parser
                .next_token()
                .map_err(|e| self.fail(format!("{file}: bad YAML: {e}")))?;
            events += 1;
            if events > MAX_YAML_EVENTS {
                return Err(self.fail(format!("{file}: the YAML file has too many values")));
            }
            let line = mark.line();
            let value = match event {
                Event::StreamEnd => break,
                Event::DocumentStart => {
                    documents += 1;
                    if documents > 1 {
                        return Err(self.fail(format!(
                            "{file}:{line}: expected a single document in the YAML stream"
                        )));
                    }
                    continue;
                }
                Event::StreamStart | Event::DocumentEnd | Event::Nothing => continue,
                Event::Alias(id) => anchors
                    .get(&id)
                    .cloned()
                    .ok_or_else(|| self.fail(format!("{file}:{line}: unknown YAML alias")))?,
                Event::Scalar(text, style, anchor, tag) => {
                    let v = self.scalar(&text, style, tag.as_ref(), file, line)?;
                    if anchor > 0 {
                        anchors.insert(anchor, v.clone());
                    }
                    v
                }
                Event::SequenceStart(anchor, _) => {
                    if stack.len() >= MAX_YAML_DEPTH {
                        return Err(self.fail(format!(
                            "{file}:{line}: YAML nested more than {MAX_YAML_DEPTH} levels deep"
                        )));
                    }
                    stack.push(Frame::Seq(Vec::new(), anchor));
                    continue;
                }
                Event::MappingStart(anchor, _) => {
                    if stack.len() >= MAX_YAML_DEPTH {
                        return Err(self.fail(format!(
                            "{file}:{line}: YAML nested more than {MAX_YAML_DEPTH} levels deep"
                        )));
                    }
                    stack.push(Frame::Map(
                        Dict {
                            entries: Vec::new(),
                            dotted: true,
                        },
                        None,
                        anchor,
                    ));
                    continue;
                }
                Event::SequenceEnd | Event::MappingEnd => {
                    let (v, anchor) = match stack.pop() {
                        Some(Frame::Seq(items, a)) => (Value::List(Rc::new(items)), a),
                        Some(Frame::Map(d, _, a)) => (Value::Dict(Rc::new(d)), a),
                        None => continue,
                    };
                    if anchor > 0 {
                        anchors.insert(anchor, v.clone());
                    }
                    v
                }
            };
            match stack.last_mut() {
                None => result = Some(value),
                Some(Frame::Seq(items, _)) => items.push(value),
                Some(Frame::Map(d, key, _)) => match key.take() {
                    None => *key = Some(value),
                    Some(k) => {
                        if matches!(&k, Value::Str(s) if &**s == "<<") {
                            // Merge keys: entries of the merged mapping(s) not already set.
                            let sources = match &value {
                                Value::List(l) => l.to_vec(),
                                v => vec![v.clone()],
                            };
                            for s in sources {
                                if let Value::Dict(src) = s {
                                    for (mk, mv) in &src.entries {
                                        if d.get(mk).is_none() {
                                            d.entries.push((mk.clone(), mv.clone()));
                                        }
                                    }
                                }
                            }
                        } else {
                            dict_insert(d, k, value);
                        }
                    }
                },
            }
        }
        Ok(result.unwrap_or(Value::None))
    }

    fn scalar(
        &mut self,
        text: &str,
        style: TScalarStyle,
        tag: Option<&Tag>,
        file: &str,
        line: usize,
    ) -> R<Value> {
        if let Some(tag) = tag {
            let name = if tag.handle == "!!" || tag.handle == "tag:yaml.org,2002:" {
                format!("!!{}", tag.suffix)
            } else {
                format!("{}{}", tag.handle, tag.suffix)
            };
            let unit = match name.as_str() {
                "!radians" | "!meters" => Some(1.0),
                "!degrees" => Some(std::f64::consts::PI / 180.0),
                "!millimeters" => Some(0.001),
                "!foot" => Some(0.3048),
                "!inches" => Some(0.0254),
                _ => None,
            };
            if let Some(factor) = unit {
                let v = self.eval_source(text, Env::Globals).map_err(|mut e| {
                    e.message =
                        format!("{file}:{line}: invalid expression: {text} ({})", e.message);
                    e
                })?;
                let x = match &v {
                    Value::Str(s) => super::value::parse_py_float(s),
                    v => v.as_f64(),
                }
                .ok_or_else(|| self.fail(format!("{file}:{line}: {name} {text}: not a number")))?;
                return Ok(Value::Float(x * factor));
            }
            return match name.as_str() {
                "!!str" => Ok(Value::str(text)),
                "!!int" => resolve_int(text).map(Value::Int).ok_or_else(|| {
                    self.fail(format!("{file}:{line}: !!int {text:?} is not an integer"))
                }),
                "!!float" => resolve_float(text)
                    .or_else(|| resolve_int(text).map(|i| i as f64))
                    .map(Value::Float)
                    .ok_or_else(|| {
                        self.fail(format!("{file}:{line}: !!float {text:?} is not a number"))
                    }),
                "!!bool" => resolve_bool(text).map(Value::Bool).ok_or_else(|| {
                    self.fail(format!("{file}:{line}: !!bool {text:?} is not a boolean"))
                }),
                "!!null" => Ok(Value::None),
                _ => Err(self.fail(format!(
                    "{file}:{line}: could not determine a constructor for the tag '{name}'"
                ))),
            };
        }
        if !matches!(style, TScalarStyle::Plain) {
            return Ok(Value::str(text));
        }
        Ok(resolve_plain(text))
    }
}

/// PyYAML's implicit resolution of a plain scalar (YAML 1.1).
fn resolve_plain(s: &str) -> Value {
    if matches!(s, "" | "~" | "null" | "Null" | "NULL") {
        return Value::None;
    }
    if let Some(b) = resolve_bool(s) {
        return Value::Bool(b);
    }
    if let Some(i) = resolve_int(s) {
        return Value::Int(i);
    }
    if let Some(f) = resolve_float(s) {
        return Value::Float(f);
    }
    Value::str(s)
}

fn resolve_bool(s: &str) -> Option<bool> {
    match s {
        "yes" | "Yes" | "YES" | "true" | "True" | "TRUE" | "on" | "On" | "ON" => Some(true),
        "no" | "No" | "NO" | "false" | "False" | "FALSE" | "off" | "Off" | "OFF" => Some(false),
        _ => None,
    }
}

fn split_sign(s: &str) -> (i64, &str) {
    match s.as_bytes().first() {
        Some(b'-') => (-1, &s[1..]),
        Some(b'+') => (1, &s[1..]),
        _ => (1, s),
    }
}

/// `[-+]?0b[01_]+ | [-+]?0[0-7_]+ | [-+]?(0|[1-9][0-9_]*) | [-+]?0x[0-9a-fA-F_]+`.
fn resolve_int(s: &str) -> Option<i64> {
    let (sign, body) = split_sign(s);
    if body.is_empty() {
        return None;
    }
    let clean: String = body.chars().filter(|c| *c != '_').collect();
    let v = if let Some(b) = body.strip_prefix("0b") {
        if b.is_empty() || !b.chars().all(|c| matches!(c, '0' | '1' | '_')) {
            return None;
        }
        i64::from_str_radix(&clean[2..], 2).ok()?
    } else if let Some(h) = body.strip_prefix("0x") {
        if h.is_empty() || !h.chars().all(|c| c.is_ascii_hexdigit() || c == '_') {
            return None;
        }
        i64::from_str_radix(&clean[2..], 16).ok()?
    } else if body == "0" {
        0
    } else if let Some(o) = body.strip_prefix('0') {
        if !o.chars().all(|c| matches!(c, '0'..='7' | '_')) {
            return None;
        }
        i64::from_str_radix(&clean[1..], 8).ok()?
    } else {
        if !body.starts_with(|c: char| c.is_ascii_digit())
            || !body.chars().all(|c| c.is_ascii_digit() || c == '_')
        {
            return None;
        }
        clean.parse().ok()?
    };
    Some(sign * v)
}

/// `[-+]?[0-9][0-9_]*\.[0-9_]*([eE][-+][0-9]+)? | \.[0-9][0-9_]*([eE][-+][0-9]+)? |
/// [-+]?\.(inf|Inf|INF) | \.(nan|NaN|NAN)`.
fn resolve_float(s: &str) -> Option<f64> {
    if matches!(s, ".nan" | ".NaN" | ".NAN") {
        return Some(f64::NAN);
    }
    let (sign, body) = split_sign(s);
    if matches!(body, ".inf" | ".Inf" | ".INF") {
        return Some(sign as f64 * f64::INFINITY);
    }
    let (mantissa, exp) = match body.find(['e', 'E']) {
        Some(i) => (&body[..i], Some(&body[i + 1..])),
        None => (body, None),
    };
    let (int, frac) = mantissa.split_once('.')?;
    let digits_ok = |t: &str| t.chars().all(|c| c.is_ascii_digit() || c == '_');
    if int.is_empty() {
        if s.starts_with(['-', '+']) || !frac.starts_with(|c: char| c.is_ascii_digit()) {
            return None;
        }
    } else if !int.starts_with(|c: char| c.is_ascii_digit()) {
        return None;
    }
    if !digits_ok(int) || !digits_ok(frac) {
        return None;
    }
    if let Some(e) = exp {
        let digits = e.strip_prefix(['-', '+'])?;
        if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
            return None;
        }
    }
    let clean: String = body.chars().filter(|c| *c != '_').collect();
    let clean = if clean.ends_with('.') || clean.contains(".e") || clean.contains(".E") {
        clean.replacen('.', ".0", 1)
    } else {
        clean
    };
    clean.parse::<f64>().ok().map(|v| sign as f64 * v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_scalars_resolve_as_pyyaml_does() {
        assert!(matches!(resolve_plain("1e3"), Value::Str(_)));
        assert!(matches!(resolve_plain("1.0e+3"), Value::Float(f) if f == 1000.0));
        assert!(matches!(resolve_plain("1.5"), Value::Float(f) if f == 1.5));
        assert!(matches!(resolve_plain("-.5"), Value::Str(_)));
        assert!(matches!(resolve_plain(".5"), Value::Float(f) if f == 0.5));
        assert!(matches!(resolve_plain("2."), Value::Float(f) if f == 2.0));
        assert!(matches!(resolve_plain("017"), Value::Int(15)));
        assert!(matches!(resolve_plain("0x1f"), Value::Int(31)));
        assert!(matches!(resolve_plain("-12"), Value::Int(-12)));
        assert!(matches!(resolve_plain("1_000"), Value::Int(1000)));
        assert!(matches!(resolve_plain("yes"), Value::Bool(true)));
        assert!(matches!(resolve_plain("Off"), Value::Bool(false)));
        assert!(matches!(resolve_plain("~"), Value::None));
        assert!(matches!(resolve_plain("-.inf"), Value::Float(f) if f == f64::NEG_INFINITY));
        assert!(matches!(resolve_plain("panda_link0"), Value::Str(_)));
        assert!(matches!(resolve_plain("09"), Value::Str(_)));
    }
}
