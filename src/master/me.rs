//! Model Exchange (`experiment.mode = "model-exchange"`): the master integrates every FMU's
//! continuous states with one CVODE ([`aem_solver::cvode`]), instead of letting each FMU step
//! itself.
//!
//! - **The state vector** is the FMUs' continuous states concatenated, in the system file's
//!   FMU order (a system without any state integrates one dummy state, x' = 0). The absolute
//!   tolerance of each is `tolerance` × its nominal (`fmi2GetNominalsOfContinuousStates`);
//!   the relative tolerance is `experiment.tolerance` ([`DEFAULT_RTOL`] without one), which
//!   every FMU also gets in `fmi2SetupExperiment`.
//! - **Connections without delay.** At every right-hand-side (and root-function) call, every
//!   FMU gets the time and its states, then the continuous Real connections are passed
//!   (output read, input set) in dependency order, then the derivatives are read. The order
//!   comes from ModelStructure `<Outputs>` (an output that depends directly on an input) and
//!   the connections; a real cycle, an algebraic loop, is refused before anything runs, with
//!   the cycle named ([`plan`]). A coupling through states is no loop. Discrete connections
//!   (Integer, Boolean, discrete Reals) are passed in event mode only.
//! - **Events.** Every FMU's event indicators are CVODE's root functions. At a root, at a
//!   time event (the earliest `nextEventTime`, CVODE's stop time) or a step event
//!   (`fmi2CompletedIntegratorStep`'s `enterEventMode`), every FMU enters event mode and gets
//!   `fmi2NewDiscreteStates` (the connections passed before each round) until none needs
//!   another iteration and the connected values no longer change; the states of an FMU that
//!   reports `valuesOfContinuousStatesChanged` are read again, and CVODE restarts there
//!   (`CVodeReInit`). `terminateSimulation` (from an event or a completed step) ends the run as
//!   a co-simulation FMU's Discard with `fmi2Terminated` does: the same [`Termination`] and
//!   outcome.
//! - **Output** on the grid t = start + n·step_size (the points where
//!   `output_interval`/`output_schedule` write a CSV row, and the last) by interpolation:
//!   CVODE steps freely and the states at a grid point inside the last step come from
//!   `CVodeGetDky`. Grid points without a row are not evaluated: the metrics are sampled at
//!   the rows and right after every event, the sampled extrema (`max`, `min`, `max_until`)
//!   also at the end of every accepted step, so that a
//!   1 s grid over a 69 h descent costs nothing where it writes one row a minute. The FMUs
//!   get that time and those states, the connections are passed and the outputs read; then
//!   the FMUs get the step's end point back before `fmi2CompletedIntegratorStep`. This does
//!   not disturb the integration: `CVodeGetDky` only reads CVODE's history, CVODE's state is not changed, and
//!   every right-hand side sets the time and states it evaluates at anyway. A grid point on an
//!   event sees the values after it.
//!
//! Not handled: `nominalsOfContinuousStatesChanged` (the absolute tolerances stay those of
//! the nominals at the start). An output missing from `<Outputs>` (which FMI 2.0 requires to
//! list every output) is taken to depend on no input.

use std::ops::Range;

use aem_fmu::import::me::Model;
use aem_fmu::import::Component;
use aem_solver::cvode::{Cvode, CvodeError, CvodeOptions, OdeSystem, RhsResult, StepEvent};
use fmi::traits::FmiImport;

use super::links::{group_links, Link, LinkGroup};
use super::log_capture::take_log;
use super::output::CsvWriter;
use super::run::{
    boolean_output, fmi_call, grid_steps, pass_group, strip_log_prefix, Access, Buffers, LoopClock,
    RunOutcome, Termination,
};
use super::types::{config_error, MasterError};
use super::{Overrides, Prepared, Unit};
use crate::system::Mode;

/// CVODE's relative tolerance when the system file gives no `experiment.tolerance`.
pub const DEFAULT_RTOL: f64 = 1e-6;

/// At most this many rounds of `fmi2NewDiscreteStates` at one event.
const MAX_EVENT_ITERATIONS: usize = 1000;

/// A connection as the system file writes it, resolved.
#[derive(Debug, Clone)]
pub(crate) struct NamedLink {
    pub link: Link,
    /// `instance.variable` of the output and the input.
    pub from: String,
    pub to: String,
    /// The output and the input, as indices into their units' `vars`.
    pub from_var: usize,
    pub to_var: usize,
    /// A continuous Real on both ends: passed at every right-hand side.
    pub continuous: bool,
}

/// The connections of a model-exchange run, in dependency order.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    /// Every connection (initialization and event mode).
    all: Vec<LinkGroup>,
    /// The continuous Real connections (every right-hand side, root function and output).
    continuous: Vec<LinkGroup>,
}

/// The connections in dependency order: a connection into an input comes before every
/// connection from an output of the same FMU that depends directly on that input
/// (ModelStructure `<Outputs>`). A cycle is an algebraic loop: an error naming it, e.g.
/// `a.y -> b.u -> b.y -> a.u -> a.y`.
pub(crate) fn plan(units: &[Unit], links: &[NamedLink]) -> Result<Plan, MasterError> {
    let n = links.len();
    // preds[j]: the connections whose input feeds the output connection j starts at.
    let feeds = |i: usize, j: usize| {
        let (to, from) = (links[i].link.to.0, links[j].link.from.0);
        to == from && units[from].output_depends_on(links[j].from_var, links[i].to_var)
    };
    let preds: Vec<Vec<usize>> = (0..n)
        .map(|j| (0..n).filter(|&i| feeds(i, j)).collect())
        .collect();
    let mut indegree: Vec<usize> = preds.iter().map(Vec::len).collect();
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    // Kahn's algorithm, ties in the system file's order.
    while let Some(j) = (0..n).find(|&j| !done[j] && indegree[j] == 0) {
        done[j] = true;
        order.push(j);
        for (k, p) in preds.iter().enumerate() {
            if p.contains(&j) {
                indegree[k] -= 1;
            }
        }
    }
    if let Some(start) = (0..n).find(|&j| !done[j]) {
        // Every connection left has a predecessor left: walk back until one repeats.
        let mut path = vec![start];
        let cycle = loop {
            let cur = *path.last().expect("not empty");
            let p = *preds[cur]
                .iter()
                .find(|&&p| !done[p])
                .expect("a connection on a cycle has a predecessor on it");
            if let Some(pos) = path.iter().position(|&x| x == p) {
                break path[pos..].iter().rev().copied().collect::<Vec<_>>();
            }
            path.push(p);
        };
        let mut names: Vec<&str> = Vec::new();
        for &k in &cycle {
            names.push(&links[k].from);
            names.push(&links[k].to);
        }
        names.push(&links[cycle[0]].from);
        return Err(config_error(format!(
            "experiment.mode = \"model-exchange\": algebraic loop {} (each output depends directly on the input before it, by its FMU's <ModelStructure><Outputs>); the master passes connections without delay and does not solve loops: break it, or use mode = \"co-simulation\"",
            names.join(" -> ")
        )));
    }
    let ordered = |keep: &dyn Fn(&NamedLink) -> bool| -> Vec<LinkGroup> {
        let l: Vec<Link> = order
            .iter()
            .map(|&k| &links[k])
            .filter(|l| keep(l))
            .map(|l| l.link.clone())
            .collect();
        group_links(&l)
    };
    Ok(Plan {
        all: ordered(&|_| true),
        continuous: ordered(&|l| l.continuous),
    })
}

/// One instantiated Model Exchange FMU and its slices of the state and root vectors.
pub(crate) struct MeLive {
    pub inst: Model,
    x: Range<usize>,
    z: Range<usize>,
}

impl Access for MeLive {
    fn comp(&mut self) -> &mut Component {
        &mut self.inst
    }
}

/// The coupled system CVODE integrates.
struct Coupled<'a> {
    units: &'a [Unit],
    fmus: Vec<MeLive>,
    /// The continuous connections, in dependency order.
    links: &'a [LinkGroup],
    reals: Vec<f64>,
    ints: Vec<i32>,
    /// The number of event indicators of every FMU together.
    n_z: usize,
    /// The error of the last failed right-hand side or root function (reported if CVODE
    /// gives up).
    failure: Option<MasterError>,
    /// Right-hand side and root function evaluations (`RunOutcome::rhs_evaluations`, ...).
    n_rhs: u64,
    n_g: u64,
    /// The time and states every FMU has, with the continuous connections passed there
    /// (`None` after anything else changed an FMU: an event, states read back): a second
    /// evaluation at the same point, such as CVODE's root function at the end of a step and
    /// then `fmi2CompletedIntegratorStep` there, sets nothing again.
    at: Option<(f64, Vec<f64>)>,
}

/// What an event iteration ended with.
struct Iterated {
    /// The FMU that asked to end the simulation.
    terminate: Option<usize>,
    /// The earliest next time event, and the FMU that has it.
    next_event: Option<(f64, usize)>,
    /// Per FMU: its continuous states changed.
    states_changed: Vec<bool>,
}

impl Coupled<'_> {
    /// Every FMU at time `t` with its states from `y`, and the continuous connections passed.
    fn set_point(&mut self, t: f64, y: &[f64]) -> Result<(), MasterError> {
        if let Some((ta, ya)) = &self.at {
            let same = ta.to_bits() == t.to_bits()
                && ya.len() == y.len()
                && ya.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits());
            if same {
                return Ok(());
            }
        }
        let mut at = self.at.take().unwrap_or_default();
        for (u, f) in self.units.iter().zip(self.fmus.iter_mut()) {
            fmi_call(&u.name, "fmi2SetTime", f.inst.set_time(t))?;
            if !f.x.is_empty() {
                fmi_call(
                    &u.name,
                    "fmi2SetContinuousStates",
                    f.inst.set_continuous_states(&y[f.x.clone()]),
                )?;
            }
        }
        for g in self.links {
            pass_group(
                self.units,
                g,
                &mut self.fmus,
                &mut self.reals,
                &mut self.ints,
            )?;
        }
        at.0 = t;
        at.1.clear();
        at.1.extend_from_slice(y);
        self.at = Some(at);
        Ok(())
    }

    fn derivatives(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), MasterError> {
        self.set_point(t, y)?;
        ydot.fill(0.0); // the dummy state of a system without states
        for (u, f) in self.units.iter().zip(self.fmus.iter_mut()) {
            if !f.x.is_empty() {
                fmi_call(
                    &u.name,
                    "fmi2GetDerivatives",
                    f.inst.get_derivatives(&mut ydot[f.x.clone()]),
                )?;
            }
        }
        Ok(())
    }

    fn indicators(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> Result<(), MasterError> {
        self.set_point(t, y)?;
        for (u, f) in self.units.iter().zip(self.fmus.iter_mut()) {
            if !f.z.is_empty() {
                fmi_call(
                    &u.name,
                    "fmi2GetEventIndicators",
                    f.inst.get_event_indicators(&mut g[f.z.clone()]),
                )?;
            }
        }
        Ok(())
    }

    /// Keeps the error; a Discard lets CVODE retry with a smaller step.
    fn fail(&mut self, e: MasterError) -> RhsResult {
        let discard = e.message == "returned fmi2Discard";
        self.failure = Some(e);
        if discard {
            RhsResult::Recoverable
        } else {
            RhsResult::Fatal
        }
    }

    /// Every connection passed; the values passed, in order (Integers and Booleans as f64).
    fn pass_all(&mut self, all: &[LinkGroup], seen: &mut Vec<f64>) -> Result<(), MasterError> {
        self.at = None;
        seen.clear();
        for g in all {
            pass_group(
                self.units,
                g,
                &mut self.fmus,
                &mut self.reals,
                &mut self.ints,
            )?;
            match g.ty {
                super::VarType::Real => seen.extend_from_slice(&self.reals[..g.from_vrs.len()]),
                _ => seen.extend(self.ints[..g.from_vrs.len()].iter().map(|&i| i as f64)),
            }
        }
        Ok(())
    }

    /// `fmi2EnterEventMode` for every FMU.
    fn enter_event_mode(&mut self) -> Result<(), MasterError> {
        self.at = None;
        for (u, f) in self.units.iter().zip(self.fmus.iter_mut()) {
            fmi_call(&u.name, "fmi2EnterEventMode", f.inst.enter_event_mode())?;
        }
        Ok(())
    }

    /// The event iteration (every FMU in event mode): the connections passed, then
    /// `fmi2NewDiscreteStates` for every FMU, until none needs another round and the values
    /// passed stay the same.
    fn event_iteration(&mut self, all: &[LinkGroup], t: f64) -> Result<Iterated, MasterError> {
        let n = self.fmus.len();
        let mut it = Iterated {
            terminate: None,
            next_event: None,
            states_changed: vec![false; n],
        };
        let (mut before, mut after) = (Vec::new(), Vec::new());
        for _ in 0..MAX_EVENT_ITERATIONS {
            self.pass_all(all, &mut before)?;
            let mut needed = false;
            it.next_event = None;
            for (i, (u, f)) in self.units.iter().zip(self.fmus.iter_mut()).enumerate() {
                let info = fmi_call(
                    &u.name,
                    "fmi2NewDiscreteStates",
                    f.inst.new_discrete_states(),
                )?;
                needed |= info.new_discrete_states_needed;
                it.states_changed[i] |= info.values_of_continuous_states_changed;
                if info.terminate_simulation {
                    it.terminate = Some(i);
                    return Ok(it);
                }
                if let Some(te) = info.next_event_time {
                    if it.next_event.is_none_or(|(best, _)| te < best) {
                        it.next_event = Some((te, i));
                    }
                }
            }
            if needed {
                continue;
            }
            self.pass_all(all, &mut after)?;
            let same = before.len() == after.len()
                && before
                    .iter()
                    .zip(&after)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
            if same {
                return Ok(it);
            }
        }
        Err(MasterError {
            call: format!("event iteration at t = {t} s"),
            message: format!(
                "fmi2NewDiscreteStates did not settle in {MAX_EVENT_ITERATIONS} rounds (an FMU keeps asking for another, or the connected values keep changing)"
            ),
            log: take_log(),
        })
    }

    /// `fmi2EnterContinuousTimeMode` for every FMU.
    fn enter_continuous_time_mode(&mut self) -> Result<(), MasterError> {
        self.at = None;
        for (u, f) in self.units.iter().zip(self.fmus.iter_mut()) {
            fmi_call(
                &u.name,
                "fmi2EnterContinuousTimeMode",
                f.inst.enter_continuous_time_mode(),
            )?;
        }
        Ok(())
    }

    /// The states of the FMUs `which` selects, read into `y`.
    fn read_states(&mut self, y: &mut [f64], which: &[bool]) -> Result<(), MasterError> {
        self.at = None;
        for ((u, f), &read) in self.units.iter().zip(self.fmus.iter_mut()).zip(which) {
            if read && !f.x.is_empty() {
                fmi_call(
                    &u.name,
                    "fmi2GetContinuousStates",
                    f.inst.get_continuous_states(&mut y[f.x.clone()]),
                )?;
            }
        }
        Ok(())
    }
}

impl OdeSystem for Coupled<'_> {
    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> RhsResult {
        self.n_rhs += 1;
        match self.derivatives(t, y, ydot) {
            Ok(()) => RhsResult::Ok,
            Err(e) => self.fail(e),
        }
    }

    fn n_roots(&self) -> usize {
        self.n_z
    }

    fn roots(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> RhsResult {
        self.n_g += 1;
        match self.indicators(t, y, g) {
            Ok(()) => RhsResult::Ok,
            Err(e) => self.fail(e),
        }
    }
}

/// CVODE's error, or the FMU error that made it give up.
fn solver_error(e: CvodeError, failure: Option<MasterError>, t: f64) -> MasterError {
    match failure {
        Some(f) => MasterError {
            message: format!("{} (then {e})", f.message),
            ..f
        },
        None => MasterError {
            call: format!("CVODE (model exchange) at t = {t} s"),
            message: e.to_string(),
            log: take_log(),
        },
    }
}

/// Metrics and CSV rows of a run.
struct Recorder<'w, 'c> {
    csv: Option<&'c mut CsvWriter<'w>>,
    values: Vec<f64>,
    cond_prev: Vec<bool>,
    buf: Buffers,
    clock: LoopClock,
}

impl Prepared {
    /// The metrics at `t` (and a CSV row if `row`), the FMUs at their point of `t`.
    fn record_me(
        &self,
        rec: &mut Recorder,
        fmus: &mut [MeLive],
        t: f64,
        row: bool,
        out: &mut RunOutcome,
    ) -> Result<(), MasterError> {
        self.read_metrics(fmus, &mut rec.values, &mut rec.buf)?;
        self.metrics
            .update(&self.units, t, &rec.values, out, &mut rec.cond_prev);
        if let (true, Some(w)) = (row, rec.csv.as_deref_mut()) {
            let (columns, units, buf) = (&self.columns, &self.units, &mut rec.buf);
            rec.clock
                .output(|| columns.write_row(w, t, units, fmus, buf))?;
        }
        Ok(())
    }

    /// The FMU `i` ended the run at `t`: the termination, the metrics and the last row.
    fn end_me(
        &self,
        rec: &mut Recorder,
        fmus: &mut [MeLive],
        i: usize,
        t: f64,
        out: &mut RunOutcome,
    ) -> Result<(), MasterError> {
        let message = take_log().pop().map(|l| strip_log_prefix(&l));
        let u = &self.units[i];
        out.terminated_by = Some(Termination {
            fmu: u.name.clone(),
            time_s: t,
            impact: boolean_output(u, &mut fmus[i], "impact")?,
            escaped: boolean_output(u, &mut fmus[i], "escaped")?,
            message,
        });
        out.final_time = t;
        self.record_me(rec, fmus, t, true, out)
    }

    /// Instantiates every FMU as Model Exchange, sets its parameters and enters
    /// Initialization Mode.
    fn instantiate_me(&self, overrides: &Overrides) -> Result<Vec<MeLive>, MasterError> {
        let exp = &self.system.experiment;
        let (mut nx, mut nz) = (0, 0);
        let mut fmus = Vec::new();
        for u in &self.units {
            let failed = |e: String| MasterError {
                call: format!("{}: fmi2Instantiate(fmi2ModelExchange)", u.name),
                message: format!("failed: {e}"),
                log: take_log(),
            };
            let md = u.import.model_description();
            let binding = u
                .import
                .binding(&u.model_identifier(Mode::ModelExchange))
                .map_err(|e| failed(e.to_string()))?;
            let mut inst = Model::instantiate(
                binding,
                &u.name,
                &md.guid,
                &u.import.canonical_resource_path_string(),
                true,
            )
            .map_err(|e| failed(e.to_string()))?;
            fmi_call(
                &u.name,
                "fmi2SetupExperiment",
                inst.setup_experiment(exp.tolerance, exp.start_time, Some(exp.stop_time)),
            )?;
            self.set_parameters(u, &mut inst, overrides)?;
            fmi_call(
                &u.name,
                "fmi2EnterInitializationMode",
                inst.enter_initialization_mode(),
            )?;
            let n_x = md.num_states();
            let n_z = md.number_of_event_indicators.unwrap_or(0) as usize;
            fmus.push(MeLive {
                inst,
                x: nx..nx + n_x,
                z: nz..nz + n_z,
            });
            nx += n_x;
            nz += n_z;
        }
        Ok(fmus)
    }

    /// The model-exchange run (see the module doc).
    pub(crate) fn run_me(
        &self,
        plan: &Plan,
        overrides: &Overrides,
        csv: Option<&mut CsvWriter>,
        out: &mut RunOutcome,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(), MasterError> {
        let exp = &self.system.experiment;
        let t0 = exp.start_time;
        let fmus = self.instantiate_me(overrides)?;
        let n_x: usize = fmus.iter().map(|f| f.x.len()).sum();
        let n_z: usize = fmus.iter().map(|f| f.z.len()).sum();
        let mut sys = Coupled {
            units: &self.units,
            fmus,
            links: &plan.continuous,
            reals: Vec::new(),
            ints: Vec::new(),
            n_z,
            failure: None,
            n_rhs: 0,
            n_g: 0,
            at: None,
        };
        // Initialization Mode: every connection, sources first; then the initial event
        // iteration (after fmi2ExitInitializationMode an ME FMU is in Event Mode).
        let mut seen = Vec::new();
        sys.pass_all(&plan.all, &mut seen)?;
        for (u, f) in self.units.iter().zip(sys.fmus.iter_mut()) {
            fmi_call(
                &u.name,
                "fmi2ExitInitializationMode",
                f.inst.exit_initialization_mode(),
            )?;
        }
        let mut rec = Recorder {
            csv,
            values: vec![0.0; self.metrics.n_values()],
            cond_prev: vec![false; self.metrics.names().len()],
            buf: Buffers::default(),
            clock: LoopClock::start(),
        };
        let first = sys.event_iteration(&plan.all, t0)?;
        if let Some(w) = rec.csv.as_deref_mut() {
            rec.clock.output(|| self.columns.write_header(w))?;
        }
        if let Some(i) = first.terminate {
            out.event_times.push(t0);
            self.end_me(&mut rec, &mut sys.fmus, i, t0, out)?;
            return self.finish_me(sys.fmus, rec, out);
        }
        sys.enter_continuous_time_mode()?;
        let len = n_x.max(1);
        let mut y = vec![0.0; len];
        sys.read_states(&mut y, &vec![true; sys.fmus.len()])?;
        let rtol = exp.tolerance.unwrap_or(DEFAULT_RTOL);
        let mut nominal = vec![1.0; len];
        for (u, f) in self.units.iter().zip(sys.fmus.iter_mut()) {
            if !f.x.is_empty() {
                fmi_call(
                    &u.name,
                    "fmi2GetNominalsOfContinuousStates",
                    f.inst
                        .get_nominals_of_continuous_states(&mut nominal[f.x.clone()]),
                )?;
            }
        }
        let mut opts = CvodeOptions::new(len, rtol, rtol);
        for (a, nom) in opts.atol.iter_mut().zip(&nominal) {
            let nom = nom.abs();
            *a = rtol
                * if nom.is_finite() && nom > 0.0 {
                    nom
                } else {
                    1.0
                };
        }
        sys.set_point(t0, &y)?;
        self.record_me(&mut rec, &mut sys.fmus, t0, true, out)?;
        let mut cvode = Cvode::new(sys, t0, &y, &opts).map_err(|e| solver_error(e, None, t0))?;

        let n_steps = grid_steps(exp);
        let grid = |n: u64| {
            if n >= n_steps {
                exp.stop_time
            } else {
                t0 + n as f64 * exp.step_size
            }
        };
        let report_every = (n_steps / 100).max(1);
        let mut next_event = first.next_event;
        let mut n = 1u64;
        let mut y_grid = vec![0.0; len];
        let stop_for =
            |e: Option<(f64, usize)>| e.map_or(exp.stop_time, |(te, _)| te.min(exp.stop_time));
        cvode
            .set_stop_time(stop_for(next_event))
            .map_err(|e| solver_error(e, None, t0))?;
        loop {
            take_log();
            let t_before = cvode.time();
            let ev = match cvode.step(exp.stop_time) {
                Ok(ev) => ev,
                Err(e) => {
                    let failure = cvode.system_mut().failure.take();
                    return Err(solver_error(e, failure, t_before));
                }
            };
            out.integrator_steps += 1;
            let t = ev.time();
            // The grid points inside the step that write a CSV row, by interpolation (the
            // metrics are sampled there, at every step's end and after every event).
            while n <= n_steps && cvode.reached(grid(n)) && !cvode.is_at(grid(n)) {
                let tg = grid(n);
                if self.system.writes_row(n, tg) || n == n_steps {
                    cvode
                        .dky(tg, 0, &mut y_grid)
                        .map_err(|e| solver_error(e, None, tg))?;
                    let sys = cvode.system_mut();
                    sys.set_point(tg, &y_grid)?;
                    self.record_me(&mut rec, &mut sys.fmus, tg, true, out)?;
                }
                out.steps = n;
                out.final_time = tg;
                if n.is_multiple_of(report_every) {
                    progress(n as f64 / n_steps as f64);
                }
                n += 1;
            }
            // The step's end point, then the step completed.
            y.copy_from_slice(cvode.state());
            let time_event = next_event.is_some_and(|(te, _)| cvode.reached(te));
            let sys = cvode.system_mut();
            sys.failure = None;
            sys.set_point(t, &y)?;
            let (mut step_event, mut ended) = (false, None);
            for (i, (u, f)) in self.units.iter().zip(sys.fmus.iter_mut()).enumerate() {
                let r = fmi_call(
                    &u.name,
                    "fmi2CompletedIntegratorStep",
                    f.inst.completed_integrator_step(true),
                )?;
                step_event |= r.enter_event_mode;
                if r.terminate_simulation && ended.is_none() {
                    ended = Some(i);
                }
            }
            if let Some(i) = ended {
                self.end_me(&mut rec, &mut sys.fmus, i, t, out)?;
                break;
            }
            let at_grid = n <= n_steps && cvode.is_at(grid(n));
            let event = matches!(ev, StepEvent::Root(_)) || time_event || step_event;
            if !event && !at_grid {
                // the sampled extrema (the peak heat flux) at the step's end
                let fmus = &mut cvode.system_mut().fmus;
                let buf = (&mut rec.values[..], &mut rec.buf.reals, &mut rec.buf.ints);
                self.metrics
                    .sample_extrema(&self.units, fmus, t, buf, out)?;
            }
            if event {
                let sys = cvode.system_mut();
                sys.enter_event_mode()?;
                let it = sys.event_iteration(&plan.all, t)?;
                out.event_times.push(t);
                if let Some(i) = it.terminate {
                    self.end_me(&mut rec, &mut sys.fmus, i, t, out)?;
                    break;
                }
                sys.enter_continuous_time_mode()?;
                sys.read_states(&mut y, &it.states_changed)?;
                next_event = it.next_event;
                if let Some((te, i)) = next_event {
                    if te <= t {
                        return Err(MasterError {
                            call: format!("{}: fmi2NewDiscreteStates", self.units[i].name),
                            message: format!(
                                "nextEventTime = {te} s is not after the event at t = {t} s"
                            ),
                            log: take_log(),
                        });
                    }
                }
                sys.set_point(t, &y)?;
                if !at_grid {
                    self.record_me(&mut rec, &mut sys.fmus, t, false, out)?;
                }
                cvode.reinit(t, &y).map_err(|e| solver_error(e, None, t))?;
            }
            if at_grid {
                let sys = cvode.system_mut();
                let row = self.system.writes_row(n, t) || n == n_steps;
                self.record_me(&mut rec, &mut sys.fmus, t, row, out)?;
                out.steps = n;
                out.final_time = t;
                if n.is_multiple_of(report_every) {
                    progress(n as f64 / n_steps as f64);
                }
                n += 1;
            }
            if n > n_steps || cvode.reached(exp.stop_time) {
                break;
            }
            cvode
                .set_stop_time(stop_for(next_event))
                .map_err(|e| solver_error(e, None, t))?;
        }
        out.rhs_evaluations = cvode.system().n_rhs;
        out.event_indicator_evaluations = cvode.system().n_g;
        let sys = std::mem::take(&mut cvode.system_mut().fmus);
        drop(cvode);
        self.finish_me(sys, rec, out)
    }

    /// The loop's time, then `fmi2Terminate` for every FMU (a refusal is ignored: an FMU
    /// that ended the run may refuse further calls).
    fn finish_me(
        &self,
        mut fmus: Vec<MeLive>,
        rec: Recorder,
        out: &mut RunOutcome,
    ) -> Result<(), MasterError> {
        out.simulation_wall_time_s = rec.clock.seconds();
        for f in fmus.iter_mut() {
            let _ = f.inst.terminate();
        }
        take_log();
        Ok(())
    }
}
