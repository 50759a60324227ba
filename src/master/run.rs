//! The stepping loop: instantiate, initialize (outputs propagated sources first), then step
//! every FMU on the fixed communication grid, Jacobi style, reading the metrics and writing
//! CSV rows.

use std::collections::BTreeMap;
use std::io::Write;

use aem_fmu::import::Slave;
use aem_fmu::Status;
use fmi::traits::FmiImport;

use crate::system::ParamValue;

use super::links::LinkGroup;
use super::log_capture::{install_log_capture, take_log};
use super::output::{csv_error, CsvWriter};
use super::types::{config_error, MasterError, VarType};
use super::{check_parameter, Overrides, Prepared};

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

/// One instantiated FMU.
pub(crate) struct Live {
    pub inst: Slave,
}

/// Scratch space of a run: values moved between FMUs, and a CSV row.
#[derive(Default)]
pub(crate) struct Buffers {
    pub reals: Vec<f64>,
    pub ints: Vec<i32>,
    pub row: csv::ByteRecord,
}

pub(crate) fn fmi_call<T>(unit: &str, call: &str, r: Result<T, Status>) -> Result<T, MasterError> {
    r.map_err(|e| MasterError {
        call: format!("{unit}: {call}"),
        message: format!("returned {e}"),
        log: take_log(),
    })
}

impl Prepared {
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
                .names()
                .iter()
                .map(|n| (n.clone(), None))
                .collect(),
            final_time: self.system.experiment.start_time,
            terminated_by: None,
            steps: 0,
            error: None,
        };
        if let Err(e) = self.check_overrides(overrides) {
            outcome.error = Some(e);
            return outcome;
        }
        let mut csv = csv.map(crate::table::writer);
        if let Err(e) = self.run_inner(overrides, csv.as_mut(), &mut outcome, &mut progress) {
            outcome.error = Some(e);
        }
        if let Some(w) = csv.as_mut() {
            if let Err(e) = w.flush() {
                outcome.error.get_or_insert(csv_error(e.into()));
            }
        }
        outcome
    }

    /// Whether connection values carry their first derivatives (see `derivative_links`).
    pub fn interpolates_inputs(&self) -> bool {
        !self.derivative_links.is_empty()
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
            .map_err(|e| failed(e.to_string()))?;
            let mut live = Live { inst };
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

    fn read_metrics(
        &self,
        lives: &mut [Live],
        values: &mut [f64],
        buf: &mut Buffers,
    ) -> Result<(), MasterError> {
        self.metrics
            .read_values(&self.units, lives, values, &mut buf.reals, &mut buf.ints)
    }

    fn run_inner(
        &self,
        overrides: &Overrides,
        mut csv: Option<&mut CsvWriter>,
        out: &mut RunOutcome,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(), MasterError> {
        let exp = &self.system.experiment;
        let mut lives = self.instantiate(overrides)?;
        let mut buf = Buffers::default();
        if let Some(w) = csv.as_deref_mut() {
            self.columns.write_header(w)?;
            self.columns
                .write_row(w, exp.start_time, &self.units, &mut lives, &mut buf)?;
        }
        let mut cond_prev = vec![false; self.metrics.names().len()];
        let mut values = vec![0.0; self.metrics.n_values()];
        self.read_metrics(&mut lives, &mut values, &mut buf)?;
        self.metrics
            .update(&self.units, exp.start_time, &values, out, &mut cond_prev);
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
            self.propagate(&mut lives, &mut buf.reals, &mut buf.ints)?;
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
            self.read_metrics(&mut lives, &mut values, &mut buf)?;
            self.metrics
                .update(&self.units, t_next, &values, out, &mut cond_prev);
            let last = n + 1 == n_steps || out.terminated_by.is_some();
            if let Some(w) = csv.as_deref_mut() {
                if self.system.writes_row(n + 1, t_next) || last {
                    self.columns
                        .write_row(w, t_next, &self.units, &mut lives, &mut buf)?;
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
