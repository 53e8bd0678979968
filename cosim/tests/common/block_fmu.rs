//! The test FMU of `tests/c/block_fmu.c`, compiled once per test process with the system C
//! compiler, packed with a model description written here: the `Gain` block (feedthrough
//! `y = gain*u + offset`, an integrator `x`, pass-throughs of every type) or any set of
//! stored variables (the bench's null FMUs).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The FMI type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

/// One `<ScalarVariable>` of a generated model description.
#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub ty: Ty,
    pub vr: u32,
    /// `input`, `output` or `parameter`.
    pub causality: &'static str,
    /// Outputs: the inputs it depends on directly (`None`: the attribute is left out, so it
    /// depends on every input).
    pub depends_on: Option<Vec<String>>,
}

impl Var {
    pub fn new(name: &str, ty: Ty, vr: u32, causality: &'static str) -> Var {
        Var {
            name: name.to_owned(),
            ty,
            vr,
            causality,
            depends_on: Some(Vec::new()),
        }
    }
    pub fn input(name: &str, ty: Ty, vr: u32) -> Var {
        Var::new(name, ty, vr, "input")
    }
    pub fn parameter(name: &str, ty: Ty, vr: u32) -> Var {
        Var::new(name, ty, vr, "parameter")
    }
    /// An output depending directly on `inputs`.
    pub fn output(name: &str, ty: Ty, vr: u32, inputs: &[&str]) -> Var {
        Var {
            depends_on: Some(inputs.iter().map(|s| (*s).to_owned()).collect()),
            ..Var::new(name, ty, vr, "output")
        }
    }
}

/// The Gain block: `u` → `y = gain*u + offset` (feedthrough), `x` integrates `u` (no
/// feedthrough), `fail_time` > 0 makes fmi2DoStep discard past it; `n_in` → `n_out`,
/// `b_in` → `b_out`, `s_in` → `s_out` pass through (feedthrough).
pub fn gain_variables() -> Vec<Var> {
    vec![
        Var::input("u", Ty::Real, 0),
        Var::output("y", Ty::Real, 1, &["u"]),
        Var::parameter("gain", Ty::Real, 2),
        Var::parameter("offset", Ty::Real, 3),
        Var::output("x", Ty::Real, 4, &[]),
        Var::parameter("fail_time", Ty::Real, 5),
        Var::input("n_in", Ty::Integer, 0),
        Var::output("n_out", Ty::Integer, 1, &["n_in"]),
        Var::input("b_in", Ty::Boolean, 0),
        Var::output("b_out", Ty::Boolean, 1, &["b_in"]),
        Var::input("s_in", Ty::String, 0),
        Var::output("s_out", Ty::String, 1, &["s_in"]),
    ]
}

fn type_name(ty: Ty) -> &'static str {
    match ty {
        Ty::Real => "Real",
        Ty::Integer => "Integer",
        Ty::Boolean => "Boolean",
        Ty::String => "String",
    }
}

/// The model description of `vars` (model identifier `BlockFmu`).
pub fn model_description(model_name: &str, vars: &[Var]) -> String {
    let mut xml = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{model_name}" guid="{{8c1f0a52-3c1e-4d0b-9a8e-6f2b1d7c4e90}}"
    variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="BlockFmu" canHandleVariableCommunicationStepSize="true"/>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <ModelVariables>
"#
    );
    for v in vars {
        let variability = match (v.causality, v.ty) {
            ("parameter", _) => "fixed",
            (_, Ty::Real) => "continuous",
            _ => "discrete",
        };
        let start = match (v.causality, v.ty) {
            ("output", _) => None,
            (_, Ty::Real) => Some(if v.name == "gain" { "1" } else { "0" }),
            (_, Ty::Integer) => Some("0"),
            (_, Ty::Boolean) => Some("false"),
            (_, Ty::String) => Some(""),
        };
        let start = start.map(|s| format!(" start=\"{s}\"")).unwrap_or_default();
        xml.push_str(&format!(
            "    <ScalarVariable name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{variability}\">\n      <{}{start}/>\n    </ScalarVariable>\n",
            v.name, v.vr, v.causality, type_name(v.ty)
        ));
    }
    xml.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let index = |name: &str| {
        vars.iter()
            .position(|v| v.name == name)
            .map(|i| i + 1)
            .unwrap_or_else(|| panic!("no input {name}"))
    };
    let unknowns: Vec<String> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == "output")
        .map(|(i, v)| match &v.depends_on {
            None => format!("      <Unknown index=\"{}\"/>\n", i + 1),
            Some(deps) => {
                let list: Vec<String> = deps.iter().map(|d| index(d).to_string()).collect();
                format!(
                    "      <Unknown index=\"{}\" dependencies=\"{}\"/>\n",
                    i + 1,
                    list.join(" ")
                )
            }
        })
        .collect();
    if !unknowns.is_empty() {
        xml.push_str("    <Outputs>\n");
        unknowns.iter().for_each(|u| xml.push_str(u));
        xml.push_str("    </Outputs>\n    <InitialUnknowns>\n");
        for (i, v) in vars.iter().enumerate() {
            if v.causality == "output" {
                xml.push_str(&format!("      <Unknown index=\"{}\"/>\n", i + 1));
            }
        }
        xml.push_str("    </InitialUnknowns>\n");
    }
    xml.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    xml
}

/// The compiled library (once per process, below the target folder's test scratch space).
pub fn library() -> &'static Path {
    static LIBRARY: OnceLock<PathBuf> = OnceLock::new();
    LIBRARY.get_or_init(|| {
        let (_, extension) = fmi_import::PLATFORM;
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("block-fmu-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let library = dir.join(format!("BlockFmu.{extension}"));
        let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/block_fmu.c");
        test_support::compile_c_library(&[source], &[], &[], &library);
        library
    })
}

/// Writes `<dir>/<model_name>.fmu` with the compiled block and the description of `vars`.
pub fn write_fmu(dir: &Path, model_name: &str, vars: &[Var]) -> PathBuf {
    use zip::write::SimpleFileOptions;
    let (platform, extension) = fmi_import::PLATFORM;
    let path = dir.join(format!("{model_name}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(model_description(model_name, vars).as_bytes())
        .unwrap();
    zip.start_file(format!("binaries/{platform}/BlockFmu.{extension}"), options)
        .unwrap();
    zip.write_all(&std::fs::read(library()).unwrap()).unwrap();
    zip.finish().unwrap();
    path
}

/// `<dir>/Gain.fmu`.
pub fn gain_fmu(dir: &Path) -> PathBuf {
    write_fmu(dir, "Gain", &gain_variables())
}
