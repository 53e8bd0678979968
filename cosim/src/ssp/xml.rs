//! The XML side of the SSP front end: a namespace-resolved element tree (quick-xml's
//! `NsReader`), the structural schema of the SSD and SSV elements cosim knows (SSP 1.0's
//! `SystemStructureDescription.xsd`, `SystemStructureCommon.xsd`,
//! `SystemStructureParameterValues.xsd`: which children in which order, which attributes
//! are required and allowed) and its check. The real XSDs are applied by the Python tests
//! (lxml); this check catches what a reader must not read past: unknown or misplaced
//! elements of the SSP namespaces, missing required elements and attributes.

use std::fmt::Write as _;

use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use quick_xml::reader::NsReader;

use quick_xml::XmlVersion;

use crate::system::Location;

/// `http://ssp-standard.org/SSP1/SystemStructureDescription` (prefix `ssd`).
pub const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// `http://ssp-standard.org/SSP1/SystemStructureCommon` (prefix `ssc`).
pub const SSC_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// `http://ssp-standard.org/SSP1/SystemStructureParameterValues` (prefix `ssv`).
pub const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// The namespace of an element.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Ns {
    Ssd,
    Ssc,
    Ssv,
    /// Another namespace (its URI), e.g. an annotation's.
    Other(String),
    /// No namespace.
    None,
}

impl Ns {
    fn of(uri: &str) -> Ns {
        match uri {
            SSD_NS => Ns::Ssd,
            SSC_NS => Ns::Ssc,
            SSV_NS => Ns::Ssv,
            other => Ns::Other(other.to_owned()),
        }
    }

    /// The conventional prefix, for messages (`ssd:Component`).
    fn prefix(&self) -> &str {
        match self {
            Ns::Ssd => "ssd:",
            Ns::Ssc => "ssc:",
            Ns::Ssv => "ssv:",
            Ns::Other(_) | Ns::None => "",
        }
    }
}

/// One element: namespace, local name, the name as written, its unqualified attributes (in
/// order; namespace declarations and prefixed attributes left out), children, location.
#[derive(Clone, Debug)]
pub struct Node {
    pub ns: Ns,
    pub local: String,
    pub qname: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Node>,
    pub at: Location,
}

impl Node {
    /// Is this `ns:local`?
    pub fn is(&self, ns: &Ns, local: &str) -> bool {
        &self.ns == ns && self.local == local
    }

    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// The children `ns:local`.
    pub fn all<'a>(&'a self, ns: &'a Ns, local: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.is(ns, local))
    }

    /// The first child `ns:local`.
    pub fn child(&self, ns: &Ns, local: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.is(ns, local))
    }

    /// The element for messages: `<ssd:Component name="plant">`, with the attributes that
    /// identify it.
    pub fn tag(&self) -> String {
        const KEYS: [&str; 7] = [
            "name",
            "startElement",
            "startConnector",
            "endElement",
            "endConnector",
            "type",
            "source",
        ];
        let mut s = format!("<{}{}", self.ns.prefix(), self.local);
        for key in KEYS {
            if let Some(v) = self.attr(key) {
                let _ = write!(s, " {key}=\"{v}\"");
            }
        }
        s.push('>');
        s
    }
}

/// 1-based line and column (in characters) of byte `offset` of `text`.
pub fn location(text: &str, offset: usize) -> Location {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Location { line, column }
}

/// A parse or schema error at a location.
#[derive(Debug)]
pub struct XmlError {
    pub at: Location,
    pub message: String,
}

fn error(at: Location, message: impl Into<String>) -> XmlError {
    XmlError {
        at,
        message: message.into(),
    }
}

fn node_from(
    resolved: &Resolved,
    start: &BytesStart<'_>,
    at: Location,
    version: XmlVersion,
) -> Result<Node, XmlError> {
    let ns = match resolved {
        Resolved::Bound(uri) => Ns::of(uri),
        Resolved::Unbound => Ns::None,
        Resolved::Unknown(prefix) => {
            return Err(error(
                at,
                format!("the namespace prefix {prefix:?} is not declared"),
            ));
        }
    };
    let qname = start.name().as_ref().to_owned();
    let local = start.local_name().as_ref().to_owned();
    let mut attrs = Vec::new();
    for attr in start.attributes() {
        let attr = attr.map_err(|e| error(at, format!("<{qname}>: {e}")))?;
        let key = attr.key.as_ref().to_owned();
        if key == "xmlns" || key.contains(':') {
            continue;
        }
        let value = attr
            .normalized_value(version)
            .map_err(|e| error(at, format!("<{qname}> {key}: {e}")))?;
        attrs.push((key, value.into_owned()));
    }
    Ok(Node {
        ns,
        local,
        qname,
        attrs,
        children: Vec::new(),
        at,
    })
}

/// Parses a whole document into its root element (well-formed XML 1.0, namespaces
/// resolved).
pub fn parse(text: &str) -> Result<Node, XmlError> {
    let mut reader = NsReader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut version = XmlVersion::Implicit1_0;
    let mut stack: Vec<Node> = Vec::new();
    let mut root: Option<Node> = None;
    loop {
        let offset = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let at = location(text, offset);
        let (resolved, event) = match reader.read_resolved_event() {
            Ok((r, e)) => (Resolved::from(r), e),
            Err(e) => {
                let offset = usize::try_from(reader.error_position()).unwrap_or(usize::MAX);
                return Err(error(
                    location(text, offset),
                    format!("not well-formed XML: {e}"),
                ));
            }
        };
        let node = match event {
            Event::Decl(d) => {
                version = d.xml_version().map_err(|e| error(at, format!("{e}")))?;
                continue;
            }
            Event::Start(s) => {
                let n = node_from(&resolved, &s, at, version)?;
                if stack.is_empty() && root.is_some() {
                    return Err(error(at, "more than one root element"));
                }
                stack.push(n);
                continue;
            }
            Event::Empty(s) => node_from(&resolved, &s, at, version)?,
            Event::End(_) => match stack.pop() {
                Some(n) => n,
                None => return Err(error(at, "closing tag without opening tag")),
            },
            Event::Text(t) => {
                // SSD and SSV elements hold only elements; an annotation may hold anything.
                let in_annotation = stack.iter().any(|n| n.is(&Ns::Ssc, "Annotation"));
                if !in_annotation && !t.xml_content(version).trim().is_empty() {
                    return Err(match stack.last() {
                        Some(n) => error(
                            at,
                            format!("<{}> holds text; SSP elements hold only elements", n.qname),
                        ),
                        None => error(at, "text outside the root element"),
                    });
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match stack.last_mut() {
            Some(parent) => parent.children.push(node),
            None if root.is_none() => root = Some(node),
            None => return Err(error(at, "more than one root element")),
        }
    }
    if let Some(open) = stack.last() {
        return Err(error(open.at, format!("<{}> is not closed", open.qname)));
    }
    root.ok_or_else(|| error(Location { line: 1, column: 1 }, "no root element"))
}

/// A resolved namespace, owned (the resolver's borrow ends with the event).
enum Resolved {
    Bound(String),
    Unbound,
    Unknown(String),
}

impl From<ResolveResult<'_>> for Resolved {
    fn from(r: ResolveResult<'_>) -> Resolved {
        match r {
            ResolveResult::Bound(ns) => Resolved::Bound(ns.as_ref().to_owned()),
            ResolveResult::Unbound => Resolved::Unbound,
            ResolveResult::Unknown(p) => Resolved::Unknown(p),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The schema
// ---------------------------------------------------------------------------------------------

/// How often a slot of a sequence occurs.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Occurs {
    /// Exactly once.
    One,
    /// At most once.
    Optional,
    /// At least once.
    OneOrMore,
    /// Any number.
    Many,
}

/// The content of an element.
#[derive(Clone, Copy)]
enum Content {
    /// No children.
    Empty,
    /// A sequence of slots, each one of a choice of elements.
    Seq(&'static [(&'static [(Ns0, &'static str)], Occurs)]),
    /// Anything (`xs:any`): not checked here.
    Any,
}

/// A namespace in the static tables.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ns0 {
    Ssd,
    Ssc,
    Ssv,
}

impl Ns0 {
    fn ns(self) -> Ns {
        match self {
            Ns0::Ssd => Ns::Ssd,
            Ns0::Ssc => Ns::Ssc,
            Ns0::Ssv => Ns::Ssv,
        }
    }
}

struct Rule {
    ns: Ns0,
    name: &'static str,
    required: &'static [&'static str],
    optional: &'static [&'static str],
    content: Content,
}

use Content::{Any, Empty, Seq};
use Ns0::{Ssc as C, Ssd as D, Ssv as V};
use Occurs::{Many, One, OneOrMore, Optional};

const BASE: &[&str] = &["id", "description"];
const TOP: &[&str] = &[
    "id",
    "description",
    "author",
    "fileversion",
    "copyright",
    "license",
    "generationTool",
    "generationDateAndTime",
];
const TYPES: &[(Ns0, &str)] = &[
    (C, "Real"),
    (C, "Integer"),
    (C, "Boolean"),
    (C, "String"),
    (C, "Enumeration"),
    (C, "Binary"),
];
const TRANSFORMATIONS: &[(Ns0, &str)] = &[
    (C, "LinearTransformation"),
    (C, "BooleanMappingTransformation"),
    (C, "IntegerMappingTransformation"),
    (C, "EnumerationMappingTransformation"),
];
const VALUES: &[(Ns0, &str)] = &[
    (V, "Real"),
    (V, "Integer"),
    (V, "Boolean"),
    (V, "String"),
    (V, "Enumeration"),
    (V, "Binary"),
];
const BOX: &[&str] = &["x1", "y1", "x2", "y2"];

/// The elements of SSD 1.0, SSC 1.0 and SSV 1.0 and their content models. `ssc:Enumeration`
/// serves both as a connector type (attribute `name`, empty) and as an enumeration
/// definition (`ssc:Item`s): its rule admits both.
const RULES: &[Rule] = &[
    Rule {
        ns: D,
        name: "SystemStructureDescription",
        required: &["version", "name"],
        optional: TOP,
        content: Seq(&[
            (&[(D, "System")], One),
            (&[(D, "Enumerations")], Optional),
            (&[(D, "Units")], Optional),
            (&[(D, "DefaultExperiment")], Optional),
            (&[(D, "Annotations")], Optional),
        ]),
    },
    Rule {
        ns: D,
        name: "System",
        required: &["name"],
        optional: BASE,
        content: Seq(&[
            (&[(D, "Connectors")], Optional),
            (&[(D, "ElementGeometry")], Optional),
            (&[(D, "ParameterBindings")], Optional),
            (&[(D, "Elements")], Optional),
            (&[(D, "Connections")], Optional),
            (&[(D, "SignalDictionaries")], Optional),
            (&[(D, "SystemGeometry")], Optional),
            (&[(D, "GraphicalElements")], Optional),
            (&[(D, "Annotations")], Optional),
        ]),
    },
    Rule {
        ns: D,
        name: "Elements",
        required: &[],
        optional: &[],
        content: Seq(&[(
            &[
                (D, "Component"),
                (D, "SignalDictionaryReference"),
                (D, "System"),
            ],
            OneOrMore,
        )]),
    },
    Rule {
        ns: D,
        name: "Component",
        required: &["name", "source"],
        optional: &["id", "description", "type", "implementation"],
        content: Seq(&[
            (&[(D, "Connectors")], Optional),
            (&[(D, "ElementGeometry")], Optional),
            (&[(D, "ParameterBindings")], Optional),
            (&[(D, "Annotations")], Optional),
        ]),
    },
    Rule {
        ns: D,
        name: "SignalDictionaryReference",
        required: &["name", "dictionary"],
        optional: BASE,
        content: Seq(&[
            (&[(D, "Connectors")], Optional),
            (&[(D, "ElementGeometry")], Optional),
            (&[(D, "ParameterBindings")], Optional),
            (&[(D, "Annotations")], Optional),
        ]),
    },
    Rule {
        ns: D,
        name: "Connectors",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(D, "Connector")], OneOrMore)]),
    },
    Rule {
        ns: D,
        name: "Connector",
        required: &["name", "kind"],
        optional: BASE,
        content: Seq(&[
            (TYPES, Optional),
            (&[(D, "ConnectorGeometry")], Optional),
            (&[(D, "Annotations")], Optional),
        ]),
    },
    Rule {
        ns: D,
        name: "ConnectorGeometry",
        required: &["x", "y"],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: D,
        name: "ElementGeometry",
        required: BOX,
        optional: &[
            "rotation",
            "iconSource",
            "iconRotation",
            "iconFlip",
            "iconFixedAspectRatio",
        ],
        content: Empty,
    },
    Rule {
        ns: D,
        name: "SystemGeometry",
        required: BOX,
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: D,
        name: "GraphicalElements",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(D, "Note")], OneOrMore)]),
    },
    Rule {
        ns: D,
        name: "Note",
        required: &["x1", "y1", "x2", "y2", "text"],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: D,
        name: "ParameterBindings",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(D, "ParameterBinding")], OneOrMore)]),
    },
    Rule {
        ns: D,
        name: "ParameterBinding",
        required: &[],
        optional: &[
            "id",
            "description",
            "type",
            "source",
            "sourceBase",
            "prefix",
        ],
        content: Seq(&[
            (&[(D, "ParameterValues")], Optional),
            (&[(D, "ParameterMapping")], Optional),
            (&[(D, "Annotations")], Optional),
        ]),
    },
    Rule {
        ns: D,
        name: "ParameterValues",
        required: &[],
        optional: &[],
        content: Any,
    },
    Rule {
        ns: D,
        name: "ParameterMapping",
        required: &[],
        optional: &["id", "description", "type", "source", "sourceBase"],
        content: Any,
    },
    Rule {
        ns: D,
        name: "Connections",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(D, "Connection")], OneOrMore)]),
    },
    Rule {
        ns: D,
        name: "Connection",
        required: &["startConnector", "endConnector"],
        optional: &[
            "id",
            "description",
            "startElement",
            "endElement",
            "suppressUnitConversion",
        ],
        content: Seq(&[
            (TRANSFORMATIONS, Optional),
            (&[(D, "ConnectionGeometry")], Optional),
            (&[(D, "Annotations")], Optional),
        ]),
    },
    Rule {
        ns: D,
        name: "ConnectionGeometry",
        required: &["pointsX", "pointsY"],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: D,
        name: "SignalDictionaries",
        required: &[],
        optional: &[],
        content: Any,
    },
    Rule {
        ns: D,
        name: "DefaultExperiment",
        required: &[],
        optional: &["startTime", "stopTime"],
        content: Seq(&[(&[(D, "Annotations")], Optional)]),
    },
    Rule {
        ns: D,
        name: "Annotations",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "Annotation")], OneOrMore)]),
    },
    Rule {
        ns: D,
        name: "Enumerations",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "Enumeration")], OneOrMore)]),
    },
    Rule {
        ns: D,
        name: "Units",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "Unit")], OneOrMore)]),
    },
    // SystemStructureCommon
    Rule {
        ns: C,
        name: "Annotation",
        required: &["type"],
        optional: &[],
        content: Any,
    },
    Rule {
        ns: C,
        name: "Annotations",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "Annotation")], OneOrMore)]),
    },
    Rule {
        ns: C,
        name: "Real",
        required: &[],
        optional: &["unit"],
        content: Empty,
    },
    Rule {
        ns: C,
        name: "Integer",
        required: &[],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: C,
        name: "Boolean",
        required: &[],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: C,
        name: "String",
        required: &[],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: C,
        name: "Enumeration",
        required: &["name"],
        optional: BASE,
        content: Seq(&[(&[(C, "Item")], Many), (&[(C, "Annotations")], Optional)]),
    },
    Rule {
        ns: C,
        name: "Item",
        required: &["name", "value"],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: C,
        name: "Binary",
        required: &[],
        optional: &["mime-type"],
        content: Empty,
    },
    Rule {
        ns: C,
        name: "Unit",
        required: &["name"],
        optional: BASE,
        content: Seq(&[(&[(C, "BaseUnit")], One), (&[(C, "Annotations")], Optional)]),
    },
    Rule {
        ns: C,
        name: "BaseUnit",
        required: &[],
        optional: &[
            "kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset",
        ],
        content: Empty,
    },
    Rule {
        ns: C,
        name: "LinearTransformation",
        required: &[],
        optional: &["factor", "offset"],
        content: Empty,
    },
    Rule {
        ns: C,
        name: "BooleanMappingTransformation",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "MapEntry")], OneOrMore)]),
    },
    Rule {
        ns: C,
        name: "IntegerMappingTransformation",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "MapEntry")], OneOrMore)]),
    },
    Rule {
        ns: C,
        name: "EnumerationMappingTransformation",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "MapEntry")], OneOrMore)]),
    },
    Rule {
        ns: C,
        name: "MapEntry",
        required: &["source", "target"],
        optional: &[],
        content: Empty,
    },
    // SystemStructureParameterValues
    Rule {
        ns: V,
        name: "ParameterSet",
        required: &["version", "name"],
        optional: TOP,
        content: Seq(&[
            (&[(V, "Parameters")], One),
            (&[(V, "Enumerations")], Optional),
            (&[(V, "Units")], Optional),
            (&[(V, "Annotations")], Optional),
        ]),
    },
    Rule {
        ns: V,
        name: "Parameters",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(V, "Parameter")], Many)]),
    },
    Rule {
        ns: V,
        name: "Parameter",
        required: &["name"],
        optional: BASE,
        content: Seq(&[(VALUES, One), (&[(V, "Annotations")], Optional)]),
    },
    Rule {
        ns: V,
        name: "Real",
        required: &["value"],
        optional: &["unit"],
        content: Empty,
    },
    Rule {
        ns: V,
        name: "Integer",
        required: &["value"],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: V,
        name: "Boolean",
        required: &["value"],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: V,
        name: "String",
        required: &["value"],
        optional: &[],
        content: Empty,
    },
    Rule {
        ns: V,
        name: "Enumeration",
        required: &["value"],
        optional: &["name"],
        content: Empty,
    },
    Rule {
        ns: V,
        name: "Binary",
        required: &["value"],
        optional: &["mime-type"],
        content: Empty,
    },
    Rule {
        ns: V,
        name: "Enumerations",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "Enumeration")], OneOrMore)]),
    },
    Rule {
        ns: V,
        name: "Units",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "Unit")], OneOrMore)]),
    },
    Rule {
        ns: V,
        name: "Annotations",
        required: &[],
        optional: &[],
        content: Seq(&[(&[(C, "Annotation")], OneOrMore)]),
    },
];

fn rule(node: &Node) -> Option<&'static Rule> {
    RULES.iter().find(|r| node.is(&r.ns.ns(), r.name))
}

fn names(slot: &[(Ns0, &str)]) -> String {
    let list: Vec<String> = slot
        .iter()
        .map(|(ns, n)| format!("<{}{n}>", ns.ns().prefix()))
        .collect();
    list.join(" or ")
}

/// Checks `node` and its descendants against [`RULES`]: a schema violation names the
/// element. The content of `ssc:Annotation` is not looked at (`xs:any`); that of
/// `ssd:ParameterValues` must be one `ssv:ParameterSet`, checked in turn.
pub fn check(node: &Node) -> Result<(), XmlError> {
    let violation =
        |at: Location, what: String| error(at, format!("schema violation (SSP 1.0): {what}"));
    let Some(rule) = rule(node) else {
        return Err(violation(
            node.at,
            format!("<{}> is no element of SSD, SSC or SSV 1.0", node.qname),
        ));
    };
    for required in rule.required {
        if node.attr(required).is_none() {
            return Err(violation(
                node.at,
                format!("{} lacks the required attribute {required:?}", node.tag()),
            ));
        }
    }
    for (key, _) in &node.attrs {
        if !rule.required.contains(&key.as_str()) && !rule.optional.contains(&key.as_str()) {
            return Err(violation(
                node.at,
                format!("{} has no attribute {key:?}", node.tag()),
            ));
        }
    }
    match rule.content {
        Empty => {
            if let Some(c) = node.children.first() {
                return Err(violation(
                    c.at,
                    format!("{} holds no elements, found <{}>", node.tag(), c.qname),
                ));
            }
        }
        Any => {
            if node.is(&Ns::Ssd, "ParameterValues") {
                match node.children.as_slice() {
                    [set] if set.is(&Ns::Ssv, "ParameterSet") => check(set)?,
                    _ => {
                        return Err(violation(
                            node.at,
                            format!("{} must hold one <ssv:ParameterSet> (cosim reads inline SSV parameter sets)", node.tag()),
                        ))
                    }
                }
            }
        }
        Seq(slots) => {
            let mut slot = 0usize;
            let mut count = 0usize;
            for c in &node.children {
                let found = slots.iter().position(|(alternatives, _)| {
                    alternatives.iter().any(|(ns, n)| c.is(&ns.ns(), n))
                });
                let Some(p) = found else {
                    let expected: Vec<String> = slots.iter().map(|(a, _)| names(a)).collect();
                    return Err(violation(
                        c.at,
                        format!(
                            "<{}> is not allowed in {} (allowed: {})",
                            c.qname,
                            node.tag(),
                            expected.join(", ")
                        ),
                    ));
                };
                if p < slot {
                    return Err(violation(
                        c.at,
                        format!(
                            "<{}> is out of order in {}: it must come before {}",
                            c.qname,
                            node.tag(),
                            names(slots[slot].0)
                        ),
                    ));
                }
                if p > slot {
                    missing(node, &slots[slot..p], count)?;
                    slot = p;
                    count = 0;
                }
                count += 1;
                if count > 1 && matches!(slots[p].1, One | Optional) {
                    return Err(violation(
                        c.at,
                        format!("{} may hold only one {}", node.tag(), names(slots[p].0)),
                    ));
                }
                check(c)?;
            }
            missing(node, &slots[slot..], count)?;
        }
    }
    Ok(())
}

/// The slots left behind (the first with `count` elements, the others with none) against
/// their required occurrences.
fn missing(
    node: &Node,
    skipped: &[(&[(Ns0, &str)], Occurs)],
    count: usize,
) -> Result<(), XmlError> {
    for (i, (alternatives, occurs)) in skipped.iter().enumerate() {
        let n = if i == 0 { count } else { 0 };
        if n == 0 && matches!(occurs, One | OneOrMore) {
            return Err(error(
                node.at,
                format!(
                    "schema violation (SSP 1.0): {} lacks the required element {}",
                    node.tag(),
                    names(alternatives)
                ),
            ));
        }
    }
    Ok(())
}

/// Escapes text for an attribute value in double quotes.
pub fn escape(text: &str) -> std::borrow::Cow<'_, str> {
    quick_xml::escape::escape(text)
}
