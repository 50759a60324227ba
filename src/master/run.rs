//! The stepping loop: instantiate, initialize (outputs propagated sources first), then step
//! every FMU on the fixed communication grid, Jacobi style, reading the metrics and writing
//! CSV rows.

use std::collections::BTreeMap;
use std::io::Write;

use aem_fmu::import::{Component, Slave};
use aem_fmu::Status;
use fmi::fmi2::schema::Causality;
use fmi::traits::FmiImport;

use crate::system::ParamValue;

use super::check::resolve_parameters;
use super::links::LinkGroup;
use super::log_capture::{install_log_capture, take_log};
use super::output::{csv_error, CsvWriter};
use super::text::plain;
use super::types::{config_error, MasterError, VarType};
use super::{Overrides, Prepared, Unit};

/// The wall time of a simulation loop without the time spent writing output.
pub(crate) struct LoopClock {
    started: std::time::Instant,
    output: std::time::Duration,
}

impl LoopClock {
    pub(crate) fn start() -> LoopClock {
        LoopClock {
            started: std::time::Instant::now(),
            output: std::time::Duration::ZERO,
        }
    }

    /// Runs `f` (writing output), its time not counted.
    pub(crate) fn output<T>(&mut self, f: impl FnOnce() -> T) -> T {
        let t0 = std::time::Instant::now();
        let r = f();
        self.output += t0.elapsed();
        r
    }

    /// The seconds since the start, without the output's.
    pub(crate) fn seconds(&self) -> f64 {
        self.started
            .elapsed()
            .saturating_sub(self.output)
            .as_secs_f64()
    }
}

/// How a run ended (see the module doc of [`crate::master`] for the rule).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// An FMU ended the run (fmi2Discard with fmi2Terminated) and did not say it escaped.
    Impact,
    /// An FMU ended the run and its Boolean output `escaped` is true.
    Escaped,
    /// The stop time was reached before any FMU ended the run.
    TimeLimit,
    /// An error ended the run (or kept it from starting).
    Error,
}

impl Outcome {
    /// "impact", "escaped", "time_limit" or "error", as in summary.json.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Impact => "impact",
            Outcome::Escaped => "escaped",
            Outcome::TimeLimit => "time_limit",
            Outcome::Error => "error",
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The FMU that ended a run, when, and what it said.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Termination {
    /// The FMU instance.
    pub fmu: String,
    /// Its `fmi2LastSuccessfulTime`.
    pub time_s: f64,
    /// Its Boolean outputs `impact` and `escaped` at the end, where it has them.
    pub impact: Option<bool>,
    pub escaped: Option<bool>,
    /// The last line it logged in the step that ended the run.
    pub message: Option<String>,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// How the run ended.
    pub outcome: Outcome,
    /// Metric values (None: not reached / not defined).
    pub metrics: BTreeMap<String, Option<f64>>,
    /// Communication time reached.
    pub final_time: f64,
    /// The stop time of the experiment.
    pub stop_time: f64,
    /// The FMU that ended the run, if one did.
    pub terminated_by: Option<Termination>,
    /// Communication steps done (in model-exchange mode: points of the grid
    /// t = start + n·step_size passed).
    pub steps: u64,
    /// The error that ended the run early, if any (rows written before it are kept).
    pub error: Option<MasterError>,
    /// The wall time of the stepping (co-simulation) or integration (model exchange) loop
    /// alone, in s: from after every FMU is initialized to the loop's end, without the time
    /// spent writing CSV rows; FMU loading, instantiation and file output are excluded.
    pub simulation_wall_time_s: f64,
    /// Model exchange: the internal steps of the master's CVODE (0 in co-simulation).
    pub integrator_steps: u64,
    /// Model exchange: evaluations of the coupled right-hand side (every FMU's derivatives,
    /// the connections passed), CVODE's difference-quotient Jacobian included.
    pub rhs_evaluations: u64,
    /// Model exchange: evaluations of every FMU's event indicators (CVODE's root function).
    pub event_indicator_evaluations: u64,
    /// Model exchange: the times of the events handled (state, time and step events, in
    /// order; empty in co-simulation).
    pub event_times: Vec<f64>,
}

impl RunOutcome {
    /// The outcome by the rule: an error, else `escaped` or `impact` if an FMU ended the run,
    /// else `time_limit`.
    fn classify(&self) -> Outcome {
        match (&self.error, &self.terminated_by) {
            (Some(_), _) => Outcome::Error,
            (None, Some(t)) if t.escaped == Some(true) => Outcome::Escaped,
            (None, Some(_)) => Outcome::Impact,
            (None, None) => Outcome::TimeLimit,
        }
    }

    /// Why the run did not end in an impact, in one line (None for an impact).
    pub fn reason(&self) -> Option<String> {
        let said = |t: &Termination| {
            t.message
                .as_ref()
                .map_or(String::new(), |m| format!(" ({m})"))
        };
        match (self.outcome, &self.terminated_by) {
            (Outcome::Impact, _) => None,
            (Outcome::Escaped, Some(t)) => Some(format!(
                "outcome escaped: {} ended the run at t = {} s because the chip escaped{}",
                t.fmu,
                plain(t.time_s, 9),
                said(t)
            )),
            (Outcome::TimeLimit, _) => Some(format!(
                "outcome time_limit: the stop time {} s was reached before any FMU ended the run (no impact); raise experiment.stop_time",
                plain(self.stop_time, 9)
            )),
            (_, _) => Some(format!(
                "outcome error at t = {} s: {}",
                plain(self.final_time, 9),
                self.error
                    .as_ref()
                    .map_or("unknown".to_string(), |e| e.to_string())
                    .lines()
                    .next()
                    .unwrap_or_default()
            )),
        }
    }
}

/// One instantiated FMU.
pub(crate) struct Live {
    pub inst: Slave,
}

/// An instantiated FMU of either interface: the calls both share (the variable accessors).
pub(crate) trait Access {
    fn comp(&mut self) -> &mut Component;
}

impl Access for Live {
    fn comp(&mut self) -> &mut Component {
        &mut self.inst
    }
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

/// The Boolean output `name` of an FMU, if it has one.
pub(crate) fn boolean_output(
    u: &Unit,
    live: &mut impl Access,
    name: &str,
) -> Result<Option<bool>, MasterError> {
    let Some(v) = u
        .var(name)
        .filter(|v| v.ty == VarType::Boolean && v.causality == Causality::Output)
    else {
        return Ok(None);
    };
    let mut b = [0];
    fmi_call(
        &u.name,
        &format!("fmi2GetBoolean({name})"),
        live.comp().get_boolean(&[v.vr], &mut b),
    )?;
    Ok(Some(b[0] != 0))
}

/// A captured log line without its "[Level] target: " prefix.
pub(crate) fn strip_log_prefix(line: &str) -> String {
    line.strip_prefix('[')
        .and_then(|l| l.split_once("] "))
        .map(|(_, rest)| rest)
        .and_then(|rest| rest.split_once(": "))
        .map_or(line, |(_, message)| message)
        .to_string()
}

/// The number of steps of the grid t = start + n·h up to the stop time (the last one shorter
/// when h does not divide the span).
pub(crate) fn grid_steps(exp: &crate::system::Experiment) -> u64 {
    let span = exp.stop_time - exp.start_time;
    let ratio = span / exp.step_size;
    if (ratio - ratio.round()).abs() < 1e-9 * ratio.max(1.0) {
        ratio.round() as u64
    } else {
        ratio.ceil() as u64
    }
}

/// One link group: one fmi2Get* from the source, one fmi2Set* into the target (through
/// `reals` or `ints`, which keep the values passed).
pub(crate) fn pass_group<L: Access>(
    units: &[Unit],
    g: &LinkGroup,
    lives: &mut [L],
    reals: &mut Vec<f64>,
    ints: &mut Vec<i32>,
) -> Result<(), MasterError> {
    let (src, dst) = (&units[g.from].name, &units[g.to].name);
    let n = g.from_vrs.len();
    // One fmi2Get* from the source, one fmi2Set* into the target, through `buf`.
    macro_rules! pass {
        ($buf:expr, $zero:expr, $get:ident, $set:ident, $gname:literal, $sname:literal) => {{
            $buf.resize(n, $zero);
            fmi_call(src, $gname, lives[g.from].comp().$get(&g.from_vrs, $buf))?;
            fmi_call(dst, $sname, lives[g.to].comp().$set(&g.to_vrs, $buf))?;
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
    Ok(())
}

impl Prepared {
    /// Runs the system. `csv` receives the header and one row every output interval (and at
    /// the end); `progress` is called with the fraction done.
    pub fn run(&self, csv: Option<&mut dyn Write>, progress: impl FnMut(f64)) -> RunOutcome {
        self.run_with(&Overrides::new(), csv, progress)
    }

    /// Checks overrides against the FMUs (names, causality, types, declared ranges).
    pub fn check_overrides(&self, overrides: &Overrides) -> Result<(), MasterError> {
        self.resolve_overrides(overrides).map(|_| ())
    }

    /// The overrides checked, with `_deg` keys turned into their variables in rad
    /// ([`resolve_parameters`]).
    pub fn resolve_overrides(&self, overrides: &Overrides) -> Result<Overrides, MasterError> {
        // The errors of an override are the override's, not the system file's.
        let of_override = |e: MasterError| MasterError {
            call: "override".into(),
            ..e
        };
        let mut out = Overrides::new();
        for (inst, params) in overrides {
            let u = self
                .units
                .iter()
                .find(|u| &u.name == inst)
                .ok_or_else(|| config_error(format!("no FMU instance named '{inst}'")))
                .map_err(of_override)?;
            out.insert(
                inst.clone(),
                resolve_parameters(u, params).map_err(of_override)?,
            );
        }
        Ok(out)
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
            stop_time: self.system.experiment.stop_time,
            terminated_by: None,
            steps: 0,
            error: None,
            outcome: Outcome::Error,
            simulation_wall_time_s: 0.0,
            integrator_steps: 0,
            rhs_evaluations: 0,
            event_indicator_evaluations: 0,
            event_times: Vec::new(),
        };
        let overrides = match self.resolve_overrides(overrides) {
            Ok(o) => o,
            Err(e) => {
                outcome.error = Some(e);
                return outcome;
            }
        };
        let mut csv = csv.map(crate::table::writer);
        let ran = match self.me_plan.as_ref() {
            Some(plan) => self.run_me(plan, &overrides, csv.as_mut(), &mut outcome, &mut progress),
            None => self.run_inner(&overrides, csv.as_mut(), &mut outcome, &mut progress),
        };
        if let Err(e) = ran {
            outcome.error = Some(e);
        }
        if let Some(w) = csv.as_mut() {
            if let Err(e) = w.flush() {
                outcome.error.get_or_insert(csv_error(e.into()));
            }
        }
        outcome.outcome = outcome.classify();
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
            self.set_parameters(u, &mut live.inst, overrides)?;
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

    /// Sets the system file's parameters of `u` (with the overrides) on its instance.
    pub(crate) fn set_parameters(
        &self,
        u: &Unit,
        inst: &mut Component,
        overrides: &Overrides,
    ) -> Result<(), MasterError> {
        let mut params = self.system.fmus[&u.name].parameters.clone();
        if let Some(o) = overrides.get(&u.name) {
            params.extend(o.iter().map(|(k, v)| (k.clone(), v.clone())));
        }
        for (pname, value) in &params {
            let v = u.var(pname).expect("checked in prepare");
            let call = format!("fmi2Set{}({pname})", v.ty);
            let r = match (v.ty, value) {
                (VarType::Real, ParamValue::Real(x)) => inst.set_real(&[v.vr], &[*x]),
                (VarType::Real, ParamValue::Int(x)) => inst.set_real(&[v.vr], &[*x as f64]),
                (VarType::Integer | VarType::Enumeration, ParamValue::Int(x)) => {
                    let x = i32::try_from(*x).map_err(|_| {
                        config_error(format!(
                            "fmus.{}.parameters.{pname}: {x} does not fit a 32-bit Integer",
                            u.name
                        ))
                    })?;
                    inst.set_integer(&[v.vr], &[x])
                }
                (VarType::Boolean, ParamValue::Bool(b)) => inst.set_boolean(&[v.vr], &[*b as i32]),
                (VarType::String, ParamValue::Str(s)) => {
                    if s.contains('\0') {
                        return Err(config_error(format!(
                            "fmus.{}.parameters.{pname}: contains a NUL byte",
                            u.name
                        )));
                    }
                    inst.set_string(&[v.vr], &[s.as_str()])
                }
                _ => unreachable!("checked in prepare"),
            };
            fmi_call(&u.name, &call, r)?;
        }
        Ok(())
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
        pass_group(&self.units, g, lives, reals, ints)
    }

    pub(crate) fn read_metrics<L: Access>(
        &self,
        lives: &mut [L],
        values: &mut [f64],
        buf: &mut Buffers,
    ) -> Result<(), MasterError> {
        self.metrics
            .read_values(&self.units, lives, (values, &mut buf.reals, &mut buf.ints))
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
        let n_steps = grid_steps(exp);
        let report_every = (n_steps / 100).max(1);
        let mut clock = LoopClock::start();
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
                        let call = format!("fmi2DoStep(t = {t} s, h = {h} s)");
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
                        let message = take_log().pop().map(|l| strip_log_prefix(&l));
                        let tl = fmi_call(
                            &u.name,
                            "fmi2GetRealStatus(fmi2LastSuccessfulTime)",
                            live.inst.last_successful_time(),
                        )?;
                        if out.terminated_by.is_none() {
                            out.terminated_by = Some(Termination {
                                fmu: u.name.clone(),
                                time_s: tl,
                                impact: boolean_output(u, live, "impact")?,
                                escaped: boolean_output(u, live, "escaped")?,
                                message,
                            });
                        }
                    }
                    Err(e) => {
                        return Err(MasterError {
                            call: format!("{}: fmi2DoStep(t = {t} s, h = {h} s)", u.name),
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
                    clock.output(|| {
                        self.columns
                            .write_row(w, t_next, &self.units, &mut lives, &mut buf)
                    })?;
                }
            }
            if (n + 1) % report_every == 0 {
                progress((n + 1) as f64 / n_steps as f64);
            }
            if last {
                break;
            }
        }
        out.simulation_wall_time_s = clock.seconds();
        for (u, live) in self.units.iter().zip(lives.iter_mut()) {
            // A terminated FMU may refuse further calls in some implementations; ignore.
            let _ = u;
            let _ = live.inst.terminate();
        }
        take_log();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ended(escaped: Option<bool>, error: Option<MasterError>) -> RunOutcome {
        RunOutcome {
            outcome: Outcome::Error,
            metrics: BTreeMap::new(),
            final_time: 7200.0,
            stop_time: 300000.0,
            terminated_by: Some(Termination {
                fmu: "entry".into(),
                time_s: 5000.5,
                impact: Some(escaped != Some(true)),
                escaped,
                message: Some("escaped: climbing past 1500 km".into()),
            }),
            steps: 2,
            error,
            simulation_wall_time_s: 0.0,
            integrator_steps: 0,
            rhs_evaluations: 0,
            event_indicator_evaluations: 0,
            event_times: vec![],
        }
    }

    /// The rule: an error wins; an FMU that ended the run with `escaped` true escaped, else it
    /// was an impact (also without an `escaped` output); nobody ending it is the time limit.
    #[test]
    fn the_outcome_follows_the_rule() {
        assert_eq!(ended(Some(true), None).classify(), Outcome::Escaped);
        assert_eq!(ended(Some(false), None).classify(), Outcome::Impact);
        assert_eq!(ended(None, None).classify(), Outcome::Impact);
        let e = MasterError {
            call: "entry: fmi2DoStep(t = 0, h = 1)".into(),
            message: "returned Error".into(),
            log: vec!["[Error] entry: boom".into()],
        };
        assert_eq!(
            ended(Some(true), Some(e.clone())).classify(),
            Outcome::Error
        );
        let mut none = ended(None, None);
        none.terminated_by = None;
        assert_eq!(none.classify(), Outcome::TimeLimit);

        let mut out = ended(Some(true), None);
        out.outcome = out.classify();
        assert_eq!(
            out.reason().unwrap(),
            "outcome escaped: entry ended the run at t = 5000.5 s because the chip escaped (escaped: climbing past 1500 km)"
        );
        let mut out = ended(None, Some(e));
        out.outcome = out.classify();
        assert_eq!(
            out.reason().unwrap(),
            "outcome error at t = 7200 s: entry: fmi2DoStep(t = 0, h = 1): returned Error"
        );
        assert_eq!(serde_json::json!(Outcome::TimeLimit), "time_limit");
        assert_eq!(serde_json::json!(Outcome::Escaped), "escaped");
        assert_eq!(
            strip_log_prefix("[Warn] fmi: entry: it ended"),
            "entry: it ended"
        );
    }
}
