//! modelDescription.xml as the importer reads it: the variables by name,
//! with type, value reference and causality, and the DefaultExperiment.

use std::collections::HashMap;
use std::fmt;

use fmi_export::ffi::fmi2ValueReference;

use super::{ImportError, Result};

/// The base type of a ScalarVariable (its child element).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    fn from_element(name: &[u8]) -> Option<VarType> {
        Some(match name {
            b"Real" => VarType::Real,
            b"Integer" => VarType::Integer,
            b"Boolean" => VarType::Boolean,
            b"String" => VarType::String,
            b"Enumeration" => VarType::Enumeration,
            _ => return None,
        })
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// One ScalarVariable of modelDescription.xml.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: fmi2ValueReference,
    pub var_type: VarType,
    /// "parameter", "calculatedParameter", "input", "output", "local" or
    /// "independent" (FMI 2.0 default: "local").
    pub causality: String,
    /// FMI 2.0 default: "continuous".
    pub variability: String,
    pub start: Option<String>,
    pub unit: Option<String>,
    pub description: Option<String>,
}

/// The DefaultExperiment element.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// What the importer needs of modelDescription.xml.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    /// The modelIdentifier of the CoSimulation element: the library's name.
    pub model_identifier: String,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<ScalarVariable>,
    by_name: HashMap<String, usize>,
}

/// A value for a variable, typed.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:e}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::String(s) => write!(f, "{s}"),
        }
    }
}

impl ScalarVariable {
    /// Parses `text` as a value of this variable's type: Real and Integer as
    /// numbers, Boolean as true/false/1/0, String as is.
    pub fn parse_value(&self, text: &str) -> Result<Value> {
        let bad = |why: &str| ImportError::BadValue {
            name: self.name.clone(),
            value: text.to_string(),
            why: why.to_string(),
        };
        let t = text.trim();
        Ok(match self.var_type {
            VarType::Real => Value::Real(t.parse().map_err(|_| bad("not a Real number"))?),
            VarType::Integer | VarType::Enumeration => {
                Value::Integer(t.parse().map_err(|_| bad("not an Integer"))?)
            }
            VarType::Boolean => match t.to_ascii_lowercase().as_str() {
                "true" | "1" => Value::Boolean(true),
                "false" | "0" => Value::Boolean(false),
                _ => return Err(bad("not a Boolean (true, false, 1 or 0)")),
            },
            VarType::String => Value::String(text.to_string()),
        })
    }
}

fn attr_f64(name: &str, text: &str) -> Result<f64> {
    text.trim()
        .parse()
        .map_err(|_| ImportError::Invalid(format!("attribute {name}='{text}' is not a number")))
}

impl ModelDescription {
    /// Parses modelDescription.xml (FMI 2.0).
    pub fn parse(xml: &str) -> Result<ModelDescription> {
        use quick_xml::events::{BytesStart, Event};
        use quick_xml::Reader;

        fn attrs(e: &BytesStart<'_>) -> Result<Vec<(String, String)>> {
            e.attributes()
                .map(|a| {
                    let a = a.map_err(|e| ImportError::Invalid(format!("bad attribute: {e}")))?;
                    let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                    let value = a
                        .unescape_value()
                        .map_err(|e| ImportError::Invalid(format!("bad attribute {key}: {e}")))?
                        .into_owned();
                    Ok((key, value))
                })
                .collect()
        }
        fn get<'a>(a: &'a [(String, String)], key: &str) -> Option<&'a str> {
            a.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
        }

        let mut reader = Reader::from_str(xml);
        let mut md = ModelDescription {
            fmi_version: String::new(),
            model_name: String::new(),
            guid: String::new(),
            model_identifier: String::new(),
            default_experiment: DefaultExperiment::default(),
            variables: Vec::new(),
            by_name: HashMap::new(),
        };
        let mut root_seen = false;
        // The ScalarVariable being read: its attributes, and whether its
        // type element has been seen.
        let mut current: Option<Vec<(String, String)>> = None;
        loop {
            let ev = reader.read_event().map_err(|e| {
                ImportError::Invalid(format!(
                    "modelDescription.xml at byte {}: {e}",
                    reader.buffer_position()
                ))
            })?;
            let (e, empty) = match &ev {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) if e.name().as_ref() == b"ScalarVariable" => {
                    if let Some(a) = current.take() {
                        let name = get(&a, "name").unwrap_or("?");
                        return Err(ImportError::Invalid(format!(
                            "ScalarVariable '{name}' has no type element"
                        )));
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            match e.name().as_ref() {
                b"fmiModelDescription" => {
                    let a = attrs(e)?;
                    root_seen = true;
                    md.fmi_version = get(&a, "fmiVersion").unwrap_or("").to_string();
                    md.model_name = get(&a, "modelName").unwrap_or("").to_string();
                    md.guid = get(&a, "guid").unwrap_or("").to_string();
                }
                b"CoSimulation" => {
                    let a = attrs(e)?;
                    md.model_identifier = get(&a, "modelIdentifier").unwrap_or("").to_string();
                }
                b"DefaultExperiment" => {
                    let a = attrs(e)?;
                    let num = |k: &str| get(&a, k).map(|v| attr_f64(k, v)).transpose();
                    md.default_experiment = DefaultExperiment {
                        start_time: num("startTime")?,
                        stop_time: num("stopTime")?,
                        tolerance: num("tolerance")?,
                        step_size: num("stepSize")?,
                    };
                }
                b"ScalarVariable" => {
                    let a = attrs(e)?;
                    if empty {
                        let name = get(&a, "name").unwrap_or("?");
                        return Err(ImportError::Invalid(format!(
                            "ScalarVariable '{name}' has no type element"
                        )));
                    }
                    current = Some(a);
                }
                other => {
                    let Some(var_type) = VarType::from_element(other) else {
                        continue;
                    };
                    let Some(sv) = current.take() else { continue };
                    let ta = attrs(e)?;
                    let name = get(&sv, "name")
                        .ok_or_else(|| ImportError::Invalid("a ScalarVariable has no name".into()))?
                        .to_string();
                    let vr_text = get(&sv, "valueReference").ok_or_else(|| {
                        ImportError::Invalid(format!("'{name}' has no valueReference"))
                    })?;
                    let value_reference = vr_text.trim().parse().map_err(|_| {
                        ImportError::Invalid(format!(
                            "'{name}': valueReference '{vr_text}' is not an unsigned integer"
                        ))
                    })?;
                    let var = ScalarVariable {
                        value_reference,
                        var_type,
                        causality: get(&sv, "causality").unwrap_or("local").to_string(),
                        variability: get(&sv, "variability").unwrap_or("continuous").to_string(),
                        start: get(&ta, "start").map(str::to_string),
                        unit: get(&ta, "unit").map(str::to_string),
                        description: get(&sv, "description").map(str::to_string),
                        name,
                    };
                    if md
                        .by_name
                        .insert(var.name.clone(), md.variables.len())
                        .is_some()
                    {
                        return Err(ImportError::Invalid(format!(
                            "variable '{}' is declared twice",
                            var.name
                        )));
                    }
                    md.variables.push(var);
                }
            }
        }
        if !root_seen {
            return Err(ImportError::Invalid(
                "no fmiModelDescription element".into(),
            ));
        }
        if md.fmi_version != "2.0" {
            return Err(ImportError::Invalid(format!(
                "fmiVersion '{}': this importer reads FMI 2.0",
                md.fmi_version
            )));
        }
        if md.model_identifier.is_empty() {
            return Err(ImportError::Invalid(
                "no CoSimulation element with a modelIdentifier".into(),
            ));
        }
        Ok(md)
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.by_name
            .get(name)
            .map(|&i| &self.variables[i])
            .ok_or_else(|| ImportError::UnknownVariable(name.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_mpscrack_model_description() {
        let md = ModelDescription::parse(&model_description::model_description_xml()).unwrap();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_identifier, "MpsCrack");
        assert_eq!(md.guid, model_description::guid());
        assert_eq!(md.variables.len(), model_description::VARIABLES.len());
        for v in model_description::VARIABLES {
            let p = md.variable(v.name).unwrap();
            assert_eq!(p.value_reference, v.vr, "{}", v.name);
            assert_eq!(format!("{}", p.var_type), v.kind.as_str(), "{}", v.name);
            assert_eq!(p.causality, v.causality.as_str(), "{}", v.name);
        }
        let de = md.default_experiment;
        assert_eq!(de.stop_time, Some(model_description::DEFAULT_STOP_TIME));
        assert_eq!(de.step_size, Some(model_description::DEFAULT_STEP_SIZE));
        assert!(matches!(
            md.variable("nope"),
            Err(ImportError::UnknownVariable(_))
        ));
    }

    #[test]
    fn values_parse_by_type() {
        let md = ModelDescription::parse(&model_description::model_description_xml()).unwrap();
        let p = |n: &str, t: &str| md.variable(n).unwrap().parse_value(t);
        assert_eq!(p("mesh.spacing", "1e-3").unwrap(), Value::Real(1e-3));
        assert_eq!(p("drive.mode", "2").unwrap(), Value::Integer(2));
        assert_eq!(p("crack.enabled", "0").unwrap(), Value::Boolean(false));
        assert_eq!(p("crack.enabled", "True").unwrap(), Value::Boolean(true));
        assert_eq!(
            p("scene.file", " a b ").unwrap(),
            Value::String(" a b ".into())
        );
        assert!(p("drive.mode", "1.5").is_err());
        assert!(p("crack.enabled", "yes").is_err());
        assert!(p("mesh.spacing", "x").is_err());
    }

    #[test]
    fn rejects_what_is_not_fmi2() {
        assert!(ModelDescription::parse("<a/>").is_err());
        assert!(ModelDescription::parse(
            r#"<fmiModelDescription fmiVersion="3.0"><CoSimulation modelIdentifier="x"/></fmiModelDescription>"#
        )
        .is_err());
        assert!(ModelDescription::parse(
            r#"<fmiModelDescription fmiVersion="2.0" guid="g"><CoSimulation modelIdentifier="x"/>
            <ModelVariables><ScalarVariable name="a" valueReference="1"/></ModelVariables></fmiModelDescription>"#
        )
        .is_err());
    }
}
