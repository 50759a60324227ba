//! The co-simulation master: loads FMI 2.0 Co-Simulation FMUs with the `fmi` crate, connects
//! outputs to inputs as a [`SystemFile`] declares, and steps them on a fixed communication grid
//! t = start + n·h (never accumulated), Jacobi style: every FMU steps from the values all FMUs
//! had at the start of the step.
//!
//! A system file is checked against the FMUs' model descriptions before anything runs: unknown
//! FMUs or variables, a parameter of the wrong type, a connection that does not join an output
//! to an input of the same type, or an input fed twice is refused with a message naming it.
//!
//! FMU log messages reach the master through the `log` crate (the `fmi` crate's logger); they
//! are captured per thread and attached to the error of a failing call. A Discard with
//! `fmi2Terminated` ends the run at that step (ground impact); any other Discard, Error or Fatal
//! ends it with an error that names the FMU and the call. Rows written until then are kept.

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

use aem_fmu::import::Slave;
use aem_fmu::Status;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::schema::{Causality, ScalarVariableElement, Variability};
use fmi::traits::FmiImport;

use crate::system::{resolve_fmu_path, split_name, MetricSpec, ParamValue, SystemFile};

/// Variable types the master moves between FMUs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    /// The type of the fmi2Get*/fmi2Set* call that carries it (an Enumeration is an Integer).
    fn call_type(self) -> VarType {
        match self {
            VarType::Enumeration => VarType::Integer,
            t => t,
        }
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        };
        f.write_str(s)
    }
}

/// What the master knows of one model variable.
#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Option<Variability>,
}

/// An error of the master: the call that failed, why, and the FMU's log.
#[derive(Debug, Clone)]
pub struct MasterError {
    pub call: String,
    pub message: String,
    pub log: Vec<String>,
}

impl fmt::Display for MasterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.call, self.message)?;
        if !self.log.is_empty() {
            write!(f, "\nFMU log:")?;
            for l in &self.log {
                write!(f, "\n  {l}")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for MasterError {}

fn config_error(message: String) -> MasterError {
    MasterError {
        call: "system file".into(),
        message,
        log: vec![],
    }
}

thread_local! {
    static CAPTURED: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _m: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        let line = format!(
            "[{}] {}: {}",
            record.level(),
            record.target(),
            record.args()
        );
        CAPTURED.with(|c| {
            let mut c = c.borrow_mut();
            if c.len() < 10_000 {
                c.push(line);
            }
        });
    }
    fn flush(&self) {}
}

static CAPTURE: Capture = Capture;

/// Routes FMU log messages (and other `log` records) into the per-thread capture buffer. Does
/// nothing if another logger is already installed.
pub fn install_log_capture() {
    if log::set_logger(&CAPTURE).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
}

fn take_log() -> Vec<String> {
    CAPTURED.with(|c| std::mem::take(&mut *c.borrow_mut()))
}

/// One loaded FMU (not yet instantiated).
pub struct Unit {
    pub name: String,
    pub path: PathBuf,
    import: Fmi2Import,
    pub vars: Vec<VarInfo>,
    by_name: HashMap<String, usize>,
}

impl Unit {
    fn load(name: &str, path: &Path) -> Result<Unit, MasterError> {
        if !path.is_file() {
            return Err(config_error(format!(
                "fmus.{name}: FMU file {} does not exist",
                path.display()
            )));
        }
        let import: Fmi2Import = fmi::import::from_path(path).map_err(|e| {
            config_error(format!("fmus.{name}: cannot open {}: {e}", path.display()))
        })?;
        let md = import.model_description();
        if md.co_simulation.is_none() {
            return Err(config_error(format!(
                "fmus.{name}: {} is not a Co-Simulation FMU",
                path.display()
            )));
        }
        let mut vars = Vec::new();
        let mut by_name = HashMap::new();
        for sv in &md.model_variables.variables {
            let ty = match sv.elem {
                ScalarVariableElement::Real(_) => VarType::Real,
                ScalarVariableElement::Integer(_) => VarType::Integer,
                ScalarVariableElement::Boolean(_) => VarType::Boolean,
                ScalarVariableElement::String => VarType::String,
                ScalarVariableElement::Enumeration => VarType::Enumeration,
            };
            by_name.insert(sv.name.clone(), vars.len());
            vars.push(VarInfo {
                name: sv.name.clone(),
                vr: sv.value_reference,
                ty,
                causality: sv.causality.clone(),
                variability: sv.variability.clone(),
            });
        }
        Ok(Unit {
            name: name.to_string(),
            path: path.to_path_buf(),
            import,
            vars,
            by_name,
        })
    }

    /// The variable called `name`.
    pub fn var(&self, name: &str) -> Option<&VarInfo> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }
}

/// A connection resolved to value references.
#[derive(Debug, Clone)]
struct Link {
    from: (usize, u32),
    to: (usize, u32),
    ty: VarType,
}

/// Consecutive connections (in the system file's order) of one type from one FMU to another:
/// one fmi2Get* and one fmi2Set* call carry them all. The values are the same as link by link:
/// a set on `to` cannot change an output of `from` (`from != to`) read later in the group.
#[derive(Debug, Clone)]
struct LinkGroup {
    from: usize,
    to: usize,
    ty: VarType,
    from_vrs: Vec<u32>,
    to_vrs: Vec<u32>,
}

fn max_output_derivative_order(u: &Unit) -> u32 {
    u.import
        .model_description()
        .co_simulation
        .as_ref()
        .and_then(|c| c.max_output_derivative_order)
        .unwrap_or(0)
}

fn can_interpolate_inputs(u: &Unit) -> bool {
    u.import
        .model_description()
        .co_simulation
        .as_ref()
        .and_then(|c| c.can_interpolate_inputs)
        .unwrap_or(false)
}

/// Link groups by the topological rank of their source FMU (Kahn's algorithm over the
/// connection graph, ties in unit order; FMUs on a cycle come last, in unit order), stable.
fn init_order(groups: &[LinkGroup], n_units: usize) -> Vec<usize> {
    let mut indegree = vec![0usize; n_units];
    let mut edges: Vec<(usize, usize)> = groups
        .iter()
        .filter(|g| g.from != g.to)
        .map(|g| (g.from, g.to))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    for &(_, to) in &edges {
        indegree[to] += 1;
    }
    let mut rank = vec![usize::MAX; n_units];
    let mut next = 0;
    loop {
        let Some(u) = (0..n_units).find(|&u| rank[u] == usize::MAX && indegree[u] == 0) else {
            break;
        };
        rank[u] = next;
        next += 1;
        for &(from, to) in &edges {
            if from == u {
                indegree[to] -= 1;
            }
        }
    }
    let mut order: Vec<usize> = (0..groups.len()).collect();
    order.sort_by_key(|&i| (rank[groups[i].from], groups[i].from));
    order
}

fn group_links(links: &[Link]) -> Vec<LinkGroup> {
    let mut groups: Vec<LinkGroup> = Vec::new();
    for l in links {
        let ty = l.ty.call_type();
        match groups.last_mut() {
            Some(g) if g.from == l.from.0 && g.to == l.to.0 && g.ty == ty && g.from != g.to => {
                g.from_vrs.push(l.from.1);
                g.to_vrs.push(l.to.1);
            }
            _ => groups.push(LinkGroup {
                from: l.from.0,
                to: l.to.0,
                ty,
                from_vrs: vec![l.from.1],
                to_vrs: vec![l.to.1],
            }),
        }
    }
    groups
}

/// The metric variables of one FMU and type, read with one fmi2Get* call after each step into
/// their value slots.
#[derive(Debug, Clone)]
struct ReadGroup {
    unit: usize,
    ty: VarType,
    vrs: Vec<u32>,
    names: Vec<String>,
    slots: Vec<usize>,
}

/// Value slots of every metric variable (deduplicated) and the grouped reads that fill them.
/// Metric k reads its variables from `slots[k]` (the second for `AtFall` only).
#[derive(Debug, Clone, Default)]
struct MetricReads {
    groups: Vec<ReadGroup>,
    slots: Vec<[usize; 2]>,
    n_values: usize,
}

fn metric_reads(metrics: &[(String, Metric)]) -> MetricReads {
    let mut r = MetricReads::default();
    let mut index: HashMap<(usize, u32, u8), usize> = HashMap::new();
    let mut slot_of = |r: &mut MetricReads, u: usize, v: &VarInfo| -> usize {
        let ty = v.ty.call_type();
        let key = (u, v.vr, ty as u8);
        if let Some(&k) = index.get(&key) {
            return k;
        }
        let k = r.n_values;
        r.n_values += 1;
        index.insert(key, k);
        match r.groups.iter_mut().find(|g| g.unit == u && g.ty == ty) {
            Some(g) => {
                g.vrs.push(v.vr);
                g.names.push(v.name.clone());
                g.slots.push(k);
            }
            None => r.groups.push(ReadGroup {
                unit: u,
                ty,
                vrs: vec![v.vr],
                names: vec![v.name.clone()],
                slots: vec![k],
            }),
        }
        k
    };
    for (_, m) in metrics {
        let none = usize::MAX;
        let s = match m {
            Metric::Final(u, v)
            | Metric::Max(u, v)
            | Metric::MaxUntil(_, u, v)
            | Metric::Min(u, v)
            | Metric::FirstTrue(u, v) => [slot_of(&mut r, *u, v), none],
            Metric::Terminated(_) => [none, none],
            Metric::AtFall(cu, cv, wu, wv) => [slot_of(&mut r, *cu, cv), slot_of(&mut r, *wu, wv)],
        };
        r.slots.push(s);
    }
    r
}

#[derive(Debug, Clone)]
enum Metric {
    Final(usize, VarInfo),
    Max(usize, VarInfo),
    MaxUntil(f64, usize, VarInfo),
    Min(usize, VarInfo),
    FirstTrue(usize, VarInfo),
    Terminated(usize),
    /// (condition unit, condition var, unit, var, condition seen true)
    AtFall(usize, VarInfo, usize, VarInfo),
}

/// Checks that `pname` of `u` can be set before initialisation to `value`.
pub fn check_parameter(u: &Unit, pname: &str, value: &ParamValue) -> Result<(), MasterError> {
    let name = &u.name;
    let what = format!("fmus.{name}.parameters.{pname}");
    let v = u
        .var(pname)
        .ok_or_else(|| config_error(format!("{what}: FMU '{name}' has no variable '{pname}'")))?;
    if !matches!(v.causality, Causality::Parameter | Causality::Input) {
        return Err(config_error(format!(
            "{what}: '{pname}' has causality {:?}, not a parameter or input",
            v.causality
        )));
    }
    let ok = matches!(
        (v.ty, value),
        (VarType::Real, ParamValue::Real(_) | ParamValue::Int(_))
            | (VarType::Integer | VarType::Enumeration, ParamValue::Int(_))
            | (VarType::Boolean, ParamValue::Bool(_))
            | (VarType::String, ParamValue::Str(_))
    );
    if !ok {
        return Err(config_error(format!(
            "{what}: '{pname}' is a {} variable, got {value:?}",
            v.ty
        )));
    }
    Ok(())
}

/// Parameter values that replace or add to the system file's, per FMU instance.
pub type Overrides = BTreeMap<String, BTreeMap<String, ParamValue>>;

/// A system checked against its FMUs, ready to run.
pub struct Prepared {
    pub system: SystemFile,
    pub units: Vec<Unit>,
    links: Vec<LinkGroup>,
    /// The link groups in the order they are propagated in Initialization Mode: by the
    /// topological order of their source FMU (sources first), so that a chain
    /// A -> B -> C reaches C with B's initial outputs computed from A's.
    init_order: Vec<usize>,
    /// The Real connections carried with their first derivative as well
    /// (`experiment.input_interpolation`, a source with `maxOutputDerivativeOrder` >= 1, a
    /// target with `canInterpolateInputs`, both continuous).
    derivative_links: Vec<LinkGroup>,
    metrics: Vec<(String, Metric)>,
    /// For each metric in name order (the order of `RunOutcome::metrics`), its index in
    /// `metrics`.
    metric_by_name: Vec<usize>,
    reads: MetricReads,
}

/// Loads every FMU of the system and checks names, types and causalities.
pub fn prepare(system: SystemFile, system_dir: &Path) -> Result<Prepared, MasterError> {
    let mut units = Vec::new();
    for (name, entry) in &system.fmus {
        units.push(Unit::load(name, &resolve_fmu_path(entry, system_dir))?);
    }
    let index: HashMap<&str, usize> = units
        .iter()
        .enumerate()
        .map(|(i, u)| (u.name.as_str(), i))
        .collect();
    let lookup = |what: &str, full: &str| -> Result<(usize, VarInfo), MasterError> {
        let (inst, var) = split_name(full).map_err(|e| config_error(format!("{what}: {e}")))?;
        let &ui = index.get(inst.as_str()).ok_or_else(|| {
            config_error(format!(
                "{what}: no FMU instance named '{inst}' (in '{full}')"
            ))
        })?;
        let v = units[ui].var(&var).ok_or_else(|| {
            config_error(format!(
                "{what}: FMU '{inst}' has no variable '{var}' (in '{full}')"
            ))
        })?;
        Ok((ui, v.clone()))
    };

    // Parameters: the variable exists, can be set before initialisation, and the value fits.
    for (name, entry) in &system.fmus {
        let u = &units[index[name.as_str()]];
        for (pname, value) in &entry.parameters {
            check_parameter(u, pname, value)?;
        }
    }

    // Connections: output → input, same type, each input fed once.
    let mut links = Vec::new();
    let mut derivative_links = Vec::new();
    let mut fed: HashMap<(usize, u32), String> = HashMap::new();
    for (k, c) in system.connections.iter().enumerate() {
        let what = format!("connections[{k}] ({} -> {})", c.from, c.to);
        let (fu, fv) = lookup(&what, &c.from)?;
        let (tu, tv) = lookup(&what, &c.to)?;
        if fv.causality != Causality::Output {
            return Err(config_error(format!(
                "{what}: '{}' has causality {:?}; a connection starts at an output",
                c.from, fv.causality
            )));
        }
        if tv.causality != Causality::Input {
            return Err(config_error(format!(
                "{what}: '{}' has causality {:?}; a connection ends at an input",
                c.to, tv.causality
            )));
        }
        if fv.ty != tv.ty {
            return Err(config_error(format!(
                "{what}: incompatible types, {} is {} but {} is {}",
                c.from, fv.ty, c.to, tv.ty
            )));
        }
        if matches!(fv.ty, VarType::String) {
            return Err(config_error(format!(
                "{what}: String connections are not supported"
            )));
        }
        if let Some(prev) = fed.insert((tu, tv.vr), c.from.clone()) {
            return Err(config_error(format!(
                "{what}: input '{}' is already fed by '{prev}'",
                c.to
            )));
        }
        if let Some(p) = system.fmus[&units[tu].name].parameters.get(&tv.name) {
            return Err(config_error(format!(
                "{what}: input '{}' is connected and also set to {p:?}",
                c.to
            )));
        }
        let link = Link {
            from: (fu, fv.vr),
            to: (tu, tv.vr),
            ty: fv.ty,
        };
        // First-order coupling where both sides can: the source's output derivative at the
        // communication point becomes the target's input derivative for the step.
        if system.experiment.input_interpolation
            && fv.ty == VarType::Real
            && matches!(fv.variability, None | Some(Variability::Continuous))
            && matches!(tv.variability, None | Some(Variability::Continuous))
            && max_output_derivative_order(&units[fu]) >= 1
            && can_interpolate_inputs(&units[tu])
        {
            derivative_links.push(link.clone());
        }
        links.push(link);
    }

    let mut metrics = Vec::new();
    for (name, text) in &system.metrics {
        let spec = MetricSpec::parse(name, text).map_err(config_error)?;
        let what = format!("metrics.{name}");
        let m = match spec {
            MetricSpec::Terminated(inst) => {
                Metric::Terminated(*index.get(inst.as_str()).ok_or_else(|| {
                    config_error(format!("{what}: no FMU instance named '{inst}'"))
                })?)
            }
            MetricSpec::MaxUntil(t, i, v) => {
                let (ui, var) = lookup(&what, &format!("{i}.{v}"))?;
                if !matches!(var.ty, VarType::Real | VarType::Integer | VarType::Boolean) {
                    return Err(config_error(format!(
                        "{what}: '{i}.{v}' is {}, not numeric",
                        var.ty
                    )));
                }
                Metric::MaxUntil(t, ui, var)
            }
            MetricSpec::AtFall(ci, cv, wi, wv) => {
                let (cu, cvar) = lookup(&what, &format!("{ci}.{cv}"))?;
                let (wu, wvar) = lookup(&what, &format!("{wi}.{wv}"))?;
                if cvar.ty != VarType::Boolean {
                    return Err(config_error(format!(
                        "{what}: at_fall needs a Boolean condition, '{ci}.{cv}' is {}",
                        cvar.ty
                    )));
                }
                if !matches!(wvar.ty, VarType::Real | VarType::Integer | VarType::Boolean) {
                    return Err(config_error(format!(
                        "{what}: '{wi}.{wv}' is {}, not numeric",
                        wvar.ty
                    )));
                }
                Metric::AtFall(cu, cvar, wu, wvar)
            }
            MetricSpec::Final(i, v)
            | MetricSpec::Max(i, v)
            | MetricSpec::Min(i, v)
            | MetricSpec::FirstTrue(i, v) => {
                let (ui, var) = lookup(&what, &format!("{i}.{v}"))?;
                let first_true = text.starts_with("first_true:");
                if first_true && var.ty != VarType::Boolean {
                    return Err(config_error(format!(
                        "{what}: first_true needs a Boolean, '{i}.{v}' is {}",
                        var.ty
                    )));
                }
                if !first_true
                    && !matches!(var.ty, VarType::Real | VarType::Integer | VarType::Boolean)
                {
                    return Err(config_error(format!(
                        "{what}: '{i}.{v}' is {}, not numeric",
                        var.ty
                    )));
                }
                match text.split(':').next().unwrap() {
                    "final" => Metric::Final(ui, var),
                    "max" => Metric::Max(ui, var),
                    "min" => Metric::Min(ui, var),
                    _ => Metric::FirstTrue(ui, var),
                }
            }
        };
        metrics.push((name.clone(), m));
    }
    let mut metric_by_name: Vec<usize> = (0..metrics.len()).collect();
    metric_by_name.sort_by(|&a, &b| metrics[a].0.cmp(&metrics[b].0));
    let reads = metric_reads(&metrics);
    let links = group_links(&links);
    Ok(Prepared {
        system,
        init_order: init_order(&links, units.len()),
        units,
        links,
        derivative_links: group_links(&derivative_links),
        metrics,
        metric_by_name,
        reads,
    })
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Metric values (None: not reached / not defined).
    pub metrics: BTreeMap<String, Option<f64>>,
    /// Communication time reached.
    pub final_time: f64,
    /// The FMU that ended the run and its last successful time, if one did.
    pub terminated_by: Option<(String, f64)>,
    pub steps: u64,
    /// The error that ended the run early, if any (rows written before it are kept).
    pub error: Option<MasterError>,
}

struct Live {
    inst: Slave,
    reals: Vec<u32>,
    ints: Vec<u32>,
    bools: Vec<u32>,
    real_buf: Vec<f64>,
    int_buf: Vec<i32>,
    bool_buf: Vec<i32>,
}

fn fmi_call<T>(unit: &str, call: &str, r: Result<T, Status>) -> Result<T, MasterError> {
    r.map_err(|e| MasterError {
        call: format!("{unit}: {call}"),
        message: format!("returned {e}"),
        log: take_log(),
    })
}

impl Prepared {
    /// CSV header: time and every non-String variable of every FMU, as `instance.variable`.
    pub fn csv_header(&self) -> String {
        let mut cols = vec!["time".to_string()];
        for u in &self.units {
            for ty in [VarType::Real, VarType::Integer, VarType::Boolean] {
                for v in u.vars.iter().filter(|v| {
                    v.ty == ty || (ty == VarType::Integer && v.ty == VarType::Enumeration)
                }) {
                    cols.push(format!("{}.{}", u.name, v.name));
                }
            }
        }
        cols.join(",")
    }

    /// Runs the system. `csv` receives the header and one row every output interval (and at
    /// the end); `progress` is called with the fraction done.
    pub fn run(&self, csv: Option<&mut dyn Write>, progress: impl FnMut(f64)) -> RunOutcome {
        self.run_with(&Overrides::new(), csv, progress)
    }

    /// Checks overrides against the FMUs (names, causality, types).
    pub fn check_overrides(&self, overrides: &Overrides) -> Result<(), MasterError> {
        for (inst, params) in overrides {
            let u = self
                .units
                .iter()
                .find(|u| &u.name == inst)
                .ok_or_else(|| config_error(format!("no FMU instance named '{inst}'")))?;
            for (p, v) in params {
                check_parameter(u, p, v)?;
            }
        }
        Ok(())
    }

    /// Like [`Prepared::run`], with parameter overrides (checked first).
    pub fn run_with(
        &self,
        overrides: &Overrides,
        csv: Option<&mut dyn Write>,
        mut progress: impl FnMut(f64),
    ) -> RunOutcome {
        install_log_capture();
        take_log();
        let mut outcome = RunOutcome {
            metrics: self
                .metrics
                .iter()
                .map(|(n, _)| (n.clone(), None))
                .collect(),
            final_time: self.system.experiment.start_time,
            terminated_by: None,
            steps: 0,
            error: None,
        };
        let mut csv = csv;
        if let Err(e) = self.check_overrides(overrides) {
            outcome.error = Some(e);
            return outcome;
        }
        if let Err(e) = self.run_inner(overrides, &mut csv, &mut outcome, &mut progress) {
            outcome.error = Some(e);
        }
        if let Some(w) = csv.as_mut() {
            let _ = w.flush();
        }
        outcome
    }

    fn instantiate(&self, overrides: &Overrides) -> Result<Vec<Live>, MasterError> {
        let exp = &self.system.experiment;
        let mut lives = Vec::new();
        for u in &self.units {
            let failed = |e: String| MasterError {
                call: format!("{}: fmi2Instantiate", u.name),
                message: format!("failed: {e}"),
                log: take_log(),
            };
            let md = u.import.model_description();
            let id = md
                .co_simulation
                .as_ref()
                .map(|c| c.model_identifier.clone())
                .unwrap_or_default();
            let binding = u.import.binding(&id).map_err(|e| failed(e.to_string()))?;
            let inst = Slave::instantiate(
                binding,
                &u.name,
                &md.guid,
                &u.import.canonical_resource_path_string(),
                true,
            )
            .map_err(failed)?;
            let pick = |f: &dyn Fn(VarType) -> bool| {
                u.vars
                    .iter()
                    .filter(|v| f(v.ty))
                    .map(|v| v.vr)
                    .collect::<Vec<_>>()
            };
            let reals = pick(&|t| t == VarType::Real);
            let ints = pick(&|t| matches!(t, VarType::Integer | VarType::Enumeration));
            let bools = pick(&|t| t == VarType::Boolean);
            let mut live = Live {
                inst,
                real_buf: vec![0.0; reals.len()],
                int_buf: vec![0; ints.len()],
                bool_buf: vec![0; bools.len()],
                reals,
                ints,
                bools,
            };
            fmi_call(
                &u.name,
                "fmi2SetupExperiment",
                live.inst
                    .setup_experiment(exp.tolerance, exp.start_time, Some(exp.stop_time)),
            )?;
            let mut params = self.system.fmus[&u.name].parameters.clone();
            if let Some(o) = overrides.get(&u.name) {
                params.extend(o.iter().map(|(k, v)| (k.clone(), v.clone())));
            }
            for (pname, value) in &params {
                let v = u.var(pname).expect("checked in prepare");
                let call = format!("fmi2Set{}({pname})", v.ty);
                let r = match (v.ty, value) {
                    (VarType::Real, ParamValue::Real(x)) => live.inst.set_real(&[v.vr], &[*x]),
                    (VarType::Real, ParamValue::Int(x)) => {
                        live.inst.set_real(&[v.vr], &[*x as f64])
                    }
                    (VarType::Integer | VarType::Enumeration, ParamValue::Int(x)) => {
                        let x = i32::try_from(*x).map_err(|_| {
                            config_error(format!(
                                "fmus.{}.parameters.{pname}: {x} does not fit a 32-bit Integer",
                                u.name
                            ))
                        })?;
                        live.inst.set_integer(&[v.vr], &[x])
                    }
                    (VarType::Boolean, ParamValue::Bool(b)) => {
                        live.inst.set_boolean(&[v.vr], &[*b as i32])
                    }
                    (VarType::String, ParamValue::Str(s)) => {
                        if s.contains('\0') {
                            return Err(config_error(format!(
                                "fmus.{}.parameters.{pname}: contains a NUL byte",
                                u.name
                            )));
                        }
                        live.inst.set_string(&[v.vr], &[s.as_str()])
                    }
                    _ => unreachable!("checked in prepare"),
                };
                fmi_call(&u.name, &call, r)?;
            }
            fmi_call(
                &u.name,
                "fmi2EnterInitializationMode",
                live.inst.enter_initialization_mode(),
            )?;
            lives.push(live);
        }
        // As OMSimulator and other masters that solve the initial system: outputs read in
        // Initialization Mode are set on the connected inputs before anyone exits, so every
        // FMU initializes with its inputs (and the metrics at the start time see them).
        let (mut reals, mut ints) = (Vec::new(), Vec::new());
        self.propagate_groups(&mut lives, &mut reals, &mut ints, &self.init_order)?;
        for (u, live) in self.units.iter().zip(lives.iter_mut()) {
            fmi_call(
                &u.name,
                "fmi2ExitInitializationMode",
                live.inst.exit_initialization_mode(),
            )?;
        }
        Ok(lives)
    }

    fn propagate(
        &self,
        lives: &mut [Live],
        reals: &mut Vec<f64>,
        ints: &mut Vec<i32>,
    ) -> Result<(), MasterError> {
        for g in &self.links {
            self.pass(g, lives, reals, ints)?;
        }
        for g in &self.derivative_links {
            let (src, dst) = (&self.units[g.from].name, &self.units[g.to].name);
            reals.resize(g.from_vrs.len(), 0.0);
            fmi_call(
                src,
                "fmi2GetRealOutputDerivatives",
                lives[g.from]
                    .inst
                    .get_real_output_derivatives(&g.from_vrs, 1, reals),
            )?;
            fmi_call(
                dst,
                "fmi2SetRealInputDerivatives",
                lives[g.to]
                    .inst
                    .set_real_input_derivatives(&g.to_vrs, 1, reals),
            )?;
        }
        Ok(())
    }

    /// Whether connection values carry their first derivatives (see `derivative_links`).
    pub fn interpolates_inputs(&self) -> bool {
        !self.derivative_links.is_empty()
    }

    /// [`Prepared::propagate`] of the groups `order` (indices into the link groups).
    fn propagate_groups(
        &self,
        lives: &mut [Live],
        reals: &mut Vec<f64>,
        ints: &mut Vec<i32>,
        order: &[usize],
    ) -> Result<(), MasterError> {
        for &i in order {
            self.pass(&self.links[i], lives, reals, ints)?;
        }
        Ok(())
    }

    /// One link group: one fmi2Get* from the source, one fmi2Set* into the target.
    fn pass(
        &self,
        g: &LinkGroup,
        lives: &mut [Live],
        reals: &mut Vec<f64>,
        ints: &mut Vec<i32>,
    ) -> Result<(), MasterError> {
        {
            let (src, dst) = (&self.units[g.from].name, &self.units[g.to].name);
            let n = g.from_vrs.len();
            // One fmi2Get* from the source, one fmi2Set* into the target, through `buf`.
            macro_rules! pass {
                ($buf:expr, $zero:expr, $get:ident, $set:ident, $gname:literal, $sname:literal) => {{
                    $buf.resize(n, $zero);
                    fmi_call(src, $gname, lives[g.from].inst.$get(&g.from_vrs, $buf))?;
                    fmi_call(dst, $sname, lives[g.to].inst.$set(&g.to_vrs, $buf))?;
                }};
            }
            match g.ty {
                VarType::Real => {
                    pass!(reals, 0.0, get_real, set_real, "fmi2GetReal", "fmi2SetReal")
                }
                VarType::Integer | VarType::Enumeration => pass!(
                    ints,
                    0,
                    get_integer,
                    set_integer,
                    "fmi2GetInteger",
                    "fmi2SetInteger"
                ),
                VarType::Boolean => pass!(
                    ints,
                    0,
                    get_boolean,
                    set_boolean,
                    "fmi2GetBoolean",
                    "fmi2SetBoolean"
                ),
                VarType::String => unreachable!("refused in prepare"),
            }
        }
        Ok(())
    }

    fn write_row(&self, w: &mut dyn Write, t: f64, lives: &mut [Live]) -> Result<(), MasterError> {
        let io = |e: std::io::Error| MasterError {
            call: "writing the CSV".into(),
            message: e.to_string(),
            log: vec![],
        };
        write!(w, "{t}").map_err(io)?;
        for (u, live) in self.units.iter().zip(lives.iter_mut()) {
            let Live {
                inst,
                reals,
                ints,
                bools,
                real_buf,
                int_buf,
                bool_buf,
            } = live;
            if !reals.is_empty() {
                fmi_call(&u.name, "fmi2GetReal", inst.get_real(reals, real_buf))?;
            }
            if !ints.is_empty() {
                fmi_call(&u.name, "fmi2GetInteger", inst.get_integer(ints, int_buf))?;
            }
            if !bools.is_empty() {
                fmi_call(&u.name, "fmi2GetBoolean", inst.get_boolean(bools, bool_buf))?;
            }
            for x in real_buf.iter() {
                write!(w, ",{x}").map_err(io)?;
            }
            for x in int_buf.iter() {
                write!(w, ",{x}").map_err(io)?;
            }
            for x in bool_buf.iter() {
                write!(w, ",{}", (*x != 0) as i32).map_err(io)?;
            }
        }
        writeln!(w).map_err(io)
    }

    /// `cond_prev` holds, per metric, the previous value of an `at_fall` condition.
    /// Reads every metric variable (one call per FMU and type) into `values`.
    fn read_metric_values(
        &self,
        lives: &mut [Live],
        values: &mut [f64],
        reals: &mut Vec<f64>,
        ints: &mut Vec<i32>,
    ) -> Result<(), MasterError> {
        for g in &self.reads.groups {
            let inst = &mut lives[g.unit].inst;
            let n = g.vrs.len();
            let (call, r) = match g.ty {
                VarType::Real => {
                    reals.resize(n, 0.0);
                    ("fmi2GetReal", inst.get_real(&g.vrs, reals))
                }
                VarType::Boolean => {
                    ints.resize(n, 0);
                    ("fmi2GetBoolean", inst.get_boolean(&g.vrs, ints))
                }
                _ => {
                    ints.resize(n, 0);
                    ("fmi2GetInteger", inst.get_integer(&g.vrs, ints))
                }
            };
            r.map_err(|e| MasterError {
                call: format!(
                    "{}: {call}({})",
                    self.units[g.unit].name,
                    g.names.join(", ")
                ),
                message: format!("returned {e}"),
                log: take_log(),
            })?;
            for (i, &k) in g.slots.iter().enumerate() {
                values[k] = match g.ty {
                    VarType::Real => reals[i],
                    VarType::Boolean => (ints[i] != 0) as i32 as f64,
                    _ => ints[i] as f64,
                };
            }
        }
        Ok(())
    }

    fn update_metrics(&self, t: f64, values: &[f64], out: &mut RunOutcome, cond_prev: &mut [bool]) {
        debug_assert_eq!(out.metrics.len(), self.metrics.len());
        for (slot, &k) in out.metrics.values_mut().zip(&self.metric_by_name) {
            let [a, b] = self.reads.slots[k];
            match &self.metrics[k].1 {
                Metric::Final(..) => *slot = Some(values[a]),
                Metric::Max(..) => {
                    let x = values[a];
                    *slot = Some(slot.map_or(x, |s| s.max(x)));
                }
                Metric::MaxUntil(until, ..) => {
                    if t <= *until {
                        let x = values[a];
                        *slot = Some(slot.map_or(x, |s| s.max(x)));
                    }
                }
                Metric::Min(..) => {
                    let x = values[a];
                    *slot = Some(slot.map_or(x, |s| s.min(x)));
                }
                Metric::FirstTrue(..) => {
                    if slot.is_none() && values[a] != 0.0 {
                        *slot = Some(t);
                    }
                }
                Metric::Terminated(u) => {
                    if let Some((who, tl)) = &out.terminated_by {
                        if who == &self.units[*u].name {
                            *slot = Some(*tl);
                        }
                    }
                }
                Metric::AtFall(..) => {
                    let c = values[a] != 0.0;
                    if slot.is_none() && cond_prev[k] && !c {
                        *slot = Some(values[b]);
                    }
                    cond_prev[k] = c;
                }
            }
        }
    }

    fn run_inner(
        &self,
        overrides: &Overrides,
        csv: &mut Option<&mut dyn Write>,
        out: &mut RunOutcome,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(), MasterError> {
        let exp = &self.system.experiment;
        let mut lives = self.instantiate(overrides)?;
        let io = |e: std::io::Error| MasterError {
            call: "writing the CSV".into(),
            message: e.to_string(),
            log: vec![],
        };
        if let Some(w) = csv.as_mut() {
            writeln!(w, "{}", self.csv_header()).map_err(io)?;
            self.write_row(*w, exp.start_time, &mut lives)?;
        }
        let mut cond_prev = vec![false; self.metrics.len()];
        let (mut reals, mut ints) = (Vec::new(), Vec::new());
        let mut values = vec![0.0; self.reads.n_values];
        self.read_metric_values(&mut lives, &mut values, &mut reals, &mut ints)?;
        self.update_metrics(exp.start_time, &values, out, &mut cond_prev);
        let span = exp.stop_time - exp.start_time;
        let ratio = span / exp.step_size;
        let n_steps = if (ratio - ratio.round()).abs() < 1e-9 * ratio.max(1.0) {
            ratio.round() as u64
        } else {
            ratio.ceil() as u64
        };
        let report_every = (n_steps / 100).max(1);
        for n in 0..n_steps {
            let t = exp.start_time + n as f64 * exp.step_size;
            let t_next = if n + 1 == n_steps {
                exp.stop_time
            } else {
                exp.start_time + (n + 1) as f64 * exp.step_size
            };
            let h = t_next - t;
            self.propagate(&mut lives, &mut reals, &mut ints)?;
            for (u, live) in self.units.iter().zip(lives.iter_mut()) {
                match live.inst.do_step(t, h, true) {
                    Ok(_) => {}
                    Err(Status::Discard) => {
                        let call = format!("fmi2DoStep(t = {t}, h = {h})");
                        let terminated = fmi_call(
                            &u.name,
                            "fmi2GetBooleanStatus(fmi2Terminated)",
                            live.inst.terminated(),
                        )?;
                        if !terminated {
                            return Err(MasterError {
                                call: format!("{}: {call}", u.name),
                                message: "returned fmi2Discard without terminating (a fixed-step master cannot retry)".into(),
                                log: take_log(),
                            });
                        }
                        let tl = fmi_call(
                            &u.name,
                            "fmi2GetRealStatus(fmi2LastSuccessfulTime)",
                            live.inst.last_successful_time(),
                        )?;
                        if out.terminated_by.is_none() {
                            out.terminated_by = Some((u.name.clone(), tl));
                        }
                    }
                    Err(e) => {
                        return Err(MasterError {
                            call: format!("{}: fmi2DoStep(t = {t}, h = {h})", u.name),
                            message: format!("returned {e}"),
                            log: take_log(),
                        })
                    }
                }
            }
            out.steps = n + 1;
            out.final_time = t_next;
            self.read_metric_values(&mut lives, &mut values, &mut reals, &mut ints)?;
            self.update_metrics(t_next, &values, out, &mut cond_prev);
            let last = n + 1 == n_steps || out.terminated_by.is_some();
            if let Some(w) = csv.as_mut() {
                if self.system.writes_row(n + 1, t_next) || last {
                    self.write_row(*w, t_next, &mut lives)?;
                }
            }
            if (n + 1) % report_every == 0 {
                progress((n + 1) as f64 / n_steps as f64);
            }
            if last {
                break;
            }
        }
        for (u, live) in self.units.iter().zip(lives.iter_mut()) {
            // A terminated FMU may refuse further calls in some implementations; ignore.
            let _ = u;
            let _ = live.inst.terminate();
        }
        take_log();
        Ok(())
    }
}

/// Loads, checks and runs a system file.
pub fn run_file(
    path: &Path,
    csv: Option<&mut dyn Write>,
    progress: impl FnMut(f64),
) -> Result<RunOutcome, MasterError> {
    let system = SystemFile::load(path).map_err(config_error)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let prepared = prepare(system, dir)?;
    Ok(prepared.run(csv, progress))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(from: (usize, u32), to: (usize, u32), ty: VarType) -> Link {
        Link { from, to, ty }
    }

    /// Initialization Mode propagates sources first: a chain listed backwards (power <- thermal
    /// <- entry, units 2 <- 1 <- 0 written as 1 -> 2 before 0 -> 1) is reordered; the FMUs of a
    /// cycle (3 <-> 4) come last, in unit order, after everything that feeds them.
    #[test]
    fn initialization_propagates_sources_first() {
        let g = group_links(&[
            link((1, 1), (2, 10), VarType::Real),
            link((0, 2), (1, 11), VarType::Real),
            link((4, 3), (3, 12), VarType::Real),
            link((3, 4), (4, 13), VarType::Real),
            link((0, 5), (3, 14), VarType::Real),
        ]);
        let order = init_order(&g, 5);
        let from: Vec<usize> = order.iter().map(|&i| g[i].from).collect();
        assert_eq!(from, vec![0, 0, 1, 3, 4]);
        assert_eq!(order[..2], [1, 4]);
    }

    /// Consecutive links of one type between one pair of FMUs share a call; a change of pair or
    /// type, or a link back into the same FMU, starts a new group; the order is kept.
    #[test]
    fn links_are_grouped_by_consecutive_pairs() {
        let links = [
            link((0, 1), (1, 10), VarType::Real),
            link((0, 2), (1, 11), VarType::Real),
            link((0, 3), (2, 20), VarType::Boolean),
            link((1, 4), (2, 21), VarType::Real),
            link((0, 5), (1, 12), VarType::Real),
            link((2, 6), (2, 22), VarType::Real),
            link((2, 7), (2, 23), VarType::Real),
            link((0, 8), (2, 24), VarType::Enumeration),
            link((0, 9), (2, 25), VarType::Integer),
        ];
        let g = group_links(&links);
        let shape: Vec<(usize, usize, Vec<u32>, Vec<u32>)> = g
            .iter()
            .map(|g| (g.from, g.to, g.from_vrs.clone(), g.to_vrs.clone()))
            .collect();
        assert_eq!(
            shape,
            vec![
                (0, 1, vec![1, 2], vec![10, 11]),
                (0, 2, vec![3], vec![20]),
                (1, 2, vec![4], vec![21]),
                (0, 1, vec![5], vec![12]),
                (2, 2, vec![6], vec![22]),
                (2, 2, vec![7], vec![23]),
                (0, 2, vec![8, 9], vec![24, 25]),
            ]
        );
        assert_eq!(g[1].ty, VarType::Boolean);
        assert_eq!(g[6].ty, VarType::Integer);
    }
}
