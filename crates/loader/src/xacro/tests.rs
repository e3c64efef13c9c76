//! The xacro language, case by case (most ported from ROS xacro's `test/test_xacro.py`,
//! with its expected outputs), each asserting the exact expansion.

use std::collections::HashMap;
use std::path::Path;

use super::xml::{self, Element, Node};
use super::{XacroError, expand_with_env};
use crate::options::LoadOptions;

/// A compact canonical form: attributes sorted, whitespace-only text and comments
/// dropped, other text trimmed (what `assert_matches` in xacro's tests compares).
fn canon(text: &str) -> String {
    fn el(e: &Element, out: &mut String) {
        out.push('<');
        out.push_str(&e.name);
        let mut attrs = e.attrs.clone();
        attrs.sort();
        for (k, v) in attrs {
            out.push_str(&format!(" {k}=\"{v}\""));
        }
        let kids: Vec<&Node> = e
            .children
            .iter()
            .filter(|c| match c {
                Node::Text(t) => !t.trim().is_empty(),
                Node::Comment(_) => false,
                _ => true,
            })
            .collect();
        if kids.is_empty() {
            out.push_str("/>");
            return;
        }
        out.push('>');
        for c in kids {
            match c {
                Node::Element(c) => el(c, out),
                Node::Text(t) | Node::CData(t) => out.push_str(t.trim()),
                Node::Comment(_) => {}
            }
        }
        out.push_str(&format!("</{}>", e.name));
    }
    let doc = xml::parse(text, 0, 1000).unwrap_or_else(|e| panic!("{}: {text}", e.message));
    let mut out = String::new();
    el(&doc.root, &mut out);
    out
}

struct Case {
    dir: tempfile::TempDir,
    opts: LoadOptions,
    env: HashMap<String, String>,
}

impl Case {
    fn new() -> Self {
        Case {
            dir: tempfile::tempdir().unwrap(),
            opts: LoadOptions {
                ignore_ros_package_path: true,
                ..Default::default()
            },
            env: HashMap::new(),
        }
    }

    fn file(self, name: &str, text: &str) -> Self {
        let p = self.dir.path().join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
        self
    }

    fn arg(mut self, k: &str, v: &str) -> Self {
        self.opts.xacro_args.insert(k.into(), v.into());
        self
    }

    fn run(&self, src: &str) -> Result<String, XacroError> {
        let p = self.dir.path().join("robot.urdf.xacro");
        std::fs::write(&p, src).unwrap();
        expand_with_env(&p, &self.opts, |k| self.env.get(k).cloned()).map(|e| e.urdf)
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }
}

const NS: &str = "xmlns:xacro=\"http://www.ros.org/wiki/xacro\"";

/// Expands `body` inside `<a xmlns:xacro=…>` and returns the canonical form.
fn x(body: &str) -> String {
    xc(&Case::new(), body)
}

fn xc(case: &Case, body: &str) -> String {
    let src = format!("<a {NS}>{body}</a>");
    canon(&case.run(&src).unwrap_or_else(|e| panic!("{e}\n{src}")))
}

fn err(body: &str) -> String {
    let src = format!("<a {NS}>{body}</a>");
    Case::new().run(&src).expect_err(&src).to_string()
}

#[test]
fn properties_print_as_python_str() {
    assert_eq!(
        x(r#"<xacro:property name="foo" value="42"/><the_foo result="${foo}"/>"#),
        r#"<a><the_foo result="42"/></a>"#
    );
    assert_eq!(
        x(
            r#"<f v="${0.9 / 2 - 0.2}"/><g v="${1. + sin(pi)}"/><h v="${1e-5}" i="${2*3.0}" j="${10**2 > 1}"/>"#
        ),
        r#"<a><f v="0.25"/><g v="1.0000000000000002"/><h i="6.0" j="True" v="1e-05"/></a>"#
    );
    // A property `value="true"` prints as True; numbers keep their type.
    assert_eq!(
        x(
            r#"<xacro:property name="t" value="true"/><xacro:property name="f" value="1.23"/><xacro:property name="i" value="123"/><xacro:property name="s" value="1_2_3"/>float=${f+1} int=${i+1} string=${s} t=${t}"#
        ),
        "<a>float=2.23 int=124 string=1_2_3 t=True</a>"
    );
    assert_eq!(
        x(r#"<xacro:property name="xyz" value="5 -2"/><foo>${xyz}</foo>"#),
        "<a><foo>5 -2</foo></a>"
    );
}

#[test]
fn iterable_literals() {
    assert_eq!(
        x(
            r#"<xacro:property name="l" value="${[0, 1+1, 2]}"/><xacro:property name="t" value="${(0,1+1,2)}"/><xacro:property name="d" value="${dict(a=0, b=1+1, c=2)}"/><a list="${l}" tuple="${t}" dict="${d}" i="${l[-1]}" s="${'a b c'.split()[1:]}"/>"#
        ),
        r#"<a><a dict="{'a': 0, 'b': 2, 'c': 2}" i="2" list="[0, 2, 2]" s="['b', 'c']" tuple="(0, 2, 2)"/></a>"#
    );
    assert_eq!(
        x(
            r#"<xacro:property name="abc" value="${[1,2,3]}"/><xacro:property name="xyz" value="${[abc[i]*abc[i] for i in [0,1,2]]}"/>${xyz}"#
        ),
        "<a>[1, 4, 9]</a>"
    );
}

#[test]
fn expressions_of_the_python_subset() {
    assert_eq!(
        x(
            r#"<e a="${7 // 2} ${-7 // 2} ${7 % -3} ${2 ** -1} ${2 ** 10}" b="${'x' if 1 > 2 else 'y'}" c="${'ab' in 'cabd' and not False}" d="${radians(180)} ${degrees(pi)}" e="${min(3, 1, 2)} ${max([1.5, 2])} ${round(2.5)} ${round(0.125, 2)} ${python.abs(-3)}" f="${len('abc') + int('4') + float('0.5')}" g="${str(1.0) + '!'}" h="${math.atan2(1, 1) * 4 == pi}" i="${None} ${1 == 1.0} ${3 != 3}"/>"#
        ),
        r#"<a><e a="3 -4 -2 0.5 1024" b="y" c="True" d="3.141592653589793 180.0" e="1 2 2 0.12 3" f="7.5" g="1.0!" h="True" i="None True False"/></a>"#
    );
    // `abs` is not one of xacro's global names (python.abs is).
    assert!(err("${abs(-1)}").contains("name 'abs' is not defined"));
    assert!(err("${__import__('os')}").contains("invalid name"));
    assert!(err("${1 +}").contains("when evaluating expression '1 +'"));
    assert!(err("${1/0}").contains("division by zero"));
}

#[test]
fn dollar_escapes_and_lone_dollars() {
    assert_eq!(
        x(r#"<b b="$${foo}" c="$$${foo}" d="text $${foo}" e="text $$${foo}" f="$$(pwd)"/>"#),
        r#"<a><b b="${foo}" c="$${foo}" d="text ${foo}" e="text $${foo}" f="$(pwd)"/></a>"#
    );
    assert_eq!(
        x(r#"<b b="$" c="text $" d="text $ text"/>"#),
        r#"<a><b b="$" c="text $" d="text $ text"/></a>"#
    );
}

#[test]
fn lazy_properties() {
    // Used before its dependency is defined.
    assert_eq!(
        x(
            r#"<xacro:property name="a2" value="${2*a}"/><xacro:property name="a" value="42"/><a doubled="${a2}"/>"#
        ),
        r#"<a><a doubled="84"/></a>"#
    );
    let e = err(
        r#"<xacro:property name="a" value="${a2}"/><xacro:property name="a2" value="${2*a}"/><a doubled="${a2}"/>"#,
    );
    assert!(
        e.contains("circular variable definition: a2 -> a -> a2"),
        "{e}"
    );
    // An unused invalid one is fine.
    assert_eq!(
        x(r#"<xacro:property name="bad" value="${)(}"/><b/>"#),
        "<a><b/></a>"
    );
    // lazy_eval="false" reads the old value.
    assert_eq!(
        x(
            r#"<xacro:property name="s" value="AbCd"/><xacro:property name="s" value="${s.lower()}" lazy_eval="false"/>${s}"#
        ),
        "<a>abcd</a>"
    );
    assert!(
        err(r#"<xacro:property name="s" value="1"/><xacro:property name="s" value="${s*2}"/>${s}"#)
            .contains("circular")
    );
}

#[test]
fn property_scopes_parent_and_global() {
    assert_eq!(
        x(
            r#"<xacro:macro name="foo" params="factor"><xacro:property name="foo" value="${21*factor}" scope="parent"/></xacro:macro><xacro:foo factor="2"/><a foo="${foo}"/>"#
        ),
        r#"<a><a foo="42"/></a>"#
    );
    assert_eq!(
        x(
            r#"<xacro:macro name="foo" params="factor"><xacro:macro name="bar"><xacro:property name="foo" value="${21*factor}" scope="global"/></xacro:macro><xacro:bar/></xacro:macro><xacro:foo factor="2"/><a foo="${foo}"/>"#
        ),
        r#"<a><a foo="42"/></a>"#
    );
}

#[test]
fn default_and_removed_properties() {
    assert_eq!(
        x(
            r#"<xacro:property name="prop" default="false"/><xacro:unless value="${prop}"><foo/><xacro:property name="prop" value="true"/></xacro:unless><xacro:unless value="${prop}"><foo/></xacro:unless>"#
        ),
        "<a><foo/></a>"
    );
    assert_eq!(
        x(
            r#"<xacro:property name="p" default="1st"/><xacro:property name="p" remove="true"/><xacro:property name="p" default="2nd"/>${p}"#
        ),
        "<a>2nd</a>"
    );
    assert!(err(r#"<xacro:property name="1a" value="1"/>"#).contains("valid python identifiers"));
    assert!(err(r#"<xacro:property name="__a" value="1"/>"#).contains("double underscore"));
}

#[test]
fn macros_with_defaults_blocks_and_forwarding() {
    assert_eq!(
        x(
            r#"<xacro:macro name="m" params="num"><test number="${num}"/></xacro:macro><xacro:m num="100"/>"#
        ),
        r#"<a><test number="100"/></a>"#
    );
    assert_eq!(
        x(
            r#"<xacro:macro name="foo" params="a='1 -2' c=3"><bar a="${a}" c="${c}"/></xacro:macro><xacro:foo/>"#
        ),
        r#"<a><bar a="1 -2" c="3"/></a>"#
    );
    assert_eq!(
        x(
            r#"<xacro:macro name="fixed_link" params="parent_link:=base_link child_link *joint_pose"><link name="${child_link}"/><joint name="${child_link}_joint" type="fixed"><xacro:insert_block name="joint_pose"/><parent link="${parent_link}"/></joint></xacro:macro><xacro:fixed_link child_link="foo"><origin xyz="0 0 0" rpy="0 0 0"/></xacro:fixed_link>"#
        ),
        r#"<a><link name="foo"/><joint name="foo_joint" type="fixed"><origin rpy="0 0 0" xyz="0 0 0"/><parent link="base_link"/></joint></a>"#
    );
    for fwd in ["", "|", "|6"] {
        assert_eq!(
            x(&format!(
                r#"<xacro:property name="arg" value="42"/><xacro:macro name="foo" params="arg:=^{fwd}">${{arg}}</xacro:macro><xacro:foo/>"#
            )),
            "<a>42</a>"
        );
    }
    assert_eq!(
        x(r#"<xacro:macro name="foo" params="arg:=^|6">${arg}</xacro:macro><xacro:foo/>"#),
        "<a>6</a>"
    );
    // Defaults are evaluated in the caller's scope, at the call.
    assert_eq!(
        x(
            r#"<xacro:macro name="foo" params="arg:=${2*foo}"><xacro:property name="foo" value="-"/><f val="${arg}"/></xacro:macro><xacro:property name="foo" value="${3*7}"/><xacro:foo/><xacro:property name="foo" value="*"/><xacro:foo/>"#
        ),
        r#"<a><f val="42"/><f val="**"/></a>"#
    );
    // No double evaluation of parameters.
    assert_eq!(
        x(
            r#"<xacro:macro name="foo" params="a b:=${a} c:=$${a}"> a=${a} b=${b} c=${c} </xacro:macro><xacro:property name="a" value="1"/><xacro:property name="d" value="$${a}"/><d d="${d}"><xacro:foo a="2"/></d>"#
        ),
        r#"<a><d d="${a}">a=2 b=1 c=${a}</d></a>"#
    );
    // A lone ${} keeps its type: a list parameter.
    assert_eq!(
        x(
            r#"<xacro:macro name="foo" params="lst">${lst[-1]}</xacro:macro><xacro:foo lst="${[1,2,3]}"/>"#
        ),
        "<a>3</a>"
    );
    assert!(
        err(r#"<xacro:macro name="m" params="a b"><x/></xacro:macro><xacro:m a="1"/>"#)
            .contains("Undefined parameters [b]")
    );
    assert!(
        err(r#"<xacro:macro name="m" params="a"><x/></xacro:macro><xacro:m a="1" c="2"/>"#)
            .contains("Invalid parameter \"c\"")
    );
    assert!(
        err(r#"<xacro:macro name="m" params="*b"><x/></xacro:macro><xacro:m/>"#)
            .contains("Not enough blocks")
    );
    assert!(
        err(r#"<xacro:macro name="m"><x/></xacro:macro><xacro:m><y/></xacro:m>"#)
            .contains("Unused block \"y\"")
    );
    assert!(err(r#"<xacro:macro name="call"><x/></xacro:macro>"#).contains("call"));
}

#[test]
fn blocks_inserted_and_nested() {
    assert_eq!(
        x(
            r#"<xacro:macro name="inner" params="*the_block"><in_the_inner><xacro:insert_block name="the_block"/></in_the_inner></xacro:macro><xacro:macro name="outer" params="*the_block"><in_the_outer><xacro:inner><xacro:insert_block name="the_block"/></xacro:inner></in_the_outer></xacro:macro><xacro:outer><woot/></xacro:outer>"#
        ),
        "<a><in_the_outer><in_the_inner><woot/></in_the_inner></in_the_outer></a>"
    );
    for (a, b) in [("1", "2"), ("2", "1")] {
        assert_eq!(
            x(&format!(
                r#"<xacro:macro name="foo" params="*block{a} *block{b}"><xacro:insert_block name="block1"/><xacro:insert_block name="block2"/></xacro:macro><xacro:foo><block1/><block2/></xacro:foo>"#
            )),
            format!("<a><block{a}/><block{b}/></a>")
        );
    }
    // ** inserts the block's children; a block property.
    assert_eq!(
        x(
            r#"<xacro:macro name="m" params="**c"><w><xacro:insert_block name="c"/><xacro:insert_block name="c"/></w></xacro:macro><xacro:m><c><p/><q/></c></xacro:m>"#
        ),
        "<a><w><p/><q/><p/><q/></w></a>"
    );
    assert_eq!(
        x(
            r#"<xacro:macro name="bar">bar</xacro:macro><xacro:property name="val" value="2"/><xacro:property name="some_block"><some_block attr="${val}"><xacro:bar/></some_block></xacro:property><foo><xacro:insert_block name="some_block"/></foo>"#
        ),
        r#"<a><foo><some_block attr="2">bar</some_block></foo></a>"#
    );
}

#[test]
fn macros_are_dynamically_scoped_and_redefinable() {
    assert_eq!(
        x(
            r#"<xacro:property name="prop" value="outer"/><xacro:macro name="foo"><outer prop="${prop}"/><xacro:property name="prop" value="inner"/><xacro:macro name="foo"><inner prop="${prop}"/></xacro:macro><xacro:foo/></xacro:macro><xacro:foo/><xacro:foo/>"#
        ),
        r#"<a><outer prop="outer"/><inner prop="inner"/><outer prop="outer"/><inner prop="inner"/></a>"#
    );
    assert_eq!(
        x(
            r#"<xacro:property name="foo" value="1.0"/><xacro:macro name="m" params="foo"><a foo="${foo}"/></xacro:macro><xacro:m foo="1 ${foo}"/><xacro:property name="foo" value="2.0"/><xacro:macro name="m" params="foo"><b bar="${foo}"/></xacro:macro><xacro:m foo="2 ${foo}"/>"#
        ),
        r#"<a><a foo="1 1.0"/><b bar="2 2.0"/></a>"#
    );
    for (var, out) in [("foo", "<a>foo</a>"), ("bar", "<b>bar</b>")] {
        assert_eq!(
            x(&format!(
                r#"<xacro:macro name="foo"><a>foo</a></xacro:macro><xacro:macro name="bar"><b>bar</b></xacro:macro><xacro:property name="var" value="{var}"/><xacro:call macro="${{var}}"/>"#
            )),
            format!("<a>{out}</a>")
        );
    }
    let e = err(r#"<xacro:undefined><foo/></xacro:undefined>"#);
    assert!(e.contains("unknown macro name: xacro:undefined"), "{e}");
    assert!(err(r#"<xacro:call macro="foo"/>"#).contains("unknown macro"));
}

#[test]
fn conditionals() {
    assert_eq!(
        x(
            r#"<xacro:if value="false"><a/></xacro:if><xacro:if value="true"><b/></xacro:if><xacro:unless value="0"><c/></xacro:unless><xacro:if value="${3*0.0}"><d/></xacro:if><xacro:if value="${3*0.1}"><e/></xacro:if><xacro:if value="1"><xacro:if value="0"><f/></xacro:if></xacro:if><xacro:if value="${'a' == 'a'}"><g/></xacro:if>"#
        ),
        "<a><b/><c/><e/><g/></a>"
    );
    assert!(
        err(r#"<xacro:if value="nonsense"><a/></xacro:if>"#).contains("not a boolean expression")
    );
    assert!(err(r#"<xacro:if value="1.0"><a/></xacro:if>"#).contains("not a boolean"));
    // `xacro:if` opens no scope.
    assert_eq!(
        x(r#"<xacro:if value="1"><xacro:property name="p" value="in"/></xacro:if>${p}"#),
        "<a>in</a>"
    );
    assert_eq!(
        x(r#"<xacro:if value="1"><!-- comment --> text <b>bar</b></xacro:if>"#),
        "<a>text<b>bar</b></a>"
    );
}

#[test]
fn elements_and_attributes() {
    assert_eq!(
        x(
            r#"<xacro:macro name="foo" params="name"><xacro:element xacro:name="${name}"/></xacro:macro><xacro:foo name="A"/><xacro:foo name="B"/>"#
        ),
        "<a><A/><B/></a>"
    );
    assert_eq!(
        x(
            r#"<xacro:macro name="foo" params="name value"><tag><xacro:attribute name="${name}" value="${value}"/></tag></xacro:macro><xacro:foo name="A" value="foo"/><xacro:foo name="B" value="bar"/>"#
        ),
        r#"<a><tag A="foo"/><tag B="bar"/></a>"#
    );
}

#[test]
fn args_and_substitutions() {
    let case = Case::new().arg("sub_arg", "my_arg").arg("var", "xacro");
    assert_eq!(
        xc(&case, r#"<f v="$(arg sub_arg)"/>"#),
        r#"<a><f v="my_arg"/></a>"#
    );
    assert_eq!(xc(&case, "${2*'$(arg var)'}"), "<a>xacroxacro</a>");
    assert_eq!(xc(&case, "$(arg ${'v'+'ar'})"), "<a>xacro</a>");
    assert_eq!(
        x(
            r#"<xacro:arg name="foo" default="0.5"/><xacro:arg name="bar" default="$(arg foo)"/><xacro:property name="prop" value="$(arg bar)"/><a prop="${prop-0.3}"/>"#
        ),
        r#"<a><a prop="0.2"/></a>"#
    );
    assert_eq!(
        x(r#"<xacro:arg name="foo" default="bar"/>${xacro.arg('foo')}"#),
        "<a>bar</a>"
    );
    // The command line wins over the first declaration, which wins over later ones.
    let case = Case::new().arg("foo", "cli");
    assert_eq!(
        xc(&case, r#"<xacro:arg name="foo" default="x"/>$(arg foo)"#),
        "<a>cli</a>"
    );
    assert_eq!(
        x(
            r#"<xacro:arg name="foo" default="first"/><xacro:arg name="foo" default="second"/>$(arg foo)"#
        ),
        "<a>first</a>"
    );
    assert!(err(r#"<a arg="$(arg foo)"/>"#).contains("Undefined substitution argument foo"));
    // $(eval) over typed args.
    let case = Case::new().arg("n", "2").arg("f", "0.5").arg("b", "true");
    assert_eq!(
        xc(
            &case,
            r#"<e v="$(eval n * 3 + f)" w="$(eval 'yes' if b else 'no')" z="$(eval n == 2)"/>"#
        ),
        r#"<a><e v="6.5" w="yes" z="True"/></a>"#
    );
    // env / optenv.
    let mut case = Case::new();
    case.env.insert("SITE".into(), "lab".into());
    assert_eq!(
        xc(
            &case,
            r#"<e a="$(env SITE)" b="$(optenv SITE x)" c="$(optenv NOPE default words)"/>"#
        ),
        r#"<a><e a="lab" b="lab" c="default words"/></a>"#
    );
    let e = case.run(&format!("<a {NS}>$(env NOPE)</a>")).unwrap_err();
    assert!(
        e.message.contains("environment variable 'NOPE' is not set"),
        "{e}"
    );
    assert!(err("$(dirname)").contains("dirname"));
    assert!(err("$(bogus x)").contains("Unknown substitution command"));
}

#[test]
fn find_resolves_packages_absolute_without_trailing_slash() {
    let case = Case::new()
        .file("pkg/package.xml", "<package><name>my_pkg</name></package>")
        .file("pkg/urdf/part.xacro", &format!(r#"<r {NS}><part/></r>"#));
    let mut case = case;
    case.opts
        .package_paths
        .insert("other".into(), case.path().join("pkg"));
    let out = case
        .run(&format!(r#"<a {NS}><p d="$(find other)"/><xacro:include filename="$(find other)/urdf/part.xacro"/></a>"#))
        .unwrap();
    let dir = std::path::absolute(case.path().join("pkg")).unwrap();
    assert_eq!(
        canon(&out),
        format!(r#"<a><p d="{}"/><part/></a>"#, dir.display())
    );
    let e = case
        .run(&format!("<a {NS}>$(find nowhere)</a>"))
        .unwrap_err();
    assert!(e.message.contains("--package nowhere=DIR"), "{e}");
}

#[test]
fn includes_relative_namespaced_and_in_macros() {
    let case = Case::new()
        .file("include1.xacro", &format!(r#"<a {NS}><xacro:property name="var" value="1"/><xacro:macro name="foo"><inc1/></xacro:macro></a>"#))
        .file("include2.xacro", &format!(r#"<a {NS}><xacro:property name="var" value="2"/><xacro:property name="inner" value="int"/><xacro:property name="arg" value="default"/><xacro:macro name="foo"><inc2/></xacro:macro><xacro:macro name="bar" params="arg"><a arg="${{arg}}" var="${{var}}" ext="${{ext}}"/></xacro:macro></a>"#))
        .file("namespace.xml", r#"<a xmlns:xacro="http://www.ros.org/xacro" xmlns:b="http://www.ros.org/b"/>"#)
        .file("sub/inner.xacro", &format!(r#"<a {NS}><xacro:macro name="m"><xacro:include filename="part.xacro"/></xacro:macro></a>"#))
        .file("part.xacro", &format!(r#"<a {NS}><caller_relative/></a>"#))
        .file("sub/part.xacro", &format!(r#"<a {NS}><definer_relative/></a>"#));
    assert_eq!(
        xc(
            &case,
            r#"<xacro:property name="var" value="main"/><xacro:include filename="include1.xacro" ns="A"/><xacro:include filename="include2.xacro" ns="B"/><xacro:A.foo/><xacro:B.foo/><main var="${var}" A="${2*A.var}" B="${B.var+1}"/>"#
        ),
        r#"<a><inc1/><inc2/><main A="2" B="3" var="main"/></a>"#
    );
    // Arguments of a namespaced macro see the namespace's properties.
    assert_eq!(
        xc(
            &case,
            r#"<xacro:include filename="./include2.xacro" ns="B"/><xacro:property name="ext" value="main"/><xacro:property name="var" value="main"/><xacro:B.bar arg="${ext}"/><xacro:B.bar arg="${var}"/><xacro:B.bar arg="${inner}"/>"#
        ),
        r#"<a><a arg="main" ext="main" var="2"/><a arg="2" ext="main" var="2"/><a arg="int" ext="main" var="2"/></a>"#
    );
    // Namespace declarations of included roots move up.
    let out = case
        .run(&format!(r#"<a {NS} xmlns:a="http://www.ros.org/a"><xacro:macro name="test"><xacro:include filename="namespace.xml"/></xacro:macro><xacro:test/></a>"#))
        .unwrap();
    assert_eq!(
        canon(&out),
        r#"<a xmlns:a="http://www.ros.org/a" xmlns:b="http://www.ros.org/b"/>"#
    );
    // A relative include inside a macro resolves against the calling file.
    assert_eq!(
        xc(
            &case,
            r#"<xacro:include filename="sub/inner.xacro"/><xacro:m/>"#
        ),
        "<a><caller_relative/></a>"
    );
    // Wildcards and optional includes.
    assert_eq!(
        xc(
            &case,
            r#"<xacro:include filename="include*.xacro"/><xacro:foo/>"#
        ),
        "<a><inc2/></a>"
    );
    assert_eq!(
        xc(
            &case,
            r#"<xacro:include filename="missing.xacro" optional="true"/>"#
        ),
        "<a/>"
    );
    let e = case
        .run(&format!(
            r#"<a {NS}>
<xacro:include filename="missing.xacro"/></a>"#
        ))
        .unwrap_err();
    assert_eq!(e.line, 2);
    assert!(e.message.contains("No such file or directory"), "{e}");
}

#[test]
fn yaml_with_units_dotted_access_and_lists() {
    let case = Case::new().file(
        "c.yaml",
        "a: !degrees 2*90\nb: !radians 0.5*pi\nc: 42\nd: {x: 1.5, y: [1, 2, three]}\ne: yes\nf: 1e3\ng: !inches 10\nh: !millimeters 5\n",
    );
    assert_eq!(
        xc(
            &case,
            r#"<xacro:property name="v" value="${xacro.load_yaml('c.yaml')}"/><values a="${v.a}" b="${v['b']}" c="${v.c}" d="${v.d.x}" y="${v.d.y[2]}" e="${v.e}" f="${v.f}" g="${v.g}" h="${v.h}" k="${'c' in v}"/>"#
        ),
        format!(
            r#"<a><values a="{}" b="{}" c="42" d="1.5" e="True" f="1e3" g="0.254" h="0.005" k="True" y="three"/></a>"#,
            super::value::float_repr(std::f64::consts::PI),
            super::value::float_repr(0.5 * std::f64::consts::PI)
        )
    );
    let e = xc_err(
        &case,
        r#"<xacro:property name="v" value="${xacro.load_yaml('c.yaml')}"/>${v.nokey}"#,
    );
    assert!(e.contains("no key 'nokey'"), "{e}");
}

fn xc_err(case: &Case, body: &str) -> String {
    case.run(&format!("<a {NS}>{body}</a>"))
        .unwrap_err()
        .to_string()
}

#[test]
fn yaml_hostile_input_is_refused_or_bounded() {
    let deep = "[".repeat(100_000);
    let case = Case::new()
        .file("deep.yaml", &deep)
        .file("bad.yaml", "a: [1, 2\nb: {")
        .file("tag.yaml", "a: !python/object:os.system echo")
        .file(
            "laughs.yaml",
            "a: &a [x, x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\nc: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\ne: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\nf: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]\ng: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f, *f]\nh: &h [*g, *g, *g, *g, *g, *g, *g, *g, *g, *g]\n",
        );
    for f in ["deep", "bad", "tag"] {
        let e = xc_err(&case, &format!("${{xacro.load_yaml('{f}.yaml')}}"));
        assert!(!e.contains('\n'), "{e}");
    }
    // Loading the alias bomb is cheap (shared values); printing it is refused.
    assert_eq!(
        xc(&case, "${len(xacro.load_yaml('laughs.yaml')['h'])}"),
        "<a>10</a>"
    );
    let e = xc_err(&case, "${xacro.load_yaml('laughs.yaml')['h']}");
    assert!(e.contains("limit"), "{e}");
}

#[test]
fn eval_comments() {
    let out = Case::new()
        .run(&format!(r#"<a {NS}><xacro:property name="p" value="1"/><!-- xacro:eval-comments --><!-- p=${{p}} --><b/><!-- p=${{p}} --></a>"#))
        .unwrap();
    assert!(
        out.contains("<!-- p=1 -->") && out.contains("<!-- p=${p} -->"),
        "{out}"
    );
}

#[test]
fn output_is_what_xacro_prints() {
    let out = Case::new()
        .run(&format!("<robot {NS} name=\"r\">\n  <!-- kept -->\n\n  <!-- dropped with the property -->\n  <xacro:property name=\"l\" value=\"0.5\"/>\n  <link name=\"a\"><visual><geometry><box size=\"${{l}} 1 1\"/></geometry></visual></link>\n  <t>text</t>\n</robot>\n"))
        .unwrap();
    let body = out.split_once("-->\n").map(|(_, b)| b).unwrap();
    assert!(
        out.starts_with("<?xml version=\"1.0\" ?>\n<!-- ====="),
        "{out}"
    );
    assert!(
        out.ends_with("<robot name=\"r\">\n  <!-- kept -->\n  <link name=\"a\">\n    <visual>\n      <geometry>\n        <box size=\"0.5 1 1\"/>\n      </geometry>\n    </visual>\n  </link>\n  <t>text</t>\n</robot>\n"),
        "{body}"
    );
}

#[test]
fn hostile_documents_fail_quickly_in_one_line() {
    // A macro calling itself forever.
    let e = err(r#"<xacro:macro name="m"><xacro:m/></xacro:macro><xacro:m/>"#);
    assert!(
        e.contains("nested more than 1000 levels") && !e.contains('\n'),
        "{e}"
    );
    // ROS xacro allows about 247 levels: so do we (and more).
    let mut body = String::from(
        r#"<xacro:macro name="down" params="n"><xacro:if value="${n > 0}"><l n="${n}"/><xacro:down n="${n-1}"/></xacro:if></xacro:macro><xacro:down n="300"/>"#,
    );
    let out = x(&body);
    assert_eq!(out.matches("<l ").count(), 300);
    // A billion laughs of macros.
    body = String::from(
        r#"<xacro:macro name="l0"><x/><x/><x/><x/><x/><x/><x/><x/><x/><x/></xacro:macro>"#,
    );
    for i in 1..10 {
        let p = i - 1;
        body.push_str(&format!(
            r#"<xacro:macro name="l{i}"><xacro:l{p}/><xacro:l{p}/><xacro:l{p}/><xacro:l{p}/><xacro:l{p}/><xacro:l{p}/><xacro:l{p}/><xacro:l{p}/><xacro:l{p}/><xacro:l{p}/></xacro:macro>"#
        ));
    }
    body.push_str("<xacro:l9/>");
    let e = err(&body);
    assert!(e.contains("elements"), "{e}");
    // Strings doubling.
    let mut body = String::from(r#"<xacro:property name="s0" value="xxxxxxxxxxxxxxxx"/>"#);
    for i in 1..40 {
        body.push_str(&format!(
            r#"<xacro:property name="s{i}" value="${{s{p}+s{p}}}"/>"#,
            p = i - 1
        ));
    }
    body.push_str("${s39}");
    assert!(err(&body).contains("limit"));
    assert!(err("${'x' * 10**12}").contains("limit"));
    // A deep expression.
    let e = err(&format!("${{{}1{}}}", "(".repeat(500), ")".repeat(500)));
    assert!(e.contains("nested"), "{e}");
}

#[test]
fn include_cycles_and_files_outside_the_root_are_refused() {
    let case = Case::new()
        .file(
            "cycle.xacro",
            &format!(r#"<a {NS}><xacro:include filename="cycle.xacro"/></a>"#),
        )
        .file("root/package.xml", "<package><name>p</name></package>");
    let e = xc_err(&case, r#"<xacro:include filename="cycle.xacro"/>"#);
    assert!(e.contains("include cycle") && !e.contains('\n'), "{e}");
    // The trust root of a file inside a package is the package: ../ leaves it.
    let outside = case.path().join("outside.xacro");
    std::fs::write(&outside, format!("<a {NS}><secret/></a>")).unwrap();
    let top = case.path().join("root/robot.urdf.xacro");
    std::fs::write(
        &top,
        format!(r#"<a {NS}><xacro:include filename="../outside.xacro"/></a>"#),
    )
    .unwrap();
    let e = expand_with_env(&top, &case.opts, |_| None).unwrap_err();
    assert!(e.message.contains("outside the root folder"), "{e}");
    let lifted = LoadOptions {
        allow_outside_root: true,
        ..case.opts.clone()
    };
    assert!(
        expand_with_env(&top, &lifted, |_| None)
            .unwrap()
            .urdf
            .contains("<secret/>")
    );
    // Absolute paths too (unless in a package folder the user named).
    std::fs::write(
        &top,
        format!(
            r#"<a {NS}><xacro:include filename="{}"/></a>"#,
            outside.display()
        ),
    )
    .unwrap();
    assert!(expand_with_env(&top, &case.opts, |_| None).is_err());
    let mut named = case.opts.clone();
    named
        .package_paths
        .insert("o".into(), case.path().to_owned());
    assert!(expand_with_env(&top, &named, |_| None).is_ok());
}

#[test]
fn errors_name_file_line_and_macro() {
    let src = format!(
        "<a {NS}>\n<xacro:macro name=\"wheel\" params=\"r\">\n  <w r=\"${{r * k}}\"/>\n</xacro:macro>\n<xacro:wheel r=\"1\"/>\n</a>"
    );
    let e = Case::new().run(&src).unwrap_err();
    assert_eq!(e.line, 3, "{e}");
    assert!(e.file.ends_with("robot.urdf.xacro"));
    assert!(
        e.message.contains("name 'k' is not defined")
            && e.message.contains("r * k")
            && e.message.contains("in macro \"wheel\""),
        "{e}"
    );
    let e = Case::new()
        .run(&format!("<a {NS}>\n\n<b>\n</a>"))
        .unwrap_err();
    assert!(e.message.contains("XML"), "{e}");
}

/// Two documents mixing most constructs, against what ROS xacro 2.2.0 (PyPI) printed
/// for them (comments dropped).
#[test]
fn matches_ros_xacro_on_mixed_documents() {
    let case = Case::new();
    let got = case.run(r##"<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="t">
  <xacro:property name="a" value="${[1, 2.5, 'x']}"/>
  <xacro:property name="d" value="${dict(k=1.0, j=[True, None])}"/>
  <link name="l1"><v a="${a}" d="${d}" s="${'%s_%d' % ('p', 3)}" r="${round(2.675, 2)} ${round(-0.5)} ${int(-2.7)} ${7.0 // 2} ${-7 % 3} ${2**0.5}"/></link>
  <xacro:macro name="m" params="n:=3 *b **c">
    <xacro:if value="${n}"><g n="${n}"><xacro:insert_block name="b"/><xacro:insert_block name="c"/></g></xacro:if>
  </xacro:macro>
  <xacro:m n="0"><b1/><c1><i/><j/></c1></xacro:m>
  <xacro:m><b2/><c2><k/></c2></xacro:m>
  <e v="${1e16} ${1e-4} ${0.1*3} ${1/3} ${10/2} ${float('inf')} ${-1e300*1e300} ${abs(-0.0) if False else -0.0}"/>
  <xacro:element xacro:name="${'dyn' + str(1)}" q="${a[1]*2}"><xacro:attribute name="z" value="${len(a)}"/></xacro:element>
  <s t="${'a b  c'.split(' ')} ${' x '.strip()} ${'abc'[::-1]} ${'abc'[1:]} ${[x*2 for x in range(3)]} ${sorted([3,1,2])} ${max(1, 2.0)} ${min('b', 'a')}"/>
  <c v="${1 &lt; 2 &lt; 3} ${1 == 1.0} ${'a' not in 'xyz'} ${not 0} ${None is None} ${(1,) + (2,)} ${[1] * 3}"/>
  <m v="${math.floor(2.5)} ${math.ceil(2.1)} ${math.sqrt(2)} ${math.fabs(-3)} ${math.pow(2, 3)} ${math.hypot(3, 4)} ${atan2(1, 2)} ${math.log(8, 2)} ${math.exp(1)}"/>
</robot>
"##).unwrap();
    assert_eq!(
        canon(&got),
        canon(
            r##"<robot name="t">
  <link name="l1">
    <v a="[1, 2.5, 'x']" d="{'k': 1.0, 'j': [True, None]}" r="2.67 0 -2 3.0 2 1.4142135623730951" s="p_3"/>
  </link>
  <g n="3">
    <b2/>
    <k/>
  </g>
  <e v="1e+16 0.0001 0.30000000000000004 0.3333333333333333 5.0 inf -inf -0.0"/>
  <dyn1 q="5.0" z="3"/>
  <s t="['a', 'b', '', 'c'] x cba bc [0, 2, 4] [1, 2, 3] 2.0 a"/>
  <c v="True True True True True (1, 2) [1, 1, 1]"/>
  <m v="2 3 1.4142135623730951 3.0 8.0 5.0 0.4636476090008061 3.0 2.718281828459045"/>
</robot>"##
        )
    );
    let case = Case::new()
        .file(
            "inc.xacro",
            r##"<r xmlns:xacro="http://www.ros.org/wiki/xacro" xmlns:g="http://g">
  <xacro:property name="p" value="${q * 2}"/>
  <xacro:macro name="mm" params="x"><inc x="${x}" p="${p}" q="${q}"/></xacro:macro>
</r>
"##,
        )
        .file(
            "y.yaml",
            r##"j1: {lower: !degrees -90, upper: 1.5e+0, name: "j1", en: yes, n: ~, o: 010}
list: [1, 2.0, three, 4e3]
"##,
        );
    let got = case.run(r##"<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="t2">
  <xacro:arg name="n" default="2"/>
  <xacro:arg name="f" default="0.5"/>
  <xacro:property name="q" value="3"/>
  <xacro:include filename="inc.xacro" ns="ns1"/>
  <xacro:ns1.mm x="${q}"/>
  <a v="${ns1.p}" e="$(eval n * f + 1)" o="$(optenv NOPE_23 a b)" w="${xacro.warning('hi')}x"/>
  <xacro:property name="blk"><b1 v="${q}"/><b2/></xacro:property>
  <h><xacro:insert_block name="blk"/></h>
  <xacro:property name="y" value="${xacro.load_yaml('y.yaml')}"/>
  <yy l="${y.j1.lower}" u="${y['j1']['upper']}" on="${y.j1.en}" n="${y.j1.n}" o="${y.j1.o}" list="${y.list}" k="${'j1' in y}"/>
  <!-- xacro:eval-comments -->
  <!-- q is ${q} -->
  <xacro:macro name="rec" params="d"><xacro:if value="${d > 0}"><lvl d="${d}"/><xacro:rec d="${d-1}"/></xacro:if></xacro:macro>
  <xacro:rec d="3"/>
  <xacro:property name="mname" value="rec"/>
  <xacro:call macro="${mname}" d="1"/>
  <xacro:macro name="sc"><xacro:property name="out" value="${q+1}" scope="parent"/><xacro:property name="gl" value="g" scope="global"/></xacro:macro>
  <xacro:sc/>
  <s out="${out}" gl="${gl}" t="${True}" l="$${x}" m="$$(y)"/>
  <xacro:property name="lz" value="${never_defined}"/>
  <xacro:property name="cnt" value="1"/>
  <xacro:property name="cnt" value="${cnt + 1}" lazy_eval="false"/>
  <c v="${cnt}" pyabs="${python.abs(-2)}" rng="${list(python.range(2))}"/>
</robot>
"##).unwrap();
    assert_eq!(
        canon(&got),
        canon(
            r##"<robot name="t2" xmlns:g="http://g">
  <inc p="6" q="3" x="3"/>
  <a e="2.0" o="a b" v="6" w="x"/>
  <h>
    <b1 v="3"/>
    <b2/>
  </h>
  <yy k="True" l="-1.5707963267948966" list="[1, 2.0, 'three', '4e3']" n="None" o="8" on="True" u="1.5"/>
  <lvl d="3"/>
  <lvl d="2"/>
  <lvl d="1"/>
  <lvl d="1"/>
  <s gl="g" l="${x}" m="$(y)" out="4" t="True"/>
  <c pyabs="2" rng="[0, 1]" v="2"/>
</robot>"##
        )
    );
}
