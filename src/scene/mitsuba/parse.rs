//! Reading a Mitsuba scene file into a tree of [`Element`]s: the XML itself,
//! `<default>` parameters, `$name` substitution and `<include>`.
//!
//! Rules (those of Mitsuba 0.6 and 3):
//!
//! - the root element is `<scene version="...">`; the version's major number
//!   selects version-dependent defaults (see [`Version`]);
//! - `<default name="n" value="v"/>` defines `$n` unless it is already
//!   defined: by a command-line define (`-D n=v`, which always wins) or by
//!   an earlier `<default>` (so the including file's defaults win over those
//!   of the files it includes, which come later);
//! - every attribute value has each `$name` (an identifier: letters, digits,
//!   `_`) replaced by its value; a `$name` that has no value is an error
//!   naming the file and line;
//! - `<include filename="f"/>` is replaced by the children of `f`'s own
//!   `<scene>` root; `f` is relative to the directory of the file that
//!   includes it; a file that includes itself (directly or not) is an error
//!   naming the chain;
//! - elements nest at most [`MAX_DEPTH`] deep (an error naming the file and
//!   line of the first element past it, instead of a stack overflow).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::error::Error;

/// The deepest element nesting accepted (the root `<scene>` is depth 0;
/// real scenes nest fewer than 10 levels).
pub const MAX_DEPTH: usize = 128;

/// One attribute after `$name` substitution.
#[derive(Clone, Debug, PartialEq)]
pub struct Attr {
    /// Attribute name.
    pub name: String,
    /// Value, substituted.
    pub value: String,
}

/// One XML element after defaults, substitution and includes.
#[derive(Clone, Debug)]
pub struct Element {
    /// The tag (`shape`, `float`, ...).
    pub tag: String,
    /// Attributes in file order.
    pub attrs: Vec<Attr>,
    /// Child elements in file order (text and comments dropped).
    pub children: Vec<Element>,
    /// The file the element is written in.
    pub file: Arc<Path>,
    /// Its 1-based line.
    pub line: usize,
}

impl Element {
    /// The value of attribute `name`.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|a| a.name == name)
            .map(|a| a.value.as_str())
    }

    /// A parse error at this element's file and line.
    pub fn err(&self, msg: impl Into<String>) -> Error {
        Error::parse(&*self.file, Some(self.line), msg)
    }

    /// `file:line`, for warnings.
    pub fn at(&self) -> String {
        format!("{}:{}", self.file.display(), self.line)
    }

    /// The directory of the file the element is written in.
    pub fn dir(&self) -> &Path {
        self.file.parent().unwrap_or(Path::new(""))
    }
}

/// The scene format version of the root `<scene version="...">`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Version {
    /// Major number: 0 for Mitsuba 0.x, 2 or 3 for Mitsuba 2 and 3.
    pub major: u32,
}

impl Version {
    /// True for Mitsuba 0.x files (camelCase names, 0.6 defaults).
    pub fn is_legacy(&self) -> bool {
        self.major < 2
    }
}

/// A parsed scene file: the version of its root and the root's children.
#[derive(Clone, Debug)]
pub struct Document {
    /// The main file.
    pub path: PathBuf,
    /// Version of the main file's `<scene>`.
    pub version: Version,
    /// Top-level elements, includes spliced in.
    pub elements: Vec<Element>,
}

/// Parses `path` with command-line `defines` (`-D name=value`, which
/// override `<default>`s).
pub fn parse_document(path: &Path, defines: &[(String, String)]) -> Result<Document, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_document_str(&text, path, defines)
}

/// Parses the scene file content `text` with command-line `defines`;
/// `path` names the file in messages and `<include>`s are relative to its
/// directory.
pub fn parse_document_str(
    text: &str,
    path: &Path,
    defines: &[(String, String)],
) -> Result<Document, Error> {
    let mut p = Parser {
        params: defines.iter().cloned().collect(),
        stack: Vec::new(),
    };
    let (version, elements) = p.text(text, path, None)?;
    Ok(Document {
        path: path.to_path_buf(),
        version,
        elements,
    })
}

/// Splits a command-line define `name=value` (the argument of `-D`).
pub fn parse_define(s: &str) -> Result<(String, String), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("define '{s}' must be NAME=VALUE"))?;
    if !is_identifier(name) {
        return Err(format!(
            "define '{s}': '{name}' is not a parameter name (letters, digits, _)"
        ));
    }
    Ok((name.to_string(), value.to_string()))
}

struct Parser {
    params: HashMap<String, String>,
    /// Canonical paths of the files being read, outermost first.
    stack: Vec<PathBuf>,
}

impl Parser {
    fn file(
        &mut self,
        path: &Path,
        included_from: Option<&Element>,
    ) -> Result<(Version, Vec<Element>), Error> {
        let text = std::fs::read_to_string(path).map_err(|e| match included_from {
            Some(inc) => inc.err(format!(
                "cannot read included file '{}': {e}",
                path.display()
            )),
            None => Error::io(path, e),
        })?;
        self.text(&text, path, included_from)
    }

    /// The root's version and children of the file content `text` of `path`.
    fn text(
        &mut self,
        text: &str,
        path: &Path,
        included_from: Option<&Element>,
    ) -> Result<(Version, Vec<Element>), Error> {
        let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        if let Some(first) = self.stack.iter().position(|p| *p == canonical) {
            let chain: Vec<String> = self.stack[first..]
                .iter()
                .chain(std::iter::once(&canonical))
                .map(|p| p.display().to_string())
                .collect();
            let msg = format!("include cycle: {}", chain.join(" -> "));
            return Err(match included_from {
                Some(inc) => inc.err(msg),
                None => Error::parse(path, None, msg),
            });
        }
        let opts = roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        };
        let doc = roxmltree::Document::parse_with_options(text, opts).map_err(|e| {
            Error::parse(
                path,
                Some(e.pos().row as usize),
                format!("malformed XML: {e}"),
            )
        })?;
        let file: Arc<Path> = Arc::from(path);
        let root = doc.root_element();
        let lines = LineIndex::new(text);
        let line = |n: &roxmltree::Node<'_, '_>| lines.line(n.range().start);
        if root.tag_name().name() != "scene" {
            return Err(Error::parse(
                path,
                Some(line(&root)),
                format!(
                    "the root element is <{}>, expected <scene version=\"...\">",
                    root.tag_name().name()
                ),
            ));
        }
        let version = match root.attribute("version") {
            Some(v) => parse_version(v).ok_or_else(|| {
                Error::parse(path, Some(line(&root)), format!("bad scene version '{v}'"))
            })?,
            None => {
                return Err(Error::parse(
                    path,
                    Some(line(&root)),
                    "<scene> has no version attribute",
                ));
            }
        };
        self.stack.push(canonical);
        let mut out = Vec::new();
        let res = root
            .children()
            .filter(|c| c.is_element())
            .try_for_each(|c| self.node(&lines, &c, &file, 1, &mut out));
        self.stack.pop();
        res?;
        Ok((version, out))
    }

    fn node(
        &mut self,
        lines: &LineIndex,
        n: &roxmltree::Node<'_, '_>,
        file: &Arc<Path>,
        depth: usize,
        out: &mut Vec<Element>,
    ) -> Result<(), Error> {
        let line = lines.line(n.range().start);
        if depth > MAX_DEPTH {
            return Err(Error::parse(
                &**file,
                Some(line),
                format!("elements nested deeper than {MAX_DEPTH} levels"),
            ));
        }
        let tag = n.tag_name().name().to_string();
        let mut attrs = Vec::new();
        for a in n.attributes() {
            attrs.push(Attr {
                name: a.name().to_string(),
                value: self.substitute(a.value(), file, line)?,
            });
        }
        let mut el = Element {
            tag,
            attrs,
            children: Vec::new(),
            file: file.clone(),
            line,
        };
        match el.tag.as_str() {
            "default" => {
                check_only(&el, &["name", "value"])?;
                let (Some(name), Some(value)) = (el.attr("name"), el.attr("value")) else {
                    return Err(el.err("<default> needs both name and value"));
                };
                if !is_identifier(name) {
                    return Err(el.err(format!("<default> name '{name}' is not an identifier")));
                }
                self.params
                    .entry(name.to_string())
                    .or_insert_with(|| value.to_string());
                Ok(())
            }
            "include" => {
                check_only(&el, &["filename"])?;
                let Some(f) = el.attr("filename") else {
                    return Err(el.err("<include> needs a filename"));
                };
                let target = el.dir().join(f);
                let (_, children) = self.file(&target, Some(&el))?;
                out.extend(children);
                Ok(())
            }
            _ => {
                for c in n.children().filter(|c| c.is_element()) {
                    self.node(lines, &c, file, depth + 1, &mut el.children)?;
                }
                out.push(el);
                Ok(())
            }
        }
    }

    /// Replaces every `$name` in `v`.
    fn substitute(&self, v: &str, file: &Path, line: usize) -> Result<String, Error> {
        let mut out = String::with_capacity(v.len());
        let mut rest = v;
        while let Some(i) = rest.find('$') {
            out.push_str(&rest[..i]);
            let after = &rest[i + 1..];
            let len = after
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(after.len());
            let name = &after[..len];
            if name.is_empty() {
                out.push('$');
            } else {
                let value = self.params.get(name).ok_or_else(|| {
                    Error::parse(
                        file,
                        Some(line),
                        format!(
                            "parameter ${name} has no value: give it a <default name=\"{name}\" value=\"...\"/> or -D {name}=VALUE"
                        ),
                    )
                })?;
                out.push_str(value);
            }
            rest = &after[len..];
        }
        out.push_str(rest);
        Ok(out)
    }
}

/// The byte offset of each line's start, to turn offsets into 1-based lines
/// in `O(log lines)` (roxmltree's `text_pos_at` scans from the start of the
/// text: quadratic over a file's elements).
struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    fn new(text: &str) -> Self {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        LineIndex { starts }
    }

    /// The 1-based line of byte `offset`.
    fn line(&self, offset: usize) -> usize {
        self.starts.partition_point(|&s| s <= offset)
    }
}

/// Fails when `el` has an attribute not in `allowed`.
pub fn check_only(el: &Element, allowed: &[&str]) -> Result<(), Error> {
    match el
        .attrs
        .iter()
        .find(|a| !allowed.contains(&a.name.as_str()))
    {
        Some(a) => Err(el.err(format!(
            "<{}>: unknown attribute '{}' (expected {})",
            el.tag,
            a.name,
            allowed.join(", ")
        ))),
        None => Ok(()),
    }
}

fn is_identifier(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn parse_version(v: &str) -> Option<Version> {
    let major = v.trim().split('.').next()?.parse().ok()?;
    Some(Version { major })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defines_split_and_validate() {
        assert_eq!(parse_define("spp=16"), Ok(("spp".into(), "16".into())));
        assert_eq!(parse_define("a=b=c"), Ok(("a".into(), "b=c".into())));
        assert!(parse_define("spp").is_err());
        assert!(parse_define("s p=1").is_err());
    }

    #[test]
    fn versions() {
        assert_eq!(parse_version("0.6.0"), Some(Version { major: 0 }));
        assert_eq!(parse_version("3.0.0"), Some(Version { major: 3 }));
        assert_eq!(parse_version("x"), None);
    }
}
