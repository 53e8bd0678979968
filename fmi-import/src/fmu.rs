//! A loaded FMU: its model description and its shared library (FMI 2.0.x §2.3, §2.2).

use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use model_description::validate::Problem;
use model_description::{CoSimulation, ModelDescription, ScalarVariable};

use crate::error::io_error;
use crate::ffi::{ExchangeFunctions, Functions};
use crate::{unpack, ImportError};

pub use fmi_sys::fmi2::PLATFORM;
pub use fmi_sys::fmi3::PLATFORM as PLATFORM3;

/// What an [`Fmu`] and all its instances share. The library is dropped last, after every
/// instance that uses its functions.
pub(crate) struct Shared {
    pub(crate) dir: PathBuf,
    pub(crate) model_description: ModelDescription,
    pub(crate) warnings: Vec<Problem>,
    pub(crate) co_simulation: CoSimulation,
    pub(crate) resource_uri: String,
    pub(crate) library_path: PathBuf,
    pub(crate) functions: Functions,
    /// The Model Exchange functions, or why there are none.
    pub(crate) exchange: Result<ExchangeFunctions, String>,
    /// An FMI 3.0 FMU: its functions and flattened variables (`functions` and `exchange` are
    /// then the bridge's, [`crate::fmi3`]).
    pub(crate) fmi3: Option<Fmi3>,
    _library: libloading::Library,
}

/// What the FMI 3.0 bridge needs of a loaded FMI 3.0 FMU.
pub(crate) struct Fmi3 {
    pub(crate) functions: crate::fmi3::Functions3,
    pub(crate) exchange: Option<crate::fmi3::Exchange3>,
    pub(crate) flat: Arc<crate::fmi3::flat::Flat>,
    /// `binaries/../resources/` as a native path (FMI 3.0 §2.3.1).
    pub(crate) resource_path: String,
}

impl Shared {
    pub(crate) fn exchange_functions(&self) -> Result<&ExchangeFunctions, ImportError> {
        self.exchange
            .as_ref()
            .map_err(|reason| ImportError::NotModelExchange {
                model: self.model_description.model_name.clone(),
                reason: reason.clone(),
            })
    }
}

/// An unpacked FMI 2.0 co-simulation FMU with its shared library loaded and all FMI 2.0
/// co-simulation functions resolved. Cheap to clone; instances keep it alive.
#[derive(Clone)]
pub struct Fmu {
    pub(crate) shared: Arc<Shared>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("dir", &self.shared.dir)
            .field("model_name", &self.shared.model_description.model_name)
            .field("library_path", &self.shared.library_path)
            .finish_non_exhaustive()
    }
}

impl Fmu {
    /// [`unpack`](crate::unpack()) `archive` into `dest`, then [`Fmu::from_dir`]`(dest)`.
    pub fn open(archive: &Path, dest: &Path) -> Result<Fmu, ImportError> {
        unpack::unpack(archive, dest)?;
        Fmu::from_dir(dest)
    }

    /// Loads an unpacked FMU: parses `modelDescription.xml`, requires FMI 2.0 and a
    /// `<CoSimulation>` element, loads `binaries/<platform>/<modelIdentifier>.<ext>` and
    /// resolves every FMI 2.0 co-simulation function.
    ///
    /// Liberal: of the FMI 2.0 rules ([`model_description::validate`]) only those whose
    /// breach makes running the FMU unsafe or meaningless refuse it
    /// ([`Severity::Refuse`](model_description::validate::Severity): duplicate names,
    /// settable variables sharing a value reference, indices that are not variables, ...);
    /// every other breach is kept as a warning ([`Fmu::warnings`]). The GUID is checked by
    /// the FMU's `fmi2Instantiate`, which receives the description's.
    pub fn from_dir(dir: &Path) -> Result<Fmu, ImportError> {
        let dir = dir.canonicalize().map_err(io_error(|| {
            format!("cannot access FMU directory {}", dir.display())
        }))?;
        let md_path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path)
            .map_err(io_error(|| format!("cannot read {}", md_path.display())))?;
        if model_description::read::declared_version(&xml).is_some_and(|v| v.starts_with('3')) {
            return Fmu::from_dir3(dir, &md_path, &xml);
        }
        let model_description =
            model_description::read::from_xml(&xml).map_err(|e| ImportError::ModelDescription {
                path: md_path.clone(),
                message: e.to_string(),
            })?;
        if model_description.fmi_version.split('.').next() != Some("2") {
            return Err(ImportError::UnsupportedFmiVersion {
                path: md_path,
                fmi_version: model_description.fmi_version,
            });
        }
        let Some(co_simulation) = model_description.co_simulation.clone() else {
            return Err(ImportError::NotCoSimulation { path: md_path });
        };
        let id = &co_simulation.model_identifier;
        let warnings = checked(&model_description, id, &md_path)?;
        let (library_path, library) = load_library(&dir, PLATFORM.0, id)?;
        // SAFETY: the symbols are FMI 2.0 functions with the standard's signatures.
        let functions = unsafe { Functions::load(&library) }.map_err(|(symbol, source)| {
            ImportError::MissingSymbol {
                path: library_path.clone(),
                symbol,
                source,
            }
        })?;
        let exchange = load_exchange(&model_description, &library, id);
        let resource_uri = file_uri(&dir.join("resources"));
        Ok(Fmu {
            shared: Arc::new(Shared {
                dir,
                model_description,
                warnings,
                co_simulation,
                resource_uri,
                library_path,
                functions,
                exchange,
                fmi3: None,
                _library: library,
            }),
        })
    }

    /// [`Fmu::from_dir`] for an FMI 3.0 FMU: the description flattened, the binary of
    /// `binaries/<platform tuple>`, the fmi3 functions resolved and bridged.
    fn from_dir3(dir: PathBuf, md_path: &Path, xml: &str) -> Result<Fmu, ImportError> {
        let refuse = |message: String| ImportError::ModelDescription {
            path: md_path.to_path_buf(),
            message,
        };
        let d3 = model_description::fmi3::read::from_xml(xml).map_err(|e| refuse(e.to_string()))?;
        let clocks: Vec<&str> = d3
            .model_variables
            .iter()
            .filter(|v| v.kind == model_description::fmi3::VariableKind::Clock)
            .map(|v| v.name.as_str())
            .collect();
        if !clocks.is_empty() {
            return Err(refuse(format!(
                "it has clocks ({}): clocked partitions and Scheduled Execution (FMI 3.0 §2.4.7.8, §5) are not supported by this importer",
                clocks.join(", ")
            )));
        }
        if d3.co_simulation.is_none() && d3.model_exchange.is_none() {
            return Err(refuse(
                "it declares neither <CoSimulation> nor <ModelExchange> (Scheduled Execution, FMI 3.0 §5, is not supported by this importer)".into(),
            ));
        }
        let flat = crate::fmi3::flat::flatten(&d3).map_err(refuse)?;
        let model_description = flat.description.clone();
        let Some(co_simulation) = model_description.co_simulation.clone().or_else(|| {
            // A Model Exchange-only FMU: the importer still needs its identifier.
            model_description
                .model_exchange
                .as_ref()
                .map(|me| CoSimulation {
                    model_identifier: me.model_identifier.clone(),
                    ..Default::default()
                })
        }) else {
            return Err(ImportError::NotCoSimulation {
                path: md_path.to_path_buf(),
            });
        };
        let id = &co_simulation.model_identifier;
        // The FMI 3.0 rules on the description, and the flattened view's refusals under the
        // FMI 2.0 rules (its lookups must be unambiguous too): breaches that make running it
        // unsafe refuse it, the FMI 3.0 rules' others are the warnings.
        checked(&model_description, id, md_path)?;
        let (refusals, warnings): (Vec<Problem>, Vec<Problem>) =
            model_description::fmi3::validate::validate(&d3)
                .into_iter()
                .partition(Problem::is_refusal);
        if !refusals.is_empty() {
            let list: Vec<String> = refusals.iter().map(ToString::to_string).collect();
            return Err(refuse(format!(
                "it violates the FMI 3.0 rules that make running it unsafe: {}",
                list.join("; ")
            )));
        }
        let (library_path, library) = load_library(&dir, PLATFORM3, id)?;
        // SAFETY: the symbols are FMI 3.0 functions with the standard's signatures.
        let functions3 =
            unsafe { crate::fmi3::Functions3::load(&library) }.map_err(|(symbol, source)| {
                ImportError::MissingSymbol {
                    path: library_path.clone(),
                    symbol,
                    source,
                }
            })?;
        let (exchange3, exchange) = if model_description.model_exchange.is_some() {
            // SAFETY: as above.
            match unsafe { crate::fmi3::Exchange3::load(&library) } {
                Ok(me) => (Some(me), Ok(crate::fmi3::bridge::exchange_functions())),
                Err((symbol, e)) => (None, Err(format!("the binary lacks {symbol}: {e}"))),
            }
        } else {
            (
                None,
                Err("the model description declares no <ModelExchange>".into()),
            )
        };
        let resources = dir.join("resources");
        let mut resource_path = resources.display().to_string();
        resource_path.push(std::path::MAIN_SEPARATOR);
        Ok(Fmu {
            shared: Arc::new(Shared {
                resource_uri: file_uri(&resources),
                dir,
                model_description,
                warnings,
                co_simulation,
                library_path,
                functions: crate::fmi3::bridge::functions(),
                exchange,
                fmi3: Some(Fmi3 {
                    functions: functions3,
                    exchange: exchange3,
                    flat: Arc::new(flat),
                    resource_path,
                }),
                _library: library,
            }),
        })
    }

    /// The raw FMI 3.0 function pointers of an FMI 3.0 FMU (its Model Exchange ones when it
    /// has them), for benchmarks and deliberate misuse in tests; `None` for FMI 2.0.
    pub fn raw3(&self) -> Option<(&crate::fmi3::Functions3, Option<&crate::fmi3::Exchange3>)> {
        self.shared
            .fmi3
            .as_ref()
            .map(|f| (&f.functions, f.exchange.as_ref()))
    }

    /// The FMI version of the archive's description: `"2.0"` or `"3.0"`.
    pub fn fmi_version(&self) -> &str {
        if self.shared.fmi3.is_some() {
            "3.0"
        } else {
            &self.shared.model_description.fmi_version
        }
    }

    /// The variables of an FMI 3.0 FMU left out of the flattened view (Binary and Clock
    /// variables); empty for FMI 2.0.
    pub fn omitted_variables(&self) -> &[String] {
        self.shared
            .fmi3
            .as_ref()
            .map_or(&[], |f| f.flat.omitted.as_slice())
    }

    /// The Model Exchange functions (§3.2) when the description declares `<ModelExchange>`
    /// with the co-simulation binary's `modelIdentifier` and the binary exports all ten;
    /// otherwise the reason, as [`ImportError::NotModelExchange`].
    pub fn exchange_functions(&self) -> Result<&ExchangeFunctions, ImportError> {
        self.shared.exchange_functions()
    }

    /// The parsed `modelDescription.xml`.
    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.model_description
    }

    /// The breaches of the FMI 2.0 rules found when loading that did not refuse the FMU
    /// (all of [`Severity::Warn`](model_description::validate::Severity)), each citing its
    /// section of the standard; empty for a valid model description.
    pub fn warnings(&self) -> &[Problem] {
        &self.shared.warnings
    }

    /// The `<CoSimulation>` element (its presence is checked when loading).
    pub fn co_simulation(&self) -> &CoSimulation {
        &self.shared.co_simulation
    }

    /// The (canonical) directory the FMU was loaded from.
    pub fn dir(&self) -> &Path {
        &self.shared.dir
    }

    /// The loaded shared library.
    pub fn library_path(&self) -> &Path {
        &self.shared.library_path
    }

    /// `file:///…/resources` (no trailing slash), the `fmuResourceLocation` passed to
    /// `fmi2Instantiate` (§2.1.5: an RFC 3986 URI with the `file` scheme). The folder need
    /// not exist.
    pub fn resource_uri(&self) -> String {
        self.shared.resource_uri.clone()
    }

    /// The raw FMI 2.0 function pointers, for deliberate misuse in tests.
    pub fn raw(&self) -> &Functions {
        &self.shared.functions
    }

    /// The value reference and declaration of the variable `name`.
    pub fn value_reference(&self, name: &str) -> Result<(u32, &ScalarVariable), ImportError> {
        self.shared
            .model_description
            .model_variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| (v.value_reference, v))
            .ok_or_else(|| ImportError::UnknownVariable {
                name: name.to_owned(),
            })
    }

    /// `fmi2GetVersion()` (§2.1.4), e.g. `"2.0"`; an FMI 3.0 FMU's `fmi3GetVersion()`.
    pub fn version(&self) -> String {
        if let Some(f3) = &self.shared.fmi3 {
            // SAFETY: no arguments; a static string.
            return unsafe { c_text((f3.functions.fmi3GetVersion)()) };
        }
        // SAFETY: no arguments; the result is null or a static NUL-terminated string.
        unsafe { c_text((self.shared.functions.fmi2GetVersion)()) }
    }

    /// `fmi2GetTypesPlatform()` (§2.1.4), `"default"` for standard FMUs.
    pub fn types_platform(&self) -> String {
        // SAFETY: as for `version`.
        unsafe { c_text((self.shared.functions.fmi2GetTypesPlatform)()) }
    }
}

/// The model identifier checked, then the FMI 2.0 rules: a breach that makes running the FMU
/// unsafe refuses it, the others are returned as warnings.
fn checked(
    model_description: &ModelDescription,
    id: &str,
    md_path: &Path,
) -> Result<Vec<Problem>, ImportError> {
    if !model_description::validate::is_plain_file_name(id) {
        return Err(ImportError::InvalidModelIdentifier {
            model_identifier: id.to_owned(),
        });
    }
    // Well-formed is not enough: a description whose names, value references or indices
    // are ambiguous or out of range would make every later lookup unreliable. The other
    // breaches of the standard the ecosystem tolerates: they are kept as warnings.
    let (refusals, warnings): (Vec<Problem>, Vec<Problem>) =
        model_description::validate::validate(model_description)
            .into_iter()
            .partition(Problem::is_refusal);
    if !refusals.is_empty() {
        let list: Vec<String> = refusals.iter().map(ToString::to_string).collect();
        return Err(ImportError::ModelDescription {
            path: md_path.to_path_buf(),
            message: format!(
                "it violates the FMI 2.0 rules that make running it unsafe: {}",
                list.join("; ")
            ),
        });
    }
    Ok(warnings)
}

/// Loads `binaries/<folder>/<id>.<extension>`.
fn load_library(
    dir: &Path,
    folder: &str,
    id: &str,
) -> Result<(PathBuf, libloading::Library), ImportError> {
    let library_path = dir
        .join("binaries")
        .join(folder)
        .join(format!("{id}.{}", PLATFORM.1));
    if !library_path.is_file() {
        return Err(ImportError::MissingBinary { path: library_path });
    }
    // SAFETY: loading a library runs its initialisers; an FMU's binary is trusted code by
    // the nature of co-simulation.
    let library = unsafe { libloading::Library::new(&library_path) }.map_err(|source| {
        ImportError::LoadLibrary {
            path: library_path.clone(),
            source,
        }
    })?;
    Ok((library_path, library))
}

/// The FMI 2.0 view of a model description's text: an FMI 2.0 description as read, an
/// FMI 3.0 one flattened (its arrays' elements as scalars, as [`Fmu`] shows it).
pub fn description_view(xml: &str) -> Result<ModelDescription, String> {
    if model_description::read::declared_version(xml).is_some_and(|v| v.starts_with('3')) {
        let d3 = model_description::fmi3::read::from_xml(xml).map_err(|e| e.to_string())?;
        Ok(crate::fmi3::flat::flatten(&d3)?.description)
    } else {
        model_description::read::from_xml(xml).map_err(|e| e.to_string())
    }
}

/// Copies a C string; null becomes `""`.
///
/// # Safety
/// `ptr` is null or NUL-terminated.
pub(crate) unsafe fn c_text(ptr: *const std::ffi::c_char) -> String {
    if ptr.is_null() {
        String::new()
    } else {
        // SAFETY: by the caller's contract.
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned()
    }
}

/// `file://` URI of an absolute path, percent-encoding every byte outside RFC 3986's
/// unreserved set and `/` (§2.1.5).
pub fn file_uri(path: &Path) -> String {
    #[cfg(unix)]
    let bytes = std::os::unix::ffi::OsStrExt::as_bytes(path.as_os_str()).to_vec();
    #[cfg(not(unix))]
    let bytes = path.to_string_lossy().replace('\\', "/").into_bytes();
    let mut uri = String::from("file://");
    if bytes.first() != Some(&b'/') {
        uri.push('/'); // Windows: file:///C:/...
    }
    for byte in bytes {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => {
                uri.push(char::from(byte))
            }
            b':' if cfg!(windows) => uri.push(':'),
            _ => uri.push_str(&format!("%{byte:02X}")),
        }
    }
    uri
}

/// The Model Exchange functions of `library` (the co-simulation binary `id`), or why not.
fn load_exchange(
    md: &ModelDescription,
    library: &libloading::Library,
    id: &str,
) -> Result<ExchangeFunctions, String> {
    let Some(me) = &md.model_exchange else {
        return Err("the model description has no <ModelExchange> element".to_owned());
    };
    if me.model_identifier != id {
        return Err(format!(
            "its modelIdentifier {:?} differs from the co-simulation binary's {id:?} (one binary per FMU is supported)",
            me.model_identifier
        ));
    }
    // SAFETY: the symbols are FMI 2.0 Model Exchange functions with the standard's signatures.
    unsafe { ExchangeFunctions::load(library) }
        .map_err(|(symbol, e)| format!("the binary does not export {symbol}: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/resources")),
            "file:///tmp/a%20b/resources"
        );
        assert_eq!(file_uri(Path::new("/x/ü%")), "file:///x/%C3%BC%25");
    }
}
