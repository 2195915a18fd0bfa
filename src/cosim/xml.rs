//! A namespace-resolved XML element tree, read with quick-xml's `NsReader`: what the SSP reader
//! walks. SSP files use prefixes freely (`ssd:`, `ssc:`, `ssv:` by custom, any other by right), so
//! elements are matched by namespace URI and local name, never by prefix; each element keeps the
//! line it starts on for messages.

use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use quick_xml::reader::NsReader;

/// The most nested elements accepted: deeper is not an SSP file (and would only cost memory).
const MAX_DEPTH: usize = 256;

/// One element: its namespace URI (None if unqualified), local name, attributes and children.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    pub namespace: Option<String>,
    pub name: String,
    /// Unqualified attributes by local name (qualified ones, `xml:lang` and the like, are left out:
    /// SSP defines none it needs).
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
    /// The line the element starts on (1-based).
    pub line: usize,
}

impl Element {
    /// The value of the unqualified attribute `name`.
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }

    /// Whether the element is `name` in namespace `namespace`.
    pub fn is(&self, namespace: &str, name: &str) -> bool {
        self.namespace.as_deref() == Some(namespace) && self.name == name
    }

    /// The children that are `name` in `namespace`.
    pub fn children_named<'a>(&'a self, namespace: &'a str, name: &'a str) -> impl Iterator<Item = &'a Element> {
        self.children.iter().filter(move |c| c.is(namespace, name))
    }

    /// The first child that is `name` in `namespace`.
    pub fn child<'a>(&'a self, namespace: &'a str, name: &'a str) -> Option<&'a Element> {
        self.children_named(namespace, name).next()
    }
}

/// Parses `text` into its root element, or says where it is not well-formed XML.
pub fn parse(text: &str) -> Result<Element, String> {
    let mut reader = NsReader::from_str(text);
    let line_at = |position: u64| {
        text.as_bytes()[..(position as usize).min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
    };
    let mut stack: Vec<Element> = Vec::new();
    let mut root = None;
    loop {
        let position = reader.buffer_position();
        // The namespace is made owned at once: the resolved one borrows the reader.
        let event = reader.read_resolved_event().map(|(ns, event)| (namespace_of(ns), event));
        let event =
            event.map_err(|e| format!("line {}: not well-formed XML: {e}", line_at(reader.buffer_position())))?;
        let line = line_at(position);
        match event {
            (ns, Event::Start(e)) => {
                let element = element(&reader, ns, &e, line)?;
                if stack.len() >= MAX_DEPTH {
                    return Err(format!("line {line}: elements nested more than {MAX_DEPTH} deep"));
                }
                stack.push(element);
            }
            (ns, Event::Empty(e)) => {
                let element = element(&reader, ns, &e, line)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None if root.is_none() => root = Some(element),
                    None => return Err(format!("line {line}: a second root element <{}>", element.name)),
                }
            }
            (_, Event::End(_)) => {
                let done = stack.pop().ok_or_else(|| format!("line {line}: an end tag without a start"))?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(done),
                    None if root.is_none() => root = Some(done),
                    None => return Err(format!("line {line}: a second root element <{}>", done.name)),
                }
            }
            (_, Event::Eof) => break,
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(format!("line {}: <{}> is never closed", open.line, open.name));
    }
    root.ok_or_else(|| "no root element".to_string())
}

/// The namespace URI of a resolved name; Err(prefix) for an undeclared prefix.
fn namespace_of(ns: ResolveResult) -> Result<Option<String>, Vec<u8>> {
    match ns {
        ResolveResult::Bound(n) => Ok(Some(String::from_utf8_lossy(n.as_ref()).into_owned())),
        ResolveResult::Unbound => Ok(None),
        ResolveResult::Unknown(prefix) => Err(prefix),
    }
}

fn element(
    reader: &NsReader<&[u8]>,
    ns: Result<Option<String>, Vec<u8>>,
    e: &BytesStart,
    line: usize,
) -> Result<Element, String> {
    let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
    let namespace = match ns {
        Ok(ns) => ns,
        Err(prefix) => {
            return Err(format!(
                "line {line}: <{}:{name}> uses the prefix `{}`, which no xmlns attribute declares",
                String::from_utf8_lossy(&prefix),
                String::from_utf8_lossy(&prefix)
            ));
        }
    };
    let mut attributes = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| format!("line {line}: <{name}>: a malformed attribute: {err}"))?;
        let key = a.key.as_ref();
        if key == b"xmlns" || key.starts_with(b"xmlns:") || a.key.prefix().is_some() {
            continue;
        }
        let value = a
            .decode_and_unescape_value(reader.decoder())
            .map_err(|err| format!("line {line}: <{name}>: attribute {}: {err}", String::from_utf8_lossy(key)))?;
        attributes.push((String::from_utf8_lossy(key).into_owned(), value.into_owned()));
    }
    Ok(Element { namespace, name, attributes, children: Vec::new(), line })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Elements are matched by namespace whatever their prefix; lines are those the tags start on.
    #[test]
    fn elements_are_resolved_by_namespace_with_their_lines() {
        let xml = "<?xml version=\"1.0\"?>\n<a:Root xmlns:a=\"urn:a\" xmlns=\"urn:d\" n=\"1 &amp; 2\">\n  <Child x=\"y\"/>\n  <a:Other>\n  </a:Other>\n</a:Root>\n";
        let root = parse(xml).unwrap();
        assert!(root.is("urn:a", "Root"));
        assert_eq!((root.attribute("n"), root.line), (Some("1 & 2"), 2));
        assert_eq!(root.child("urn:d", "Child").map(|c| (c.attribute("x"), c.line)), Some((Some("y"), 3)));
        assert_eq!(root.child("urn:a", "Other").map(|c| c.line), Some(4));
        assert!(root.child("urn:a", "Child").is_none());
    }

    #[test]
    fn malformed_xml_says_where() {
        assert!(parse("<a>\n<b></a>").unwrap_err().starts_with("line 2"));
        assert!(parse("<x:a/>").unwrap_err().contains("prefix `x`"));
        assert!(parse("<a>").unwrap_err().contains("never closed"));
    }
}
