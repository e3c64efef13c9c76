//! The methods of xacro's values: `str`'s (`split`, `format`, `join`, …), a list's or
//! tuple's `index` and `count`, a dict's `get`, `keys`, `values` and `items`.

use std::rc::Rc;

use super::super::process::{Processor, R};
use super::super::value::{Dict, Value, py_eq};

impl Processor<'_> {
    /// `recv.name(args…, kwargs…)`.
    pub(super) fn call_method(
        &mut self,
        recv: &Value,
        name: &str,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
    ) -> R<Value> {
        match recv {
            Value::Str(s) => self.str_method(s, name, &args, &kwargs),
            Value::List(items) | Value::Tuple(items) => self.sequence_method(items, name, &args),
            Value::Dict(d) => self.dict_method(d, name, &args),
            _ => Err(self.fail(format!("{name}() is not supported"))),
        }
    }

    fn str_method(
        &mut self,
        s: &str,
        name: &str,
        args: &[Value],
        kwargs: &[(String, Value)],
    ) -> R<Value> {
        let arg_str = |i: usize| args.get(i).map(Value::to_py_str);
        Ok(match name {
            "split" | "rsplit" => self.str_split(s, name, args, kwargs)?,
            "format" => self.str_format(s, args, kwargs)?,
            "join" => self.str_join(s, args)?,
            "capitalize" => capitalize(s),
            "title" => title(s),
            "zfill" => zfill(s, args),
            "splitlines" => Value::List(Rc::new(s.lines().map(Value::str).collect())),
            "strip" | "lstrip" | "rstrip" => {
                let chars = arg_str(0);
                let pred = |c: char| match &chars {
                    Some(cs) => cs.contains(c),
                    None => c.is_whitespace(),
                };
                Value::str(match name {
                    "strip" => s.trim_matches(pred),
                    "lstrip" => s.trim_start_matches(pred),
                    _ => s.trim_end_matches(pred),
                })
            }
            "lower" => Value::str(&s.to_lowercase()),
            "upper" => Value::str(&s.to_uppercase()),
            "replace" => {
                self.arity("replace", args, 2, 3)?;
                let (a, b) = (args[0].to_py_str(), args[1].to_py_str());
                let out = match args.get(2).and_then(Value::as_int) {
                    Some(n) if n >= 0 => s.replacen(&a, &b, n as usize),
                    _ => s.replace(&a, &b),
                };
                self.charge_text(out.len())?;
                Value::str(&out)
            }
            "startswith" | "endswith" => {
                self.arity(name, args, 1, 1)?;
                let pats = match &args[0] {
                    Value::Tuple(t) => t.iter().map(Value::to_py_str).collect(),
                    v => vec![v.to_py_str()],
                };
                Value::Bool(pats.iter().any(|p| {
                    if name == "startswith" {
                        s.starts_with(p.as_str())
                    } else {
                        s.ends_with(p.as_str())
                    }
                }))
            }
            "find" | "index" => {
                self.arity(name, args, 1, 1)?;
                let p = args[0].to_py_str();
                match s.find(p.as_str()) {
                    Some(i) => Value::Int(s[..i].chars().count() as i64),
                    None if name == "find" => Value::Int(-1),
                    None => return Err(self.fail("substring not found")),
                }
            }
            "count" => {
                self.arity("count", args, 1, 1)?;
                let p = args[0].to_py_str();
                Value::Int(if p.is_empty() {
                    s.chars().count() as i64 + 1
                } else {
                    s.matches(p.as_str()).count() as i64
                })
            }
            "isdigit" => Value::Bool(!s.is_empty() && s.chars().all(|c| c.is_ascii_digit())),
            "isalpha" => Value::Bool(!s.is_empty() && s.chars().all(char::is_alphabetic)),
            _ => return Err(self.fail(format!("str.{name}() is not supported"))),
        })
    }

    /// `str.split` and `str.rsplit`, with `sep` and `maxsplit` (positional or named).
    fn str_split(
        &self,
        s: &str,
        name: &str,
        args: &[Value],
        kwargs: &[(String, Value)],
    ) -> R<Value> {
        let kw = |k: &str| kwargs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        let sep = args.first().cloned().or_else(|| kw("sep"));
        let max = args
            .get(1)
            .cloned()
            .or_else(|| kw("maxsplit"))
            .and_then(|v| v.as_int())
            .unwrap_or(-1);
        let parts: Vec<String> = match sep {
            None | Some(Value::None) => {
                if max < 0 {
                    s.split_whitespace().map(str::to_owned).collect()
                } else {
                    let mut out = Vec::new();
                    let mut rest = s.trim_start();
                    while !rest.is_empty() && (out.len() as i64) < max {
                        let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
                        out.push(rest[..end].to_owned());
                        rest = rest[end..].trim_start();
                    }
                    if !rest.is_empty() {
                        out.push(rest.to_owned());
                    }
                    out
                }
            }
            Some(sep) => {
                let sep = sep.to_py_str();
                if sep.is_empty() {
                    return Err(self.fail("empty separator"));
                }
                if max < 0 {
                    s.split(sep.as_str()).map(str::to_owned).collect()
                } else if name == "rsplit" {
                    let mut v: Vec<String> = s
                        .rsplitn(max as usize + 1, sep.as_str())
                        .map(str::to_owned)
                        .collect();
                    v.reverse();
                    v
                } else {
                    s.splitn(max as usize + 1, sep.as_str())
                        .map(str::to_owned)
                        .collect()
                }
            }
        };
        Ok(Value::List(Rc::new(
            parts.iter().map(|p| Value::str(p)).collect(),
        )))
    }

    /// `str.format`: `{}`, `{0}`, `{name}` fields, `{{`/`}}` escapes and a `.Nf` spec.
    fn str_format(&self, s: &str, args: &[Value], kwargs: &[(String, Value)]) -> R<Value> {
        let kw = |k: &str| kwargs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        let mut out = String::new();
        let mut auto = 0usize;
        let mut rest = s;
        while let Some(i) = rest.find(['{', '}']) {
            out.push_str(&rest[..i]);
            let c = rest.as_bytes()[i];
            if rest[i + 1..].starts_with(c as char) {
                out.push(c as char);
                rest = &rest[i + 2..];
                continue;
            }
            if c == b'}' {
                return Err(self.fail("Single '}' encountered in format string"));
            }
            let end = rest[i..]
                .find('}')
                .ok_or_else(|| self.fail("Single '{' encountered in format string"))?;
            let field = &rest[i + 1..i + end];
            let (key, spec) = field.split_once(':').unwrap_or((field, ""));
            let v = if key.is_empty() {
                auto += 1;
                args.get(auto - 1).cloned()
            } else if let Ok(k) = key.parse::<usize>() {
                args.get(k).cloned()
            } else {
                kw(key)
            }
            .ok_or_else(|| self.fail(format!("Replacement index {key} out of range")))?;
            match (
                spec.strip_prefix('.').and_then(|p| p.strip_suffix('f')),
                v.as_f64(),
            ) {
                (Some(p), Some(f)) => {
                    let p: usize = p.parse().unwrap_or(6);
                    out.push_str(&format!("{f:.p$}"));
                }
                _ => out.push_str(&v.to_py_str()),
            }
            rest = &rest[i + end + 1..];
        }
        out.push_str(rest);
        Ok(Value::str(&out))
    }

    /// `sep.join(items)`: every item a string.
    fn str_join(&mut self, s: &str, args: &[Value]) -> R<Value> {
        self.arity("join", args, 1, 1)?;
        let items = self.iterate(&args[0])?;
        let mut parts = Vec::with_capacity(items.len());
        for v in items {
            match v {
                Value::Str(x) => parts.push(x.to_string()),
                other => {
                    return Err(self.fail(format!(
                        "sequence item: expected str instance, {} found",
                        other.type_name()
                    )));
                }
            }
        }
        let out = parts.join(s);
        self.charge_text(out.len())?;
        Ok(Value::str(&out))
    }

    /// A list's or a tuple's `index` and `count`.
    fn sequence_method(&self, items: &[Value], name: &str, args: &[Value]) -> R<Value> {
        self.arity(name, args, 1, 1)?;
        Ok(match name {
            "index" => match items.iter().position(|v| py_eq(v, &args[0])) {
                Some(i) => Value::Int(i as i64),
                None => {
                    return Err(self.fail(format!("{} is not in list", args[0].to_py_str())));
                }
            },
            _ => Value::Int(items.iter().filter(|v| py_eq(v, &args[0])).count() as i64),
        })
    }

    /// A dict's `get`, `keys`, `values` and `items`.
    fn dict_method(&self, d: &Dict, name: &str, args: &[Value]) -> R<Value> {
        Ok(match name {
            "get" => {
                self.arity("get", args, 1, 2)?;
                d.get(&args[0])
                    .cloned()
                    .unwrap_or_else(|| args.get(1).cloned().unwrap_or(Value::None))
            }
            "keys" => Value::List(Rc::new(d.entries.iter().map(|(k, _)| k.clone()).collect())),
            "values" => Value::List(Rc::new(d.entries.iter().map(|(_, v)| v.clone()).collect())),
            _ => Value::List(Rc::new(
                d.entries
                    .iter()
                    .map(|(k, v)| Value::Tuple(Rc::new(vec![k.clone(), v.clone()])))
                    .collect(),
            )),
        })
    }
}

/// `str.capitalize`: the first character upper case, the rest lower case.
fn capitalize(s: &str) -> Value {
    let mut c = s.chars();
    Value::str(&match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + &c.as_str().to_lowercase(),
        None => String::new(),
    })
}

/// `str.title`: each run of letters capitalized.
fn title(s: &str) -> Value {
    let mut out = String::new();
    let mut prev_alpha = false;
    for c in s.chars() {
        if prev_alpha {
            out.extend(c.to_lowercase());
        } else {
            out.extend(c.to_uppercase());
        }
        prev_alpha = c.is_alphabetic();
    }
    Value::str(&out)
}

/// `str.zfill(width)`: zeros after the sign up to `width` characters.
fn zfill(s: &str, args: &[Value]) -> Value {
    let w = args.first().and_then(Value::as_int).unwrap_or(0).max(0) as usize;
    let len = s.chars().count();
    if len >= w {
        Value::str(s)
    } else {
        let (sign, body) = match s.strip_prefix(['-', '+']) {
            Some(b) => (&s[..1], b),
            None => ("", s),
        };
        Value::str(&format!("{sign}{}{body}", "0".repeat(w - len)))
    }
}
