//! One FMU of a co-simulation: unpacked into its own temporary folder, loaded, instantiated.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use fmi_import::{Fmu, Instance, LogRecord, Status, StatusKind};
use model_description::{
    Causality, ModelDescription, ScalarVariable, SimpleTypeKind, VariableKind,
};

use crate::error::{Error, Result};
use crate::Value;

/// A fresh directory below the system's temporary folder, removed (with its contents) on drop.
#[derive(Debug)]
pub struct TempDir {
    path: PathBuf,
}

impl TempDir {
    /// Creates `<tmp>/cosim-<pid>-<n>-<tag>`; fails rather than reusing an existing folder.
    pub fn new(tag: &str) -> Result<TempDir> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let tag: String = tag
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let base = std::env::temp_dir();
        let mut last_error = None;
        for _ in 0..100 {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.subsec_nanos())
                .unwrap_or(0);
            let path = base.join(format!("cosim-{}-{n}-{nanos:x}-{tag}", std::process::id()));
            match std::fs::create_dir(&path) {
                Ok(()) => return Ok(TempDir { path }),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last_error = Some(e),
                Err(e) => {
                    return Err(Error::Io {
                        context: format!("cannot create a temporary folder {}", path.display()),
                        source: e,
                    })
                }
            }
        }
        Err(Error::Io {
            context: format!(
                "cannot create a fresh temporary folder in {}",
                base.display()
            ),
            source: last_error.unwrap_or_else(|| std::io::Error::other("no attempt made")),
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        // Best effort: a failure to clean up must not turn into a panic.
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

/// The type of a variable as far as getting and setting goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    /// An FMI 3.0 Binary variable, read and written as a String of hexadecimal digits (two
    /// per byte; [`fmi_import::fmi3::BINARY_TYPE`]).
    Binary,
    /// An enumeration of the named `<SimpleType>` (read and written as Integer).
    Enumeration(String),
}

impl VarType {
    /// The type of a model-description variable.
    pub fn of(kind: &VariableKind) -> VarType {
        match kind {
            VariableKind::Real { .. } => VarType::Real,
            VariableKind::Integer { .. } => VarType::Integer,
            VariableKind::Boolean { .. } => VarType::Boolean,
            _ if fmi_import::fmi3::is_binary(kind) => VarType::Binary,
            VariableKind::String { .. } => VarType::String,
            VariableKind::Enumeration { declared_type, .. } => {
                VarType::Enumeration(declared_type.clone())
            }
        }
    }

    /// "Real", "Integer", "Boolean", "String", "Binary" or "Enumeration (Name)".
    pub fn describe(&self) -> String {
        match self {
            VarType::Real => "Real".into(),
            VarType::Integer => "Integer".into(),
            VarType::Boolean => "Boolean".into(),
            VarType::String => "String".into(),
            VarType::Binary => "Binary".into(),
            VarType::Enumeration(t) => format!("Enumeration ({t})"),
        }
    }
}

/// How a variable is accessed through the FMI API.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Access {
    Real,
    Integer,
    Boolean,
    String,
}

impl Access {
    pub(crate) fn of(ty: &VarType) -> Access {
        match ty {
            VarType::Real => Access::Real,
            VarType::Integer | VarType::Enumeration(_) => Access::Integer,
            VarType::Boolean => Access::Boolean,
            VarType::String | VarType::Binary => Access::String,
        }
    }
}

/// A variable of a [`Slave`], resolved by name.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub ty: VarType,
    pub causality: Causality,
}

/// Which of an FMU's interfaces an instance uses (FMI 2.0 §3, §4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interface {
    /// `fmi2CoSimulation`: the FMU steps itself (`fmi2DoStep`).
    #[default]
    CoSimulation,
    /// `fmi2ModelExchange`: the master integrates the FMU's states with its other Model
    /// Exchange FMUs as one ODE (see `master::continuous`).
    ModelExchange,
}

impl Interface {
    /// The name a scenario file uses (`"cs"`, `"me"`).
    pub fn short_name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "cs",
            Interface::ModelExchange => "me",
        }
    }
}

/// An FMU opened from a `.fmu` archive into a temporary folder it owns (removed on drop),
/// with its shared library loaded and one co-simulation instance.
///
/// `name` is the instance name (e.g. `plant`); errors name the FMU as `name (archive file)`.
pub struct Slave {
    // Field order is drop order: the instance before the library, the folder last.
    instance: Instance,
    loaded: LoadedFmu,
    name: String,
    label: String,
}

/// An FMU archive unpacked into a temporary folder (removed when the last clone and the
/// last [`Slave`] made from it drop) with its library loaded, ready to be instantiated any
/// number of times: `cosim batch` loads each FMU once and makes a fresh instance per case.
/// Cheap to clone.
#[derive(Clone)]
pub struct LoadedFmu {
    // Drop order: the library before the folder it was loaded from.
    fmu: Fmu,
    archive: PathBuf,
    index: Arc<HashMap<String, usize>>,
    _dir: Arc<TempDir>,
}

impl std::fmt::Debug for LoadedFmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadedFmu")
            .field("archive", &self.archive)
            .finish_non_exhaustive()
    }
}

/// `name (archive file name)`, as used in messages.
fn label_of(name: &str, archive: &Path) -> String {
    let file_name = archive
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| archive.display().to_string());
    format!("{name} ({file_name})")
}

impl LoadedFmu {
    /// Unpacks `archive` into a fresh temporary folder and loads its library; `name` (the
    /// first instance's name) only goes into the folder's name and the messages.
    pub fn load(name: &str, archive: &Path) -> Result<LoadedFmu> {
        let label = label_of(name, archive);
        if !archive.is_file() {
            return Err(Error::Io {
                context: format!("FMU {label}: cannot open {}", archive.display()),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "no such file (the project's FMUs are built by scripts/build-fmus.sh)",
                ),
            });
        }
        let dir = TempDir::new(name)?;
        let fmu = Fmu::open(archive, dir.path()).map_err(|source| Error::Import {
            fmu: label,
            context: format!("cannot unpack and load {}", archive.display()),
            source: Box::new(source),
        })?;
        let index = fmu
            .model_description()
            .model_variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Ok(LoadedFmu {
            fmu,
            archive: archive.to_path_buf(),
            index: Arc::new(index),
            _dir: Arc::new(dir),
        })
    }

    /// The archive it was loaded from.
    pub fn archive(&self) -> &Path {
        &self.archive
    }

    /// The loaded FMU.
    pub fn fmu(&self) -> &Fmu {
        &self.fmu
    }

    /// A new instance named `name` (not visible, logging on, call tracing off): a
    /// [`Slave`] in the state `fmi2Instantiate` leaves, as [`Slave::open`] gives.
    pub fn instantiate(&self, name: &str) -> Result<Slave> {
        self.instantiate_as(name, Interface::CoSimulation)
    }

    /// [`LoadedFmu::instantiate`] for the interface `interface`.
    pub fn instantiate_as(&self, name: &str, interface: Interface) -> Result<Slave> {
        let label = label_of(name, &self.archive);
        let import = |context: &str| {
            let label = label.clone();
            let context = context.to_owned();
            move |source| Error::Import {
                fmu: label,
                context,
                source: Box::new(source),
            }
        };
        let instance = match interface {
            Interface::CoSimulation => self.fmu.instantiate(name, false, true),
            Interface::ModelExchange => self.fmu.instantiate_model_exchange(name, false, true),
        }
        .map_err(import("cannot instantiate"))?;
        let md = self.fmu.model_description();
        let declared: Vec<&str> = md.log_categories.iter().map(|c| c.name.as_str()).collect();
        let noisy: Vec<&str> = NOISY_CATEGORIES
            .iter()
            .copied()
            .filter(|c| declared.contains(c))
            .collect();
        if !noisy.is_empty() {
            let status = instance
                .set_debug_logging(false, &noisy)
                .map_err(import("fmi2SetDebugLogging"))?;
            if !status.is_ok_or_warning() {
                return Err(Error::Fmu {
                    fmu: label,
                    call: format!("fmi2SetDebugLogging(off, {noisy:?})"),
                    status,
                    time: None,
                    last_successful_time: None,
                    messages: format_log(&instance.take_log()),
                });
            }
        }
        Ok(Slave {
            instance,
            loaded: self.clone(),
            name: name.to_owned(),
            label,
        })
    }
}

impl std::fmt::Debug for Slave {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Slave")
            .field("name", &self.name)
            .field("archive", &self.loaded.archive)
            .finish_non_exhaustive()
    }
}

/// The log categories switched off after instantiation: they report every call and would
/// flood the log of a long run.
const NOISY_CATEGORIES: &[&str] = &["logCalls", "logAll"];

impl Slave {
    /// Unpacks `archive` into a fresh temporary folder, loads it and instantiates it as
    /// `name` (not visible, logging on, call tracing off).
    pub fn open(name: &str, archive: &Path) -> Result<Slave> {
        LoadedFmu::load(name, archive)?.instantiate(name)
    }

    /// [`Slave::open`] for the interface `interface`.
    pub fn open_as(name: &str, archive: &Path, interface: Interface) -> Result<Slave> {
        LoadedFmu::load(name, archive)?.instantiate_as(name, interface)
    }

    /// The interface this instance uses.
    pub fn interface(&self) -> Interface {
        if self.instance.is_model_exchange() {
            Interface::ModelExchange
        } else {
            Interface::CoSimulation
        }
    }

    /// The loaded FMU this instance was made from (for further instances of it).
    pub fn loaded(&self) -> &LoadedFmu {
        &self.loaded
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// `name (archive file name)`, as used in messages.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The temporary folder the archive was unpacked into (removed when the slave drops).
    pub fn unpacked_dir(&self) -> &Path {
        self.loaded._dir.path()
    }

    /// The archive it was opened from.
    pub fn archive(&self) -> &Path {
        &self.loaded.archive
    }

    /// The parsed model description.
    pub fn model_description(&self) -> &ModelDescription {
        self.loaded.fmu.model_description()
    }

    /// The loaded FMU.
    pub fn fmu(&self) -> &Fmu {
        &self.loaded.fmu
    }

    /// The FMI instance, for calls this wrapper does not offer.
    pub fn instance(&self) -> &Instance {
        &self.instance
    }

    /// The declaration of variable `name`.
    pub fn declaration(&self, name: &str) -> Result<&ScalarVariable> {
        self.loaded
            .index
            .get(name)
            .and_then(|&i| self.model_description().model_variables.get(i))
            .ok_or_else(|| Error::UnknownVariable {
                fmu: self.label.clone(),
                variable: name.to_owned(),
                context: String::new(),
            })
    }

    /// The 0-based position of variable `name` in `<ModelVariables>` (the ModelStructure's
    /// indices are this plus one).
    pub(crate) fn index_of(&self, name: &str) -> Option<usize> {
        self.loaded.index.get(name).copied()
    }

    /// Variable `name`, resolved; `context` says what it is needed for (for the error).
    pub fn variable_for(&self, name: &str, context: &str) -> Result<Variable> {
        let v = self.declaration(name).map_err(|e| match e {
            Error::UnknownVariable { fmu, variable, .. } => Error::UnknownVariable {
                fmu,
                variable,
                context: context.to_owned(),
            },
            other => other,
        })?;
        Ok(Variable {
            name: v.name.clone(),
            value_reference: v.value_reference,
            ty: VarType::of(&v.kind),
            causality: v.causality,
        })
    }

    /// Variable `name`, resolved.
    pub fn variable(&self, name: &str) -> Result<Variable> {
        self.variable_for(name, "")
    }

    fn variable_error(&self, variable: &str, message: String) -> Error {
        Error::Variable {
            fmu: self.label.clone(),
            variable: variable.to_owned(),
            message,
        }
    }

    /// The items `(name, value)` of the enumeration type `type_name`.
    pub fn enumeration_items(&self, type_name: &str) -> Result<Vec<(String, i32)>> {
        match self
            .model_description()
            .simple_type(type_name)
            .map(|t| &t.kind)
        {
            Some(SimpleTypeKind::Enumeration { items, .. }) => {
                Ok(items.iter().map(|i| (i.name.clone(), i.value)).collect())
            }
            Some(other) => Err(self.variable_error(
                type_name,
                format!(
                    "the type definition is a {}, not an Enumeration",
                    other.type_name()
                ),
            )),
            None => Err(self.variable_error(
                type_name,
                "no such enumeration type in <TypeDefinitions>".into(),
            )),
        }
    }

    /// The value of enumeration item `item` of variable `variable`'s type.
    pub fn enumeration_value(&self, variable: &str, item: &str) -> Result<i32> {
        let v = self.variable(variable)?;
        let VarType::Enumeration(type_name) = &v.ty else {
            return Err(self.variable_error(
                variable,
                format!("is of type {}, not an Enumeration", v.ty.describe()),
            ));
        };
        let items = self.enumeration_items(type_name)?;
        items
            .iter()
            .find(|(name, _)| name == item)
            .map(|&(_, value)| value)
            .ok_or_else(|| {
                let names: Vec<&str> = items.iter().map(|(n, _)| n.as_str()).collect();
                self.variable_error(
                    variable,
                    format!(
                        "{item:?} is not an item of enumeration {type_name} (items: {})",
                        names.join(", ")
                    ),
                )
            })
    }

    /// Sets a parameter or input (before initialization: its start value). See [`Value`]
    /// for which values each variable type accepts.
    pub fn set(&self, name: &str, value: &Value) -> Result<()> {
        let v = self.variable_for(name, "cannot set it")?;
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            return Err(self.variable_error(
                name,
                format!(
                    "cannot be set: its causality is {}, only parameters and inputs can be set",
                    v.causality.xml_name()
                ),
            ));
        }
        let mismatch = || {
            self.variable_error(
                name,
                format!(
                    "type mismatch: cannot set a {} on a variable of type {}",
                    value.describe(),
                    v.ty.describe()
                ),
            )
        };
        let vr = [v.value_reference];
        let (call, result) = match (&v.ty, value) {
            (VarType::Real, Value::Real(x)) => ("fmi2SetReal", self.instance.set_real(&vr, &[*x])),
            (VarType::Real, Value::Integer(n)) => {
                ("fmi2SetReal", self.instance.set_real(&vr, &[f64::from(*n)]))
            }
            (VarType::Integer, Value::Integer(n)) => {
                ("fmi2SetInteger", self.instance.set_integer(&vr, &[*n]))
            }
            (VarType::Boolean, Value::Boolean(b)) => {
                ("fmi2SetBoolean", self.instance.set_boolean(&vr, &[*b]))
            }
            (VarType::String | VarType::Binary, Value::Enum(text)) => (
                "fmi2SetString",
                self.instance.set_string(&vr, &[text.as_str()]),
            ),
            (VarType::Enumeration(_), Value::Enum(item)) => {
                let n = self.enumeration_value(name, item)?;
                ("fmi2SetInteger", self.instance.set_integer(&vr, &[n]))
            }
            (VarType::Enumeration(type_name), Value::Integer(n)) => {
                let items = self.enumeration_items(type_name)?;
                if !items.iter().any(|&(_, value)| value == *n) {
                    let list: Vec<String> = items
                        .iter()
                        .map(|(name, value)| format!("{value} = {name}"))
                        .collect();
                    return Err(self.variable_error(
                        name,
                        format!(
                            "{n} is not a value of enumeration {type_name} ({})",
                            list.join(", ")
                        ),
                    ));
                }
                ("fmi2SetInteger", self.instance.set_integer(&vr, &[*n]))
            }
            _ => return Err(mismatch()),
        };
        let status = result.map_err(|source| Error::Import {
            fmu: self.label.clone(),
            context: format!("{call} of {name}"),
            source: Box::new(source),
        })?;
        self.check(status, || format!("{call}({name} = {value})"), None, false)
    }

    /// The current value of a Real variable.
    pub fn get_real(&self, name: &str) -> Result<f64> {
        let v = self.variable(name)?;
        if v.ty != VarType::Real {
            return Err(
                self.variable_error(name, format!("is of type {}, not Real", v.ty.describe()))
            );
        }
        let mut out = [0.0];
        let status = self
            .instance
            .get_real(&[v.value_reference], &mut out)
            .map_err(|source| Error::Import {
                fmu: self.label.clone(),
                context: format!("fmi2GetReal of {name}"),
                source: Box::new(source),
            })?;
        self.check(status, || format!("fmi2GetReal({name})"), None, false)?;
        Ok(out[0])
    }

    /// The current value of an Integer or Enumeration variable.
    pub fn get_integer(&self, name: &str) -> Result<i32> {
        let v = self.variable(name)?;
        if !matches!(v.ty, VarType::Integer | VarType::Enumeration(_)) {
            return Err(self.variable_error(
                name,
                format!("is of type {}, not Integer or Enumeration", v.ty.describe()),
            ));
        }
        let mut out = [0];
        let status = self
            .instance
            .get_integer(&[v.value_reference], &mut out)
            .map_err(|source| Error::Import {
                fmu: self.label.clone(),
                context: format!("fmi2GetInteger of {name}"),
                source: Box::new(source),
            })?;
        self.check(status, || format!("fmi2GetInteger({name})"), None, false)?;
        Ok(out[0])
    }

    /// The current value of a Boolean variable.
    pub fn get_boolean(&self, name: &str) -> Result<bool> {
        let v = self.variable(name)?;
        if v.ty != VarType::Boolean {
            return Err(
                self.variable_error(name, format!("is of type {}, not Boolean", v.ty.describe()))
            );
        }
        let mut out = [false];
        let status = self
            .instance
            .get_boolean(&[v.value_reference], &mut out)
            .map_err(|source| Error::Import {
                fmu: self.label.clone(),
                context: format!("fmi2GetBoolean of {name}"),
                source: Box::new(source),
            })?;
        self.check(status, || format!("fmi2GetBoolean({name})"), None, false)?;
        Ok(out[0])
    }

    /// Everything the FMU logged since the last call of this method.
    pub fn take_log(&self) -> Vec<LogRecord> {
        self.instance.take_log()
    }

    /// `Ok(())` for OK/Warning; otherwise an [`Error::Fmu`] with the FMU's messages and,
    /// when `ask_time`, its last successful time.
    pub(crate) fn check(
        &self,
        status: Status,
        call: impl FnOnce() -> String,
        time: Option<f64>,
        ask_time: bool,
    ) -> Result<()> {
        if status.is_ok_or_warning() {
            return Ok(());
        }
        Err(self.failure(call(), status, time, ask_time))
    }

    /// The [`Error::Fmu`] for a failed call.
    pub(crate) fn failure(
        &self,
        call: String,
        status: Status,
        time: Option<f64>,
        ask_time: bool,
    ) -> Error {
        let last_successful_time = if ask_time {
            match self
                .instance
                .get_real_status(StatusKind::LastSuccessfulTime)
            {
                (s, t) if s.is_ok_or_warning() && t.is_finite() => Some(t),
                _ => None,
            }
        } else {
            None
        };
        Error::Fmu {
            fmu: self.label.clone(),
            call,
            status,
            time,
            last_successful_time,
            messages: format_log(&self.instance.take_log()),
        }
    }
}

/// `[Status] category: message` per record.
pub fn format_log(records: &[LogRecord]) -> Vec<String> {
    records
        .iter()
        .map(|r| format!("[{:?}] {}: {}", r.status, r.category, r.message))
        .collect()
}
