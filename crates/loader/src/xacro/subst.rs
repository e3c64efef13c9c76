//! Substitution args, as xacro 2.x's `substitution_args.py` resolves them: `$(arg NAME)`,
//! `$(find PKG)`, `$(env VAR)`, `$(optenv VAR default words…)`, `$(eval EXPR)` and
//! `$(cwd)`. `$(dirname)` fails, as it does in xacro 2.1.1.

use super::eval::Env;
use super::process::{Processor, R};

const VALID: &str = "['find', 'env', 'optenv', 'dirname', 'arg']";

impl Processor<'_> {
    /// Resolves one `$(…)` (the whole text, parentheses included).
    pub(crate) fn substitute(&mut self, s: &str) -> R<String> {
        if s == "$(cwd)" {
            return std::env::current_dir()
                .map(|d| d.display().to_string())
                .map_err(|e| self.fail(format!("$(cwd): {e}")));
        }
        if let Some(body) = s.strip_prefix("$(eval ").and_then(|b| b.strip_suffix(')')) {
            if body.contains("__") {
                return Err(self.fail("$(eval ...) may not contain double underscore expressions"));
            }
            let v = self.eval_source(body, Env::Args)?;
            return Ok(v.to_py_str());
        }
        let first = self.resolve_pass(s, false)?;
        self.resolve_pass(&first, true)
    }

    /// `_resolve_args`: every `$(command args)` of `s` replaced (only `find` when
    /// `find_only`, as xacro's second pass does).
    fn resolve_pass(&mut self, s: &str, find_only: bool) -> R<String> {
        let mut resolved = s.to_owned();
        for a in self.collect_args(s)? {
            let parts: Vec<&str> = a.split(' ').filter(|p| !p.is_empty()).collect();
            let Some(&command) = parts.first() else {
                return Err(self.fail(format!(
                    "Unknown substitution command []. Valid commands are {VALID}"
                )));
            };
            let args = &parts[1..];
            if find_only && command != "find" {
                if !["find", "env", "optenv", "dirname", "arg"].contains(&command) {
                    return Err(self.fail(format!(
                        "Unknown substitution command [{a}]. Valid commands are {VALID}"
                    )));
                }
                continue;
            }
            let value = match command {
                "env" => {
                    if args.len() != 1 {
                        return Err(self.fail(format!(
                            "$(env var) command only accepts one argument [{a}]"
                        )));
                    }
                    (self.env)(args[0]).ok_or_else(|| {
                        self.fail(format!("environment variable '{}' is not set", args[0]))
                    })?
                }
                "optenv" => {
                    if args.is_empty() {
                        return Err(self.fail(format!(
                            "$(optenv var) must specify an environment variable [{a}]"
                        )));
                    }
                    (self.env)(args[0]).unwrap_or_else(|| args[1..].join(" "))
                }
                "dirname" => {
                    return Err(self.fail(
                        "Cannot substitute $(dirname),no file/directory information available.",
                    ));
                }
                "arg" => {
                    if args.is_empty() {
                        return Err(
                            self.fail(format!("$(arg var) must specify a variable name [{a}]"))
                        );
                    }
                    if args.len() > 1 {
                        return Err(self.fail(format!("$(arg var) may only specify one arg [{a}]")));
                    }
                    match self.args.get(args[0]) {
                        Some(v) => v.clone(),
                        None => {
                            return Err(
                                self.fail(format!("Undefined substitution argument {}", args[0]))
                            );
                        }
                    }
                }
                "find" => {
                    if args.len() != 1 {
                        return Err(
                            self.fail(format!("$(find pkg) accepts exactly one argument [{a}]"))
                        );
                    }
                    self.find_package(args[0])?
                }
                _ => {
                    return Err(self.fail(format!(
                        "Unknown substitution command [{a}]. Valid commands are {VALID}"
                    )));
                }
            };
            resolved = resolved.replace(&format!("$({a})"), &value);
            self.charge_text(resolved.len())?;
        }
        Ok(resolved)
    }

    /// `_collect_args`: the bodies of the `$(…)` in `s`.
    fn collect_args(&self, s: &str) -> R<Vec<String>> {
        #[derive(PartialEq)]
        enum St {
            Out,
            Dollar,
            Lp,
            In,
        }
        let mut buf = String::new();
        let mut args = Vec::new();
        let mut state = St::Out;
        for c in s.chars() {
            match c {
                '$' => match state {
                    St::Out => state = St::Dollar,
                    St::Dollar => {}
                    _ => {
                        return Err(self.fail(format!(
                            "Dollar signs \"$\" cannot be inside of substitution args [{s}]"
                        )));
                    }
                },
                '(' => {
                    if state == St::Dollar {
                        state = St::Lp;
                    } else if state != St::Out {
                        return Err(self.fail(format!(
                            "Invalid left parenthesis \"(\" in substitution args [{s}]"
                        )));
                    }
                }
                ')' => {
                    if state == St::In {
                        args.push(std::mem::take(&mut buf));
                    }
                    state = St::Out;
                }
                _ if state == St::Dollar => state = St::Out,
                _ if state == St::Lp => state = St::In,
                _ => {}
            }
            if state == St::In {
                buf.push(c);
            }
        }
        Ok(args)
    }
}
