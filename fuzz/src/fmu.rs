//! A packaged FMU on disk: unzipped into a private directory, its model description parsed,
//! its binary loaded with libloading (fmi-sys' `Fmi2Binding`), and a logger that records every
//! message the FMU sends (fmi-sys' C shim formats the variadic message, the `log` crate brings
//! it here).

use crate::md::ModelDescription;
use fmi_sys::fmi2 as sys;
use std::ffi::CString;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// An FMU unzipped into a directory of its own (removed on drop when `owned`).
#[derive(Debug)]
pub struct Unpacked {
    pub dir: PathBuf,
    owned: bool,
}

impl Unpacked {
    /// Unzip `fmu` into a fresh directory under the system's temporary directory.
    pub fn extract(fmu: &Path) -> Result<Unpacked, String> {
        let file = std::fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
        let stem = fmu.file_stem().and_then(|s| s.to_str()).unwrap_or("fmu");
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let n = COUNT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("aem-fuzz-{}-{n}-{stem}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for i in 0..zip.len() {
            let mut entry = zip
                .by_index(i)
                .map_err(|e| format!("{}: {e}", fmu.display()))?;
            let Some(rel) = entry.enclosed_name() else {
                return Err(format!("{}: unsafe path {:?}", fmu.display(), entry.name()));
            };
            let out = dir.join(rel);
            if entry.is_dir() {
                std::fs::create_dir_all(&out).map_err(|e| e.to_string())?;
                continue;
            }
            if let Some(parent) = out.parent() {
                std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
            }
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).map_err(|e| e.to_string())?;
            std::fs::write(&out, bytes).map_err(|e| format!("{}: {e}", out.display()))?;
        }
        std::fs::create_dir_all(dir.join("resources")).map_err(|e| e.to_string())?;
        Ok(Unpacked { dir, owned: true })
    }
    /// A directory unzipped by another process (the parent of a case).
    pub fn existing(dir: PathBuf) -> Unpacked {
        Unpacked { dir, owned: false }
    }
    pub fn model_description(&self) -> Result<ModelDescription, String> {
        let path = self.dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        ModelDescription::parse(&xml)
    }
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        if self.owned {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// The loaded binary and what a master needs to instantiate it.
pub struct Loaded {
    pub lib: sys::Fmi2Binding,
    pub md: ModelDescription,
    pub guid: CString,
    pub resources: CString,
    pub callbacks: Box<sys::fmi2CallbackFunctions>,
}

/// The functions the fuzzer calls; a binary without one of them is refused at load.
const REQUIRED: &[&str] = &[
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2SetDebugLogging",
    "fmi2DoStep",
    "fmi2GetStatus",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
];

impl Loaded {
    pub fn load(unpacked: &Unpacked) -> Result<Loaded, String> {
        let md = unpacked.model_description()?;
        let so = unpacked
            .dir
            .join("binaries/linux64")
            .join(format!("{}.so", md.model_identifier));
        // SAFETY: loading a shared library runs its initializers; the FMU under test is
        // trusted to that extent (the whole point of the child process is to survive it).
        let lib =
            unsafe { sys::Fmi2Binding::new(&so) }.map_err(|e| format!("{}: {e}", so.display()))?;
        let missing: Vec<&str> = REQUIRED
            .iter()
            .copied()
            .filter(|f| !binding_has(&lib, f))
            .collect();
        if !missing.is_empty() {
            return Err(format!("{}: missing {}", so.display(), missing.join(", ")));
        }
        let resources = format!("file://{}/resources/", unpacked.dir.display());
        init_logger();
        Ok(Loaded {
            guid: CString::new(md.guid.clone()).map_err(|e| e.to_string())?,
            resources: CString::new(resources).map_err(|e| e.to_string())?,
            callbacks: Box::new(sys::fmi2CallbackFunctions {
                logger: Some(sys::logger::callback_logger_handler),
                allocateMemory: Some(alloc),
                freeMemory: Some(free),
                stepFinished: None,
                componentEnvironment: std::ptr::null_mut(),
            }),
            lib,
            md,
        })
    }
}

fn binding_has(lib: &sys::Fmi2Binding, name: &str) -> bool {
    match name {
        "fmi2Instantiate" => lib.fmi2Instantiate.is_ok(),
        "fmi2FreeInstance" => lib.fmi2FreeInstance.is_ok(),
        "fmi2SetupExperiment" => lib.fmi2SetupExperiment.is_ok(),
        "fmi2EnterInitializationMode" => lib.fmi2EnterInitializationMode.is_ok(),
        "fmi2ExitInitializationMode" => lib.fmi2ExitInitializationMode.is_ok(),
        "fmi2Terminate" => lib.fmi2Terminate.is_ok(),
        "fmi2Reset" => lib.fmi2Reset.is_ok(),
        "fmi2GetReal" => lib.fmi2GetReal.is_ok(),
        "fmi2GetInteger" => lib.fmi2GetInteger.is_ok(),
        "fmi2GetBoolean" => lib.fmi2GetBoolean.is_ok(),
        "fmi2GetString" => lib.fmi2GetString.is_ok(),
        "fmi2SetReal" => lib.fmi2SetReal.is_ok(),
        "fmi2SetInteger" => lib.fmi2SetInteger.is_ok(),
        "fmi2SetBoolean" => lib.fmi2SetBoolean.is_ok(),
        "fmi2SetString" => lib.fmi2SetString.is_ok(),
        "fmi2SetDebugLogging" => lib.fmi2SetDebugLogging.is_ok(),
        "fmi2DoStep" => lib.fmi2DoStep.is_ok(),
        "fmi2GetStatus" => lib.fmi2GetStatus.is_ok(),
        "fmi2GetFMUstate" => lib.fmi2GetFMUstate.is_ok(),
        "fmi2SetFMUstate" => lib.fmi2SetFMUstate.is_ok(),
        "fmi2FreeFMUstate" => lib.fmi2FreeFMUstate.is_ok(),
        "fmi2SerializedFMUstateSize" => lib.fmi2SerializedFMUstateSize.is_ok(),
        "fmi2SerializeFMUstate" => lib.fmi2SerializeFMUstate.is_ok(),
        "fmi2DeSerializeFMUstate" => lib.fmi2DeSerializeFMUstate.is_ok(),
        "fmi2GetDirectionalDerivative" => lib.fmi2GetDirectionalDerivative.is_ok(),
        "fmi2SetRealInputDerivatives" => lib.fmi2SetRealInputDerivatives.is_ok(),
        "fmi2GetRealOutputDerivatives" => lib.fmi2GetRealOutputDerivatives.is_ok(),
        _ => false,
    }
}

/// `allocateMemory`: zeroed memory from the system allocator, as the standard asks (calloc).
unsafe extern "C" fn alloc(nobj: usize, size: usize) -> *mut std::ffi::c_void {
    // SAFETY: calloc has no preconditions; a zero or overflowing request returns NULL or a
    // unique pointer, both of which the FMU must handle.
    unsafe { calloc(nobj, size) }
}

/// `freeMemory`: gives back what `alloc` handed out.
///
/// # Safety
/// `obj` is NULL or a pointer from [`alloc`] not yet freed (the FMU's obligation).
unsafe extern "C" fn free(obj: *mut std::ffi::c_void) {
    // SAFETY: see the function's safety section.
    unsafe { c_free(obj) }
}

unsafe extern "C" {
    fn calloc(nobj: usize, size: usize) -> *mut std::ffi::c_void;
    #[link_name = "free"]
    fn c_free(obj: *mut std::ffi::c_void);
}

/// Every message the FMU logged since the last [`take_log`].
static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

struct Recorder;

impl log::Log for Recorder {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        let line = format!("[{}] {}", record.level(), record.args());
        LOG.lock().unwrap_or_else(|e| e.into_inner()).push(line);
    }
    fn flush(&self) {}
}

static RECORDER: Recorder = Recorder;

fn init_logger() {
    if log::set_logger(&RECORDER).is_ok() {
        log::set_max_level(log::LevelFilter::Trace);
    }
}

/// Take the messages logged so far.
pub fn take_log() -> Vec<String> {
    std::mem::take(&mut *LOG.lock().unwrap_or_else(|e| e.into_inner()))
}
