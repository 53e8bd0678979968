//! Helpers shared by the integration tests: temporary directories, zip archives, a
//! hand-written model description and a minimal C test FMU compiled at test time, and the
//! reference-shaped C test FMUs (`tests/c/reference/`).
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

pub use test_support::TempDir;

pub enum Entry<'a> {
    File(&'a str, &'a [u8]),
    Stored(&'a str, &'a [u8]),
    Dir(&'a str),
    Symlink(&'a str, &'a str),
}

/// Writes a zip archive with the given entries (files deflated unless `Stored`).
pub fn write_zip(path: &Path, entries: &[Entry<'_>]) {
    use zip::write::SimpleFileOptions;
    use zip::CompressionMethod;
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let deflated = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let stored = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);
    for entry in entries {
        match entry {
            Entry::File(name, data) => {
                zip.start_file(*name, deflated).unwrap();
                zip.write_all(data).unwrap();
            }
            Entry::Stored(name, data) => {
                zip.start_file(*name, stored).unwrap();
                zip.write_all(data).unwrap();
            }
            Entry::Dir(name) => zip.add_directory(*name, deflated).unwrap(),
            Entry::Symlink(name, target) => zip.add_symlink(*name, *target, deflated).unwrap(),
        }
    }
    zip.finish().unwrap();
}

/// Rewrites the uncompressed-size field of entry `name` in both its local header and its
/// central-directory header (non-zip64 archives only). Returns how many headers were patched.
pub fn patch_uncompressed_size(bytes: &mut [u8], name: &str, size: u32) -> usize {
    let u16_at = |b: &[u8], i: usize| u16::from_le_bytes([b[i], b[i + 1]]) as usize;
    let mut patched = 0;
    let mut i = 0;
    while i + 46 <= bytes.len() {
        if bytes[i..i + 4] == [0x50, 0x4b, 0x03, 0x04] {
            let n = u16_at(bytes, i + 26);
            if &bytes[i + 30..i + 30 + n] == name.as_bytes() {
                bytes[i + 22..i + 26].copy_from_slice(&size.to_le_bytes());
                patched += 1;
            }
        } else if bytes[i..i + 4] == [0x50, 0x4b, 0x01, 0x02] {
            let n = u16_at(bytes, i + 28);
            if &bytes[i + 46..i + 46 + n] == name.as_bytes() {
                bytes[i + 24..i + 28].copy_from_slice(&size.to_le_bytes());
                patched += 1;
            }
        }
        i += 1;
    }
    patched
}

pub const GUID: &str = "{5a0e3c1e-7f51-4c7e-9d1a-2b6f3f0c9e11}";

/// A minimal FMI 2.0 co-simulation model description matching `c/test_fmu.c`.
pub fn model_description_xml(model_identifier: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="TestFmu" guid="{GUID}"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{model_identifier}" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"
      canInterpolateInputs="true" maxOutputDerivativeOrder="1"/>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="parameter" variability="tunable">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="0" causality="parameter" variability="fixed">
      <Integer start="3"/>
    </ScalarVariable>
    <ScalarVariable name="flag" valueReference="0" causality="parameter" variability="fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed">
      <String start="hello"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

/// Compiles `tests/c/test_fmu.c` into `<dir>/binaries/linux64/TestFmu.so` (with extra `-D`
/// defines) and writes the model description. Returns the library path.
pub fn build_test_fmu(dir: &Path, defines: &[&str]) -> PathBuf {
    std::fs::write(
        dir.join("modelDescription.xml"),
        model_description_xml("TestFmu"),
    )
    .unwrap();
    let (platform, extension) = fmi_import::PLATFORM;
    let bin = dir.join("binaries").join(platform);
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    let library = bin.join(format!("TestFmu.{extension}"));
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/test_fmu.c");
    test_support::compile_c_library(&[source], &[], defines, &library);
    library
}

/// The reference-shaped FMU `model` (`BouncingBall`, `Feedthrough`: `tests/c/reference/`)
/// unpacked into `dir`. Returns the library path.
pub fn build_reference_fmu(dir: &Path, model: &str) -> PathBuf {
    test_support::reference_fmu(model, dir)
}

/// [`build_reference_fmu`] for the model's FMI 3.0 face.
pub fn build_reference_fmu3(dir: &Path, model: &str) -> PathBuf {
    test_support::reference_fmu3(model, dir)
}
