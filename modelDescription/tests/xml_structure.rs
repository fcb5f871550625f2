//! Parses the generated modelDescription.xml back with quick-xml's reader and
//! checks it against the table and the FMI 2.0.3 schema (fmi2ModelDescription.xsd,
//! fmi2ScalarVariable.xsd, fmi2Unit.xsd, fmi2AttributeGroups.xsd): element
//! order, attribute spelling, the type element of every variable and the
//! ModelStructure indices.

use std::collections::HashSet;

use model_description::xml::{model_description_xml_for, MODEL_IDENTIFIER};
use model_description::{
    guid, model_description_xml, Causality, Kind, Start, Variable, DEFAULT_START_TIME,
    DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, LOG_CATEGORIES, UNITS, VARIABLES,
};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

#[derive(Debug)]
struct Node {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Node>,
}

impl Node {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
    fn req(&self, name: &str) -> &str {
        self.attr(name)
            .unwrap_or_else(|| panic!("<{}> lacks @{name}", self.name))
    }
    fn child(&self, name: &str) -> &Node {
        let mut it = self.children.iter().filter(|c| c.name == name);
        let c = it
            .next()
            .unwrap_or_else(|| panic!("<{}> lacks <{name}>", self.name));
        assert!(it.next().is_none(), "<{}> has several <{name}>", self.name);
        c
    }
    fn attr_names(&self) -> Vec<&str> {
        self.attrs.iter().map(|(k, _)| k.as_str()).collect()
    }
    fn assert_attrs_within(&self, allowed: &[&str]) {
        for k in self.attr_names() {
            assert!(
                allowed.contains(&k),
                "<{}> has @{k}, not in the schema ({allowed:?})",
                self.name
            );
        }
    }
}

fn node_of(e: &BytesStart) -> Node {
    let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
    let mut attrs = Vec::new();
    let mut seen = HashSet::new();
    for a in e.attributes() {
        let a = a.expect("well-formed attribute");
        let k = String::from_utf8(a.key.as_ref().to_vec()).unwrap();
        assert!(seen.insert(k.clone()), "<{name}> repeats @{k}");
        attrs.push((k, a.unescape_value().expect("valid escapes").into_owned()));
    }
    Node {
        name,
        attrs,
        children: Vec::new(),
    }
}

/// The document element, after checking the prolog.
fn parse(xml: &str) -> Node {
    assert!(
        xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
        "missing prolog"
    );
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut stack: Vec<Node> = Vec::new();
    let mut root = None;
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Decl(_) => {}
            Event::Start(e) => stack.push(node_of(&e)),
            Event::Empty(e) => {
                let n = node_of(&e);
                match stack.last_mut() {
                    Some(parent) => parent.children.push(n),
                    None => root = Some(n),
                }
            }
            Event::End(_) => {
                let n = stack.pop().unwrap();
                match stack.last_mut() {
                    Some(parent) => parent.children.push(n),
                    None => {
                        assert!(root.is_none(), "several document elements");
                        root = Some(n);
                    }
                }
            }
            Event::Eof => break,
            Event::Text(t) => panic!("unexpected text {t:?}"),
            other => panic!("unexpected event {other:?}"),
        }
    }
    assert!(stack.is_empty(), "unclosed elements");
    root.expect("a document element")
}

fn parse_f64(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|e| panic!("{s:?} is not an xs:double: {e}"))
}

#[test]
fn document_element_and_order_follow_the_schema() {
    let root = parse(&model_description_xml());
    assert_eq!(root.name, "fmiModelDescription");
    root.assert_attrs_within(&[
        "fmiVersion",
        "modelName",
        "guid",
        "description",
        "author",
        "version",
        "copyright",
        "license",
        "generationTool",
        "generationDateAndTime",
        "variableNamingConvention",
        "numberOfEventIndicators",
    ]);
    assert_eq!(root.req("fmiVersion"), "2.0");
    assert_eq!(root.req("modelName"), "MpsCrack");
    assert_eq!(root.req("guid"), guid());
    assert_eq!(root.req("generationTool"), "mpscrack");
    assert_eq!(root.req("variableNamingConvention"), "structured");
    assert_eq!(root.req("numberOfEventIndicators"), "0");
    assert!(!root.req("description").is_empty());

    // The xs:sequence of fmiModelDescription.
    let schema_order = [
        "ModelExchange",
        "CoSimulation",
        "UnitDefinitions",
        "TypeDefinitions",
        "LogCategories",
        "DefaultExperiment",
        "VendorAnnotations",
        "ModelVariables",
        "ModelStructure",
    ];
    let positions: Vec<usize> = root
        .children
        .iter()
        .map(|c| {
            schema_order
                .iter()
                .position(|s| *s == c.name)
                .unwrap_or_else(|| panic!("unknown element <{}>", c.name))
        })
        .collect();
    assert!(
        positions.windows(2).all(|w| w[0] < w[1]),
        "children out of schema order: {:?}",
        root.children.iter().map(|c| &c.name).collect::<Vec<_>>()
    );
    let names: Vec<&str> = root.children.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "CoSimulation",
            "UnitDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure"
        ]
    );
}

#[test]
fn co_simulation_flags() {
    let root = parse(&model_description_xml());
    let cs = root.child("CoSimulation");
    // Attribute names as spelled in fmi2ModelDescription.xsd (FMI 2.0.3),
    // including its "Asynchronuously".
    let expected = [
        ("modelIdentifier", MODEL_IDENTIFIER),
        ("needsExecutionTool", "false"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canInterpolateInputs", "true"),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", "false"),
    ];
    let got: Vec<(&str, &str)> = cs
        .attrs
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    assert_eq!(got, expected);
    assert!(cs.children.is_empty());
}

#[test]
fn unit_definitions_cover_every_unit() {
    let root = parse(&model_description_xml());
    let ud = root.child("UnitDefinitions");
    let mut defined = HashSet::new();
    assert_eq!(ud.children.len(), UNITS.len());
    for (node, unit) in ud.children.iter().zip(UNITS) {
        assert_eq!(node.name, "Unit");
        node.assert_attrs_within(&["name"]);
        assert_eq!(node.req("name"), unit.name);
        defined.insert(node.req("name").to_string());
        let base = node.child("BaseUnit");
        base.assert_attrs_within(&[
            "kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset",
        ]);
        let exp = |k: &str| base.attr(k).map_or(0, |v| v.parse::<i32>().unwrap());
        assert_eq!(
            (exp("kg"), exp("m"), exp("s"), exp("rad")),
            (unit.kg, unit.m, unit.s, unit.rad),
            "{}",
            unit.name
        );
    }
    for sv in &root.child("ModelVariables").children {
        for t in &sv.children {
            if let Some(u) = t.attr("unit") {
                assert!(
                    defined.contains(u),
                    "{}: unit {u} undefined",
                    sv.req("name")
                );
            }
        }
    }
}

#[test]
fn log_categories_and_default_experiment() {
    let root = parse(&model_description_xml());
    let cats = root.child("LogCategories");
    let names: Vec<&str> = cats.children.iter().map(|c| c.req("name")).collect();
    assert_eq!(names, LOG_CATEGORIES);
    for c in &cats.children {
        assert_eq!(c.name, "Category");
        c.assert_attrs_within(&["name", "description"]);
    }

    let de = root.child("DefaultExperiment");
    de.assert_attrs_within(&["startTime", "stopTime", "tolerance", "stepSize"]);
    assert_eq!(parse_f64(de.req("startTime")), DEFAULT_START_TIME);
    assert_eq!(parse_f64(de.req("stopTime")), DEFAULT_STOP_TIME);
    assert_eq!(parse_f64(de.req("stepSize")), DEFAULT_STEP_SIZE);
    assert_eq!(
        (DEFAULT_START_TIME, DEFAULT_STOP_TIME, DEFAULT_STEP_SIZE),
        (0.0, 5.5e-5, 2e-8)
    );
}

fn check_variable(sv: &Node, v: &Variable) {
    assert_eq!(sv.name, "ScalarVariable");
    sv.assert_attrs_within(&[
        "name",
        "valueReference",
        "description",
        "causality",
        "variability",
        "initial",
        "canHandleMultipleSetPerTimeInstant",
    ]);
    assert_eq!(sv.req("name"), v.name);
    assert_eq!(sv.req("valueReference").parse::<u32>().unwrap(), v.vr);
    assert_eq!(sv.req("description"), v.description);
    assert_eq!(sv.req("causality"), v.causality.as_str());
    assert_eq!(sv.req("variability"), v.variability.as_str());
    assert_eq!(sv.attr("initial"), v.initial.map(|i| i.as_str()));

    assert_eq!(sv.children.len(), 1, "{}: one type element", v.name);
    let t = &sv.children[0];
    assert_eq!(t.name, v.kind.as_str(), "{}", v.name);
    assert!(t.children.is_empty());
    let allowed: &[&str] = match v.kind {
        Kind::Real => &[
            "declaredType",
            "quantity",
            "unit",
            "displayUnit",
            "relativeQuantity",
            "min",
            "max",
            "nominal",
            "unbounded",
            "start",
            "derivative",
            "reinit",
        ],
        Kind::Integer => &["declaredType", "quantity", "min", "max", "start"],
        Kind::Boolean | Kind::String => &["declaredType", "start"],
    };
    t.assert_attrs_within(allowed);
    assert_eq!(t.attr("unit"), v.unit, "{}", v.name);

    let bound = |k: &str| {
        t.attr(k).map(|s| match v.kind {
            Kind::Integer => f64::from(s.parse::<i32>().unwrap()),
            _ => parse_f64(s),
        })
    };
    assert_eq!(bound("min"), v.min, "{}", v.name);
    assert_eq!(bound("max"), v.max, "{}", v.name);

    let start = t.attr("start");
    match v.start {
        None => assert_eq!(start, None, "{}", v.name),
        Some(Start::Real(x)) => {
            assert_eq!(
                parse_f64(start.unwrap()).to_bits(),
                x.to_bits(),
                "{}",
                v.name
            )
        }
        Some(Start::Integer(i)) => assert_eq!(start.unwrap().parse::<i32>().unwrap(), i),
        Some(Start::Boolean(b)) => assert_eq!(start.unwrap(), if b { "true" } else { "false" }),
        Some(Start::String(s)) => assert_eq!(start.unwrap(), s),
    }
}

#[test]
fn one_scalar_variable_per_table_entry() {
    let root = parse(&model_description_xml());
    let mv = root.child("ModelVariables");
    assert_eq!(mv.children.len(), VARIABLES.len());
    for (sv, v) in mv.children.iter().zip(VARIABLES) {
        check_variable(sv, v);
    }
}

fn indices(list: &Node) -> Vec<usize> {
    list.children
        .iter()
        .map(|u| {
            assert_eq!(u.name, "Unknown");
            u.assert_attrs_within(&["index", "dependencies", "dependenciesKind"]);
            u.req("index").parse().unwrap()
        })
        .collect()
}

#[test]
fn model_structure_indices() {
    let root = parse(&model_description_xml());
    let ms = root.child("ModelStructure");
    let names: Vec<&str> = ms.children.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["Outputs", "InitialUnknowns"]);

    // Variable at ScalarVariable index i (1-based).
    let at = |i: usize| {
        assert!(i >= 1 && i <= VARIABLES.len(), "index {i} out of range");
        &VARIABLES[i - 1]
    };

    let outputs = indices(ms.child("Outputs"));
    for &i in &outputs {
        assert_eq!(
            at(i).causality,
            Causality::Output,
            "index {i}: {}",
            at(i).name
        );
    }
    let n_outputs = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .count();
    assert_eq!(outputs.len(), n_outputs, "exactly all outputs");
    assert!(outputs.windows(2).all(|w| w[0] < w[1]));

    let initial = indices(ms.child("InitialUnknowns"));
    assert!(initial.windows(2).all(|w| w[0] < w[1]), "ordered by index");
    let expected: Vec<usize> = (1..=VARIABLES.len())
        .filter(|&i| {
            matches!(
                at(i).causality,
                Causality::Output | Causality::CalculatedParameter
            )
        })
        .collect();
    assert_eq!(initial, expected);
}

#[test]
fn any_table_renders_to_a_consistent_document() {
    // A cut-down table (no calculated parameters, no outputs) still gives a
    // well-formed document with matching indices and only the units it uses.
    let params: Vec<Variable> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .copied()
        .collect();
    let root = parse(&model_description_xml_for(&params));
    let mv = root.child("ModelVariables");
    assert_eq!(mv.children.len(), params.len());
    for (sv, v) in mv.children.iter().zip(&params) {
        check_variable(sv, v);
    }
    assert!(root.child("ModelStructure").children.is_empty());
    let units: Vec<&str> = root
        .child("UnitDefinitions")
        .children
        .iter()
        .map(|u| u.req("name"))
        .collect();
    // The outputs' own units (friction energy, velocities, levels).
    for u in ["J/m", "m/s", "dB"] {
        assert!(!units.contains(&u), "unused unit {u} written: {units:?}");
    }
    assert!(units.contains(&"s"), "the gates' unit s missing: {units:?}");
    assert_ne!(root.req("guid"), guid());
}
