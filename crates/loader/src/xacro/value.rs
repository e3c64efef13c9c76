//! The values of xacro's `${…}` expressions (the Python subset), and how Python prints
//! them: `str()` of a float is its shortest round-trip form (`2.0`, `1e-05`, `1e+16`),
//! booleans are `True`/`False`, strings inside lists are quoted as `repr()` quotes them.

use std::fmt::Write as _;
use std::rc::Rc;

use super::process::MAX_TEXT;
use super::scope::Scope;
use super::xml::Element;

/// A Python value.
#[derive(Clone, Debug)]
pub(crate) enum Value {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(Rc<str>),
    List(Rc<Vec<Value>>),
    Tuple(Rc<Vec<Value>>),
    Dict(Rc<Dict>),
    /// A property namespace (`ns=` of an include): `${ns.name}`.
    Ns(Rc<Scope>),
    /// One of the built-in namespaces: `math`, `python`, `xacro`.
    Module(&'static str),
    /// A built-in function, by its qualified name (`len`, `math.sin`, `xacro.load_yaml`).
    Func(&'static str),
    /// A method bound to its receiver (`'a b'.split`).
    Method(Rc<(Value, String)>),
    /// A block (a macro's `*param`, or a property without `value`).
    Block(Rc<Element>),
}

/// A dictionary: insertion-ordered pairs (small in practice: YAML records, `dict(a=1)`).
#[derive(Debug, Default)]
pub(crate) struct Dict {
    pub entries: Vec<(Value, Value)>,
    /// Loaded from YAML: keys are also attributes (`d.key`), as xacro's YamlDictWrapper.
    pub dotted: bool,
}

impl Dict {
    pub(crate) fn get(&self, key: &Value) -> Option<&Value> {
        self.entries
            .iter()
            .find(|(k, _)| py_eq(k, key))
            .map(|(_, v)| v)
    }
}

impl Value {
    pub(crate) fn str(s: &str) -> Value {
        Value::Str(Rc::from(s))
    }

    /// The Python type name (for error messages).
    pub(crate) fn type_name(&self) -> &'static str {
        match self {
            Value::None => "NoneType",
            Value::Bool(_) => "bool",
            Value::Int(_) => "int",
            Value::Float(_) => "float",
            Value::Str(_) => "str",
            Value::List(_) => "list",
            Value::Tuple(_) => "tuple",
            Value::Dict(_) => "dict",
            Value::Ns(_) => "NameSpace",
            Value::Module(_) => "module",
            Value::Func(_) | Value::Method(_) => "builtin_function_or_method",
            Value::Block(_) => "Element",
        }
    }

    /// Python's truth value.
    pub(crate) fn truthy(&self) -> bool {
        match self {
            Value::None => false,
            Value::Bool(b) => *b,
            Value::Int(i) => *i != 0,
            Value::Float(f) => *f != 0.0,
            Value::Str(s) => !s.is_empty(),
            Value::List(l) | Value::Tuple(l) => !l.is_empty(),
            Value::Dict(d) => !d.entries.is_empty(),
            _ => true,
        }
    }

    /// The value as a float, if it is a number (bools are numbers in Python).
    pub(crate) fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Bool(b) => Some(f64::from(u8::from(*b))),
            Value::Int(i) => Some(*i as f64),
            Value::Float(f) => Some(*f),
            _ => None,
        }
    }

    /// The value as an integer, if it is an int or a bool.
    pub(crate) fn as_int(&self) -> Option<i64> {
        match self {
            Value::Bool(b) => Some(i64::from(*b)),
            Value::Int(i) => Some(*i),
            _ => None,
        }
    }

    /// `str(value)`, as Python prints it.
    pub(crate) fn to_py_str(&self) -> String {
        match self {
            Value::Str(s) => s.to_string(),
            other => {
                let mut out = String::new();
                other.write_repr(&mut out);
                out
            }
        }
    }

    /// `repr(value)`. Stops once `out` is longer than the longest value allowed
    /// ([`MAX_TEXT`]): the caller refuses what is that long (a YAML alias bomb prints
    /// to terabytes).
    pub(crate) fn write_repr(&self, out: &mut String) {
        if out.len() > MAX_TEXT {
            return;
        }
        match self {
            Value::None => out.push_str("None"),
            Value::Bool(true) => out.push_str("True"),
            Value::Bool(false) => out.push_str("False"),
            Value::Int(i) => {
                let _ = write!(out, "{i}");
            }
            Value::Float(f) => out.push_str(&float_repr(*f)),
            Value::Str(s) => str_repr(s, out),
            Value::List(items) => {
                out.push('[');
                for (i, v) in items.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    v.write_repr(out);
                }
                out.push(']');
            }
            Value::Tuple(items) => {
                out.push('(');
                for (i, v) in items.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    v.write_repr(out);
                }
                if items.len() == 1 {
                    out.push(',');
                }
                out.push(')');
            }
            Value::Dict(d) => {
                out.push('{');
                for (i, (k, v)) in d.entries.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    k.write_repr(out);
                    out.push_str(": ");
                    v.write_repr(out);
                }
                out.push('}');
            }
            Value::Ns(_) => out.push_str("<namespace>"),
            Value::Module(m) => {
                let _ = write!(out, "<module '{m}'>");
            }
            Value::Func(f) => {
                let _ = write!(out, "<built-in function {f}>");
            }
            Value::Method(m) => {
                let _ = write!(out, "<built-in method {}>", m.1);
            }
            Value::Block(e) => {
                let _ = write!(out, "<DOM Element: {}>", e.name);
            }
        }
    }
}

/// Python's `repr()` of a string: single quotes unless the text holds a single quote
/// and no double quote.
pub(crate) fn str_repr(s: &str, out: &mut String) {
    let quote = if s.contains('\'') && !s.contains('"') {
        '"'
    } else {
        '\''
    };
    out.push(quote);
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c == quote => {
                out.push('\\');
                out.push(c);
            }
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                let _ = write!(out, "\\x{:02x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push(quote);
}

/// Python's `repr()` / `str()` of a float: the shortest digits that round-trip, fixed
/// notation for exponents -4 ≤ e < 16 (always with a fractional part), scientific
/// otherwise (`1e-05`, `1.5e+16`).
pub(crate) fn float_repr(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    if x == 0.0 {
        return if x.is_sign_negative() { "-0.0" } else { "0.0" }.into();
    }
    let sci = format!("{:e}", x.abs());
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let mut out = String::new();
    if x < 0.0 {
        out.push('-');
    }
    if !(-4..16).contains(&exp) {
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        let _ = write!(
            out,
            "e{}{:02}",
            if exp < 0 { '-' } else { '+' },
            exp.unsigned_abs()
        );
    } else if exp >= 0 {
        let int_len = exp as usize + 1;
        if digits.len() <= int_len {
            out.push_str(&digits);
            out.extend(std::iter::repeat_n('0', int_len - digits.len()));
            out.push_str(".0");
        } else {
            out.push_str(&digits[..int_len]);
            out.push('.');
            out.push_str(&digits[int_len..]);
        }
    } else {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-exp - 1) as usize));
        out.push_str(&digits);
    }
    out
}

/// Python's `==`.
pub(crate) fn py_eq(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::None, Value::None) => true,
        (Value::Str(x), Value::Str(y)) => x == y,
        (Value::List(x), Value::List(y)) | (Value::Tuple(x), Value::Tuple(y)) => {
            x.len() == y.len() && x.iter().zip(y.iter()).all(|(p, q)| py_eq(p, q))
        }
        (Value::Dict(x), Value::Dict(y)) => {
            x.entries.len() == y.entries.len()
                && x.entries
                    .iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| py_eq(v, w)))
        }
        (Value::Int(x), Value::Int(y)) => x == y,
        _ => match (a.as_f64(), b.as_f64()) {
            (Some(x), Some(y)) => x == y,
            _ => match (a, b) {
                (Value::Func(x), Value::Func(y)) => x == y,
                (Value::Module(x), Value::Module(y)) => x == y,
                (Value::Ns(x), Value::Ns(y)) => Rc::ptr_eq(x, y),
                (Value::Block(x), Value::Block(y)) => Rc::ptr_eq(x, y),
                _ => false,
            },
        },
    }
}

/// Python's `int(text)` for a string: decimal digits with an optional sign, surrounding
/// whitespace allowed, single underscores between digits.
pub(crate) fn parse_py_int(s: &str) -> Option<i64> {
    let t = s.trim();
    let (neg, body) = match t.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, t.strip_prefix('+').unwrap_or(t)),
    };
    if body.is_empty()
        || body.starts_with('_')
        || body.ends_with('_')
        || body.contains("__")
        || !body.chars().all(|c| c.is_ascii_digit() || c == '_')
    {
        return None;
    }
    let digits: String = body.chars().filter(|c| *c != '_').collect();
    let v: i64 = digits.parse().ok()?;
    Some(if neg { -v } else { v })
}

/// Python's `float(text)`: decimal and scientific notation, `inf`, `infinity`, `nan`
/// (any case, optional sign), surrounding whitespace allowed.
pub(crate) fn parse_py_float(s: &str) -> Option<f64> {
    let t = s.trim();
    let (sign, body) = match t.strip_prefix('-') {
        Some(r) => (-1.0, r),
        None => (1.0, t.strip_prefix('+').unwrap_or(t)),
    };
    let lower = body.to_ascii_lowercase();
    match lower.as_str() {
        "inf" | "infinity" => return Some(sign * f64::INFINITY),
        "nan" => return Some(f64::NAN),
        _ => {}
    }
    if body.is_empty()
        || !body
            .chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-' | '_'))
        || !body
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_digit() || c == '.')
    {
        return None;
    }
    if body.contains('_') {
        // Underscores only between digits.
        let b = body.as_bytes();
        for (i, c) in b.iter().enumerate() {
            if *c == b'_'
                && !(i > 0
                    && i + 1 < b.len()
                    && b[i - 1].is_ascii_digit()
                    && b[i + 1].is_ascii_digit())
            {
                return None;
            }
        }
    }
    let clean: String = body.chars().filter(|c| *c != '_').collect();
    clean.parse::<f64>().ok().map(|v| sign * v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_print_as_python_does() {
        for (x, s) in [
            (2.0, "2.0"),
            (1e-5, "1e-05"),
            (0.0001, "0.0001"),
            (1e16, "1e+16"),
            (1.5e16, "1.5e+16"),
            (123456789012345.6, "123456789012345.6"),
            (0.1 + 0.2, "0.30000000000000004"),
            (-0.5, "-0.5"),
            (std::f64::consts::PI, "3.141592653589793"),
            (1e22, "1e+22"),
            (2.5e-7, "2.5e-07"),
            (-0.0, "-0.0"),
            (100.0, "100.0"),
        ] {
            assert_eq!(float_repr(x), s, "{x}");
        }
    }

    #[test]
    fn reprs_of_containers() {
        let v = Value::List(Rc::new(vec![
            Value::Int(1),
            Value::str("a'b"),
            Value::Float(0.5),
            Value::Bool(true),
            Value::None,
            Value::Tuple(Rc::new(vec![Value::Int(1)])),
        ]));
        assert_eq!(v.to_py_str(), "[1, \"a'b\", 0.5, True, None, (1,)]");
    }

    #[test]
    fn python_number_parsing() {
        assert_eq!(parse_py_int(" 12 "), Some(12));
        assert_eq!(parse_py_int("1.0"), None);
        assert_eq!(parse_py_int("1_0"), Some(10));
        assert_eq!(parse_py_float("1e-3"), Some(1e-3));
        assert_eq!(parse_py_float(".5"), Some(0.5));
        assert_eq!(parse_py_float("-inf"), Some(f64::NEG_INFINITY));
        assert_eq!(parse_py_float("0x10"), None);
        assert_eq!(parse_py_float("abc"), None);
    }
}
