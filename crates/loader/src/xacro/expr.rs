//! The lexer and parser of `${…}` expressions: the subset of Python's expression
//! grammar robot descriptions use (literals, names, attribute access, calls with keyword
//! arguments, subscripts and slices, arithmetic with `**`, comparisons and `in`,
//! `and`/`or`/`not`, `a if c else b`, lists, tuples, dicts and list comprehensions).
//! Statements, lambdas and assignments are not expressions and are refused.

use std::rc::Rc;

use super::value::Value;

/// Deepest nesting of parentheses, brackets and operators (guards the parser's stack).
const MAX_NESTING: usize = 200;

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Name(String),
    Int(i64),
    Float(f64),
    Str(String),
    Op(&'static str),
}

/// A binary arithmetic operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    FloorDiv,
    Mod,
    Pow,
}

/// A comparison operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    In,
    NotIn,
    Is,
    IsNot,
}

/// A parsed expression.
#[derive(Clone, Debug)]
pub(crate) enum Expr {
    Const(Value),
    Name(String),
    List(Vec<Expr>),
    Tuple(Vec<Expr>),
    Dict(Vec<(Expr, Expr)>),
    Attr(Box<Expr>, String),
    Index(Box<Expr>, Box<Expr>),
    Slice(Box<Expr>, [Option<Box<Expr>>; 3]),
    Call(Box<Expr>, Vec<Expr>, Vec<(String, Expr)>),
    Neg(Box<Expr>),
    Pos(Box<Expr>),
    Not(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    And(Box<Expr>, Box<Expr>),
    Or(Box<Expr>, Box<Expr>),
    Compare(Box<Expr>, Vec<(CmpOp, Expr)>),
    IfElse(Box<Expr>, Box<Expr>, Box<Expr>),
    /// `[elt for names in iter if cond]`.
    ListComp {
        elt: Box<Expr>,
        names: Vec<String>,
        iter: Box<Expr>,
        cond: Option<Box<Expr>>,
    },
}

const KEYWORDS: &[&str] = &[
    "False", "None", "True", "and", "as", "assert", "async", "await", "break", "class", "continue",
    "def", "del", "elif", "else", "except", "finally", "for", "from", "global", "if", "import",
    "in", "is", "lambda", "nonlocal", "not", "or", "pass", "raise", "return", "try", "while",
    "with", "yield",
];

/// Whether `name` is a Python identifier that is not a keyword (what xacro accepts as a
/// property name).
pub(crate) fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_alphabetic() || c == '_')
        && chars.all(|c| c.is_alphanumeric() || c == '_')
        && !KEYWORDS.contains(&name)
}

const OPS: &[&str] = &[
    "**", "//", "==", "!=", "<=", ">=", "<<", ">>", "->", ":=", "+", "-", "*", "/", "%", "<", ">",
    "(", ")", "[", "]", "{", "}", ",", ":", ".", "=", "~", "&", "|", "^", "@", ";",
];

fn lex(src: &str) -> Result<Vec<Tok>, String> {
    let b = src.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() || c == b'\\' && b.get(i + 1) == Some(&b'\n') {
            i += 1;
            continue;
        }
        if c == b'#' {
            return Err("invalid syntax: comments are not allowed in an expression".into());
        }
        let rest = &src[i..];
        // String literals, with optional prefixes r/b/u.
        let (prefix_len, raw) = match c {
            b'r' | b'R' if matches!(b.get(i + 1), Some(b'\'' | b'"')) => (1, true),
            b'u' | b'U' | b'b' | b'B' if matches!(b.get(i + 1), Some(b'\'' | b'"')) => (1, false),
            _ => (0, false),
        };
        if matches!(b.get(i + prefix_len), Some(b'\'' | b'"')) {
            let q = b[i + prefix_len];
            let triple =
                b.get(i + prefix_len + 1) == Some(&q) && b.get(i + prefix_len + 2) == Some(&q);
            let mut j = i + prefix_len + if triple { 3 } else { 1 };
            let mut s = String::new();
            loop {
                if j >= b.len() {
                    return Err("EOL while scanning string literal".into());
                }
                if triple {
                    if b[j] == q && b.get(j + 1) == Some(&q) && b.get(j + 2) == Some(&q) {
                        j += 3;
                        break;
                    }
                } else if b[j] == q {
                    j += 1;
                    break;
                } else if b[j] == b'\n' {
                    return Err("EOL while scanning string literal".into());
                }
                if b[j] == b'\\' && j + 1 < b.len() {
                    let e = b[j + 1];
                    if raw {
                        s.push('\\');
                        s.push(e as char);
                        j += 2;
                        continue;
                    }
                    let mapped = match e {
                        b'n' => Some('\n'),
                        b't' => Some('\t'),
                        b'r' => Some('\r'),
                        b'0' => Some('\0'),
                        b'\\' => Some('\\'),
                        b'\'' => Some('\''),
                        b'"' => Some('"'),
                        b'\n' => None,
                        _ => {
                            s.push('\\');
                            j += 1;
                            continue;
                        }
                    };
                    if let Some(m) = mapped {
                        s.push(m);
                    }
                    j += 2;
                    continue;
                }
                let ch = src[j..].chars().next().unwrap_or('\u{fffd}');
                s.push(ch);
                j += ch.len_utf8();
            }
            out.push(Tok::Str(s));
            i = j;
            continue;
        }
        if c.is_ascii_digit() || c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit) {
            let (tok, len) = lex_number(rest)?;
            out.push(tok);
            i += len;
            continue;
        }
        let ch = rest.chars().next().unwrap_or(' ');
        if ch.is_alphabetic() || ch == '_' {
            let len = rest
                .char_indices()
                .find(|(_, c)| !(c.is_alphanumeric() || *c == '_'))
                .map_or(rest.len(), |(k, _)| k);
            out.push(Tok::Name(rest[..len].to_owned()));
            i += len;
            continue;
        }
        match OPS.iter().find(|op| rest.starts_with(**op)) {
            Some(op) => {
                out.push(Tok::Op(op));
                i += op.len();
            }
            None => return Err(format!("invalid character {ch:?}")),
        }
    }
    Ok(out)
}

fn lex_number(s: &str) -> Result<(Tok, usize), String> {
    let b = s.as_bytes();
    if b.len() > 1 && b[0] == b'0' && matches!(b[1], b'x' | b'X' | b'o' | b'O' | b'b' | b'B') {
        let radix = match b[1] {
            b'x' | b'X' => 16,
            b'o' | b'O' => 8,
            _ => 2,
        };
        let len = 2 + s[2..]
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(s.len() - 2);
        let digits: String = s[2..len].chars().filter(|c| *c != '_').collect();
        let v = i64::from_str_radix(&digits, radix)
            .map_err(|_| format!("invalid number literal {:?}", &s[..len]))?;
        return Ok((Tok::Int(v), len));
    }
    let mut i = 0;
    let mut float = false;
    let digits = |i: &mut usize| {
        while *i < b.len() && (b[*i].is_ascii_digit() || b[*i] == b'_') {
            *i += 1;
        }
    };
    digits(&mut i);
    if i < b.len() && b[i] == b'.' {
        float = true;
        i += 1;
        digits(&mut i);
    }
    if i < b.len() && matches!(b[i], b'e' | b'E') {
        let mut j = i + 1;
        if j < b.len() && matches!(b[j], b'+' | b'-') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            float = true;
            i = j;
            digits(&mut i);
        }
    }
    let text: String = s[..i].chars().filter(|c| *c != '_').collect();
    if i < b.len() && (b[i] as char).is_alphanumeric() {
        if matches!(b[i], b'j' | b'J') {
            return Err("complex numbers are not supported".into());
        }
        return Err(format!("invalid number literal {:?}", &s[..=i]));
    }
    if float {
        let v: f64 = text
            .parse()
            .map_err(|_| format!("invalid number literal {text:?}"))?;
        Ok((Tok::Float(v), i))
    } else {
        if text.len() > 1 && text.starts_with('0') && text.chars().any(|c| c != '0') {
            return Err(format!(
                "invalid number literal {text:?}: leading zeros in decimal integer literals are not permitted"
            ));
        }
        match text.parse::<i64>() {
            Ok(v) => Ok((Tok::Int(v), i)),
            // Beyond 64 bits: kept as the nearest float (Python would keep the exact int).
            Err(_) => Ok((Tok::Float(text.parse().unwrap_or(f64::INFINITY)), i)),
        }
    }
}

/// Parses one expression (the text inside `${…}`, already stripped).
pub(crate) fn parse(src: &str) -> Result<Expr, String> {
    let toks = lex(src)?;
    if toks.is_empty() {
        return Err("invalid syntax: empty expression".into());
    }
    let mut p = Parser {
        toks,
        pos: 0,
        depth: 0,
    };
    let e = p.expr_list()?;
    if p.pos < p.toks.len() {
        return Err(format!("invalid syntax at {}", p.describe()));
    }
    Ok(e)
}

/// Positional and keyword arguments of a call.
type CallArgs = (Vec<Expr>, Vec<(String, Expr)>);

struct Parser {
    toks: Vec<Tok>,
    pos: usize,
    depth: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos)
    }

    fn describe(&self) -> String {
        match self.peek() {
            None => "the end of the expression".into(),
            Some(Tok::Name(n)) => format!("{n:?}"),
            Some(Tok::Int(i)) => format!("{i}"),
            Some(Tok::Float(f)) => format!("{f}"),
            Some(Tok::Str(s)) => format!("{s:?}"),
            Some(Tok::Op(o)) => format!("{o:?}"),
        }
    }

    fn is_op(&self, op: &str) -> bool {
        matches!(self.peek(), Some(Tok::Op(o)) if *o == op)
    }

    fn is_kw(&self, kw: &str) -> bool {
        matches!(self.peek(), Some(Tok::Name(n)) if n == kw)
    }

    fn eat_op(&mut self, op: &str) -> bool {
        if self.is_op(op) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn eat_kw(&mut self, kw: &str) -> bool {
        if self.is_kw(kw) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect_op(&mut self, op: &str) -> Result<(), String> {
        if self.eat_op(op) {
            Ok(())
        } else {
            Err(format!(
                "invalid syntax: expected {op:?} at {}",
                self.describe()
            ))
        }
    }

    fn enter(&mut self) -> Result<(), String> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return Err(format!(
                "the expression is nested more than {MAX_NESTING} levels deep"
            ));
        }
        Ok(())
    }

    /// `a, b` (a tuple) or `a`.
    fn expr_list(&mut self) -> Result<Expr, String> {
        let first = self.expr()?;
        if !self.is_op(",") {
            return Ok(first);
        }
        let mut items = vec![first];
        while self.eat_op(",") {
            if self.at_close() {
                break;
            }
            items.push(self.expr()?);
        }
        Ok(Expr::Tuple(items))
    }

    fn at_close(&self) -> bool {
        self.peek().is_none() || self.is_op(")") || self.is_op("]") || self.is_op("}")
    }

    fn expr(&mut self) -> Result<Expr, String> {
        self.enter()?;
        if self.is_kw("lambda") {
            return Err("lambda expressions are not supported".into());
        }
        let e = self.or_test()?;
        let e = if self.eat_kw("if") {
            let cond = self.or_test()?;
            if !self.eat_kw("else") {
                return Err("invalid syntax: `a if c` needs `else`".into());
            }
            let other = self.expr()?;
            Expr::IfElse(Box::new(cond), Box::new(e), Box::new(other))
        } else {
            e
        };
        self.depth -= 1;
        Ok(e)
    }

    fn or_test(&mut self) -> Result<Expr, String> {
        let mut e = self.and_test()?;
        while self.eat_kw("or") {
            e = Expr::Or(Box::new(e), Box::new(self.and_test()?));
        }
        Ok(e)
    }

    fn and_test(&mut self) -> Result<Expr, String> {
        let mut e = self.not_test()?;
        while self.eat_kw("and") {
            e = Expr::And(Box::new(e), Box::new(self.not_test()?));
        }
        Ok(e)
    }

    fn not_test(&mut self) -> Result<Expr, String> {
        if self.eat_kw("not") {
            self.enter()?;
            let e = Expr::Not(Box::new(self.not_test()?));
            self.depth -= 1;
            return Ok(e);
        }
        self.comparison()
    }

    fn comparison(&mut self) -> Result<Expr, String> {
        let first = self.arith()?;
        let mut rest = Vec::new();
        loop {
            let op = match self.peek() {
                Some(Tok::Op("<")) => CmpOp::Lt,
                Some(Tok::Op("<=")) => CmpOp::Le,
                Some(Tok::Op(">")) => CmpOp::Gt,
                Some(Tok::Op(">=")) => CmpOp::Ge,
                Some(Tok::Op("==")) => CmpOp::Eq,
                Some(Tok::Op("!=")) => CmpOp::Ne,
                Some(Tok::Name(n)) if n == "in" => CmpOp::In,
                Some(Tok::Name(n)) if n == "is" => {
                    self.pos += 1;
                    let op = if self.eat_kw("not") {
                        CmpOp::IsNot
                    } else {
                        CmpOp::Is
                    };
                    rest.push((op, self.arith()?));
                    continue;
                }
                Some(Tok::Name(n))
                    if n == "not"
                        && matches!(self.toks.get(self.pos + 1), Some(Tok::Name(m)) if m == "in") =>
                {
                    self.pos += 2;
                    rest.push((CmpOp::NotIn, self.arith()?));
                    continue;
                }
                _ => break,
            };
            self.pos += 1;
            rest.push((op, self.arith()?));
        }
        if rest.is_empty() {
            Ok(first)
        } else {
            Ok(Expr::Compare(Box::new(first), rest))
        }
    }

    fn arith(&mut self) -> Result<Expr, String> {
        let mut e = self.term()?;
        loop {
            let op = if self.eat_op("+") {
                BinOp::Add
            } else if self.eat_op("-") {
                BinOp::Sub
            } else {
                return Ok(e);
            };
            e = Expr::Bin(op, Box::new(e), Box::new(self.term()?));
        }
    }

    fn term(&mut self) -> Result<Expr, String> {
        let mut e = self.factor()?;
        loop {
            let op = if self.eat_op("*") {
                BinOp::Mul
            } else if self.eat_op("/") {
                BinOp::Div
            } else if self.eat_op("//") {
                BinOp::FloorDiv
            } else if self.eat_op("%") {
                BinOp::Mod
            } else {
                return Ok(e);
            };
            e = Expr::Bin(op, Box::new(e), Box::new(self.factor()?));
        }
    }

    fn factor(&mut self) -> Result<Expr, String> {
        self.enter()?;
        let e = if self.eat_op("-") {
            Expr::Neg(Box::new(self.factor()?))
        } else if self.eat_op("+") {
            Expr::Pos(Box::new(self.factor()?))
        } else if self.is_op("~") {
            return Err("the bitwise operator ~ is not supported".into());
        } else {
            self.power()?
        };
        self.depth -= 1;
        Ok(e)
    }

    fn power(&mut self) -> Result<Expr, String> {
        let base = self.primary()?;
        if self.eat_op("**") {
            let exp = self.factor()?;
            return Ok(Expr::Bin(BinOp::Pow, Box::new(base), Box::new(exp)));
        }
        Ok(base)
    }

    fn primary(&mut self) -> Result<Expr, String> {
        let mut e = self.atom()?;
        loop {
            if self.eat_op(".") {
                match self.toks.get(self.pos) {
                    Some(Tok::Name(n)) => {
                        let n = n.clone();
                        self.pos += 1;
                        e = Expr::Attr(Box::new(e), n);
                    }
                    _ => {
                        return Err(format!(
                            "invalid syntax: a name must follow '.', not {}",
                            self.describe()
                        ));
                    }
                }
            } else if self.eat_op("(") {
                self.enter()?;
                let (args, kwargs) = self.call_args()?;
                self.depth -= 1;
                e = Expr::Call(Box::new(e), args, kwargs);
            } else if self.eat_op("[") {
                self.enter()?;
                e = self.subscript(e)?;
                self.depth -= 1;
            } else {
                return Ok(e);
            }
        }
    }

    fn call_args(&mut self) -> Result<CallArgs, String> {
        let mut args = Vec::new();
        let mut kwargs = Vec::new();
        while !self.eat_op(")") {
            if self.is_op("*") || self.is_op("**") {
                return Err("argument unpacking (*args, **kwargs) is not supported".into());
            }
            let keyword = match (self.toks.get(self.pos), self.toks.get(self.pos + 1)) {
                (Some(Tok::Name(n)), Some(Tok::Op("="))) => Some(n.clone()),
                _ => None,
            };
            if let Some(k) = keyword {
                self.pos += 2;
                kwargs.push((k, self.expr()?));
            } else {
                if !kwargs.is_empty() {
                    return Err("positional argument follows keyword argument".into());
                }
                let a = self.expr()?;
                if self.is_kw("for") {
                    let comp = self.comprehension(a)?;
                    args.push(comp);
                } else {
                    args.push(a);
                }
            }
            if !self.eat_op(",") {
                self.expect_op(")")?;
                break;
            }
        }
        Ok((args, kwargs))
    }

    fn subscript(&mut self, target: Expr) -> Result<Expr, String> {
        let mut parts: [Option<Box<Expr>>; 3] = [None, None, None];
        let mut slice = false;
        let mut k = 0;
        loop {
            if self.eat_op("]") {
                break;
            }
            if self.eat_op(":") {
                slice = true;
                k += 1;
                if k > 2 {
                    return Err("invalid syntax in slice".into());
                }
                continue;
            }
            if parts[k].is_some() {
                return Err(format!(
                    "invalid syntax in subscript at {}",
                    self.describe()
                ));
            }
            parts[k] = Some(Box::new(self.expr_list()?));
        }
        if slice {
            Ok(Expr::Slice(Box::new(target), parts))
        } else {
            match parts[0].take() {
                Some(index) => Ok(Expr::Index(Box::new(target), index)),
                None => Err("invalid syntax: empty subscript".into()),
            }
        }
    }

    fn comprehension(&mut self, elt: Expr) -> Result<Expr, String> {
        self.eat_kw("for");
        let mut names = Vec::new();
        loop {
            match self.toks.get(self.pos) {
                Some(Tok::Name(n)) if is_identifier(n) => {
                    names.push(n.clone());
                    self.pos += 1;
                }
                _ => return Err("invalid syntax in comprehension".into()),
            }
            if !self.eat_op(",") {
                break;
            }
        }
        if !self.eat_kw("in") {
            return Err("invalid syntax: comprehension needs `in`".into());
        }
        let iter = self.or_test()?;
        let cond = if self.eat_kw("if") {
            Some(Box::new(self.or_test()?))
        } else {
            None
        };
        if self.is_kw("for") {
            return Err("nested comprehensions are not supported".into());
        }
        Ok(Expr::ListComp {
            elt: Box::new(elt),
            names,
            iter: Box::new(iter),
            cond,
        })
    }

    fn atom(&mut self) -> Result<Expr, String> {
        let Some(tok) = self.toks.get(self.pos).cloned() else {
            return Err("invalid syntax: unexpected end of expression".into());
        };
        self.pos += 1;
        match tok {
            Tok::Int(i) => Ok(Expr::Const(Value::Int(i))),
            Tok::Float(f) => Ok(Expr::Const(Value::Float(f))),
            Tok::Str(mut s) => {
                while let Some(Tok::Str(t)) = self.peek() {
                    s.push_str(t);
                    self.pos += 1;
                }
                Ok(Expr::Const(Value::Str(Rc::from(s))))
            }
            Tok::Name(n) => match n.as_str() {
                "True" => Ok(Expr::Const(Value::Bool(true))),
                "False" => Ok(Expr::Const(Value::Bool(false))),
                "None" => Ok(Expr::Const(Value::None)),
                _ if KEYWORDS.contains(&n.as_str()) => {
                    Err(format!("invalid syntax: unexpected keyword {n:?}"))
                }
                _ => Ok(Expr::Name(n)),
            },
            Tok::Op("(") => {
                self.enter()?;
                if self.eat_op(")") {
                    self.depth -= 1;
                    return Ok(Expr::Tuple(Vec::new()));
                }
                let first = self.expr()?;
                let e = if self.is_kw("for") {
                    // A generator expression: evaluated as a list (what sum/min/max/
                    // any/all take it for).
                    let c = self.comprehension(first)?;
                    self.expect_op(")")?;
                    c
                } else if self.eat_op(")") {
                    first
                } else {
                    let mut items = vec![first];
                    while self.eat_op(",") {
                        if self.is_op(")") {
                            break;
                        }
                        items.push(self.expr()?);
                    }
                    self.expect_op(")")?;
                    Expr::Tuple(items)
                };
                self.depth -= 1;
                Ok(e)
            }
            Tok::Op("[") => {
                self.enter()?;
                let mut items = Vec::new();
                if !self.eat_op("]") {
                    let first = self.expr()?;
                    if self.is_kw("for") {
                        let c = self.comprehension(first)?;
                        self.expect_op("]")?;
                        self.depth -= 1;
                        return Ok(c);
                    }
                    items.push(first);
                    while self.eat_op(",") {
                        if self.is_op("]") {
                            break;
                        }
                        items.push(self.expr()?);
                    }
                    self.expect_op("]")?;
                }
                self.depth -= 1;
                Ok(Expr::List(items))
            }
            Tok::Op("{") => {
                self.enter()?;
                let mut items = Vec::new();
                while !self.eat_op("}") {
                    let k = self.expr()?;
                    self.expect_op(":")?;
                    let v = self.expr()?;
                    items.push((k, v));
                    if !self.eat_op(",") {
                        self.expect_op("}")?;
                        break;
                    }
                }
                self.depth -= 1;
                Ok(Expr::Dict(items))
            }
            Tok::Op(o) => Err(format!("invalid syntax at {o:?}")),
        }
    }
}

/// The names an expression refers to that start with `__` (xacro refuses them).
pub(crate) fn dunder_names(src: &str) -> Vec<String> {
    lex(src)
        .unwrap_or_default()
        .into_iter()
        .filter_map(|t| match t {
            Tok::Name(n) if n.starts_with("__") => Some(n),
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_what_descriptions_write() {
        for src in [
            "-pi/2",
            "a if b else c",
            "x ** 2 + y ** 2",
            "d['k'].x",
            "'a' in s and not b",
            "[1, 2, 3][0:2]",
            "dict(a=1, b=2)",
            "'0 0 0'.split()",
            "[x * 2 for x in range(3) if x]",
            "a < b <= c",
            "x is not None",
            "(1,)",
            "f(x)(y)[0]",
        ] {
            parse(src).unwrap_or_else(|e| panic!("{src}: {e}"));
        }
        for bad in [
            "",
            "1 +",
            "a if b",
            "(1",
            "lambda: 1",
            "x = 1",
            "1 2",
            "'abc",
            "09",
        ] {
            assert!(parse(bad).is_err(), "{bad}");
        }
        let deep = "(".repeat(1000) + "1" + &")".repeat(1000);
        assert!(parse(&deep).unwrap_err().contains("nested"));
    }
}
