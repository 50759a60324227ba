//! The metrics of a run: resolved from their [`MetricSpec`]s against the FMUs, read with one
//! fmi2Get* call per FMU and type after every step, and reduced (final, max, min, ...).

use std::collections::{BTreeMap, HashMap};

use crate::system::{MetricSpec, VarRef};

use super::log_capture::take_log;
use super::run::{Access, RunOutcome};
use super::types::{config_error, MasterError, VarInfo, VarType};
use super::Unit;

/// A metric resolved to (unit index, variable).
#[derive(Debug, Clone)]
enum Metric {
    Final(usize, VarInfo),
    Max(usize, VarInfo),
    MaxUntil(f64, usize, VarInfo),
    Min(usize, VarInfo),
    FirstTrue(usize, VarInfo),
    Terminated(usize),
    /// (condition unit, condition var, unit, var, on the rise rather than the fall)
    AtFall(usize, VarInfo, usize, VarInfo, bool),
}

impl Metric {
    /// A sampled extremum: `max`, `min`, `max_until`.
    fn is_extremum(&self) -> bool {
        matches!(
            self,
            Metric::Max(..) | Metric::MaxUntil(..) | Metric::Min(..)
        )
    }

    /// An extremum's update with the sample `x` at `t` (nothing for another metric).
    fn update_extremum(&self, t: f64, x: f64, slot: &mut Option<f64>) {
        match self {
            Metric::Max(..) => *slot = Some(slot.map_or(x, |s| s.max(x))),
            Metric::MaxUntil(until, ..) if t <= *until => {
                *slot = Some(slot.map_or(x, |s| s.max(x)))
            }
            Metric::Min(..) => *slot = Some(slot.map_or(x, |s| s.min(x))),
            _ => {}
        }
    }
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
    /// The groups cut down to the variables of the sampled extrema (`max`, `min`,
    /// `max_until`): what [`MetricSet::sample_extrema`] reads.
    extrema: Vec<ReadGroup>,
    slots: Vec<[usize; 2]>,
    n_values: usize,
}

fn metric_reads(metrics: &[Metric]) -> MetricReads {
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
    for m in metrics {
        let none = usize::MAX;
        let s = match m {
            Metric::Final(u, v)
            | Metric::Max(u, v)
            | Metric::MaxUntil(_, u, v)
            | Metric::Min(u, v)
            | Metric::FirstTrue(u, v) => [slot_of(&mut r, *u, v), none],
            Metric::Terminated(_) => [none, none],
            Metric::AtFall(cu, cv, wu, wv, _) => {
                [slot_of(&mut r, *cu, cv), slot_of(&mut r, *wu, wv)]
            }
        };
        r.slots.push(s);
    }
    let extrema: Vec<usize> = metrics
        .iter()
        .zip(&r.slots)
        .filter(|(m, _)| m.is_extremum())
        .map(|(_, s)| s[0])
        .collect();
    r.extrema = r
        .groups
        .iter()
        .filter_map(|g| {
            let keep: Vec<usize> = (0..g.slots.len())
                .filter(|&i| extrema.contains(&g.slots[i]))
                .collect();
            (!keep.is_empty()).then(|| ReadGroup {
                unit: g.unit,
                ty: g.ty,
                vrs: keep.iter().map(|&i| g.vrs[i]).collect(),
                names: keep.iter().map(|&i| g.names[i].clone()).collect(),
                slots: keep.iter().map(|&i| g.slots[i]).collect(),
            })
        })
        .collect();
    r
}

/// The system's metrics, in name order (the order of [`RunOutcome::metrics`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct MetricSet {
    names: Vec<String>,
    metrics: Vec<Metric>,
    reads: MetricReads,
}

/// Looks up a variable for the metric `what`: its unit index and description.
pub(crate) type Lookup<'a> = dyn Fn(&str, &VarRef) -> Result<(usize, VarInfo), MasterError> + 'a;

impl MetricSet {
    /// Resolves the specs against the FMUs (`index`: unit index by instance name) and checks
    /// the variables' types.
    pub(crate) fn resolve(
        specs: &BTreeMap<String, MetricSpec>,
        index: &HashMap<&str, usize>,
        lookup: &Lookup,
    ) -> Result<MetricSet, MasterError> {
        let mut set = MetricSet::default();
        for (name, spec) in specs {
            let what = format!("metrics.{name}");
            let numeric = |r: &VarRef| -> Result<(usize, VarInfo), MasterError> {
                let (u, var) = lookup(&what, r)?;
                if !var.ty.is_numeric() {
                    return Err(config_error(format!(
                        "{what}: '{r}' is {}, not numeric",
                        var.ty
                    )));
                }
                Ok((u, var))
            };
            let m = match spec {
                MetricSpec::Terminated(inst) => {
                    Metric::Terminated(*index.get(inst.as_str()).ok_or_else(|| {
                        config_error(format!("{what}: no FMU instance named '{inst}'"))
                    })?)
                }
                MetricSpec::AtFall {
                    condition,
                    value,
                    rising,
                } => {
                    let kind = if *rising { "at_rise" } else { "at_fall" };
                    let (cu, cvar) = lookup(&what, condition)?;
                    let (wu, wvar) = lookup(&what, value)?;
                    if cvar.ty != VarType::Boolean {
                        return Err(config_error(format!(
                            "{what}: {kind} needs a Boolean condition, '{condition}' is {}",
                            cvar.ty
                        )));
                    }
                    if !wvar.ty.is_numeric() {
                        return Err(config_error(format!(
                            "{what}: '{value}' is {}, not numeric",
                            wvar.ty
                        )));
                    }
                    Metric::AtFall(cu, cvar, wu, wvar, *rising)
                }
                MetricSpec::FirstTrue(r) => {
                    let (u, var) = lookup(&what, r)?;
                    if var.ty != VarType::Boolean {
                        return Err(config_error(format!(
                            "{what}: first_true needs a Boolean, '{r}' is {}",
                            var.ty
                        )));
                    }
                    Metric::FirstTrue(u, var)
                }
                MetricSpec::MaxUntil(t, r) => {
                    let (u, var) = numeric(r)?;
                    Metric::MaxUntil(*t, u, var)
                }
                MetricSpec::Final(r) => {
                    let (u, var) = numeric(r)?;
                    Metric::Final(u, var)
                }
                MetricSpec::Max(r) => {
                    let (u, var) = numeric(r)?;
                    Metric::Max(u, var)
                }
                MetricSpec::Min(r) => {
                    let (u, var) = numeric(r)?;
                    Metric::Min(u, var)
                }
            };
            set.names.push(name.clone());
            set.metrics.push(m);
        }
        set.reads = metric_reads(&set.metrics);
        Ok(set)
    }

    /// The metric names (in name order).
    pub(crate) fn names(&self) -> &[String] {
        &self.names
    }

    /// The unit of each metric (in name order): s for `terminated` and `first_true`, else the
    /// declared unit of its variable (none for a Boolean or a dimensionless variable).
    pub(crate) fn units(&self) -> Vec<Option<String>> {
        let of = |v: &VarInfo| {
            (v.ty != VarType::Boolean && !v.unit_text().is_empty())
                .then(|| v.unit_text().to_string())
        };
        self.metrics
            .iter()
            .map(|m| match m {
                Metric::Terminated(_) | Metric::FirstTrue(..) => Some("s".to_string()),
                Metric::Final(_, v)
                | Metric::Max(_, v)
                | Metric::MaxUntil(_, _, v)
                | Metric::Min(_, v)
                | Metric::AtFall(_, _, _, v, _) => of(v),
            })
            .collect()
    }

    /// The number of value slots [`MetricSet::read_values`] fills.
    pub(crate) fn n_values(&self) -> usize {
        self.reads.n_values
    }

    /// Reads every metric variable (one call per FMU and type) into `values`.
    pub(crate) fn read_values<L: Access>(
        &self,
        units: &[Unit],
        lives: &mut [L],
        buf: (&mut [f64], &mut Vec<f64>, &mut Vec<i32>),
    ) -> Result<(), MasterError> {
        read_groups(&self.reads.groups, units, lives, buf).map(|_| ())
    }

    /// Between the points where every metric is updated (a model-exchange run's integrator
    /// steps): reads the variables of the sampled extrema (`max`, `min`, `max_until`) alone
    /// and updates those metrics. The others need no more samples: `final` is taken at the
    /// last point, and the Boolean conditions of `first_true` and `at_fall` change only at
    /// events, after which every metric is updated.
    pub(crate) fn sample_extrema<L: Access>(
        &self,
        units: &[Unit],
        lives: &mut [L],
        t: f64,
        buf: (&mut [f64], &mut Vec<f64>, &mut Vec<i32>),
        out: &mut RunOutcome,
    ) -> Result<(), MasterError> {
        if self.reads.extrema.is_empty() {
            return Ok(());
        }
        let values = read_groups(&self.reads.extrema, units, lives, buf)?;
        for (k, slot) in out.metrics.values_mut().enumerate() {
            if self.metrics[k].is_extremum() {
                self.metrics[k].update_extremum(t, values[self.reads.slots[k][0]], slot);
            }
        }
        Ok(())
    }

    /// Folds the values read at time `t` into the metrics of `out`. `cond_prev` holds, per
    /// metric, the previous value of an `at_fall` condition.
    pub(crate) fn update(
        &self,
        units: &[Unit],
        t: f64,
        values: &[f64],
        out: &mut RunOutcome,
        cond_prev: &mut [bool],
    ) {
        debug_assert!(out.metrics.keys().eq(self.names.iter()));
        for (k, slot) in out.metrics.values_mut().enumerate() {
            let [a, b] = self.reads.slots[k];
            match &self.metrics[k] {
                Metric::Final(..) => *slot = Some(values[a]),
                m @ (Metric::Max(..) | Metric::MaxUntil(..) | Metric::Min(..)) => {
                    m.update_extremum(t, values[a], slot)
                }
                Metric::FirstTrue(..) => {
                    if slot.is_none() && values[a] != 0.0 {
                        *slot = Some(t);
                    }
                }
                Metric::Terminated(u) => {
                    if let Some(end) = &out.terminated_by {
                        if end.fmu == units[*u].name {
                            *slot = Some(end.time_s);
                        }
                    }
                }
                Metric::AtFall(.., rising) => {
                    let c = values[a] != 0.0;
                    // The fall: true -> false; the rise: false -> true (the condition is taken
                    // as false before the first point, so a condition true at the start rises
                    // there).
                    let edge = if *rising {
                        !cond_prev[k] && c
                    } else {
                        cond_prev[k] && !c
                    };
                    if slot.is_none() && edge {
                        *slot = Some(values[b]);
                    }
                    cond_prev[k] = c;
                }
            }
        }
    }
}

/// One `fmi2Get*` per group into the groups' value slots of `buf`'s values (returned; the
/// other two are scratch).
fn read_groups<'v, L: Access>(
    groups: &[ReadGroup],
    units: &[Unit],
    lives: &mut [L],
    buf: (&'v mut [f64], &mut Vec<f64>, &mut Vec<i32>),
) -> Result<&'v mut [f64], MasterError> {
    let (values, reals, ints) = buf;
    for g in groups {
        let inst = lives[g.unit].comp();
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
            call: format!("{}: {call}({})", units[g.unit].name, g.names.join(", ")),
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
    Ok(values)
}
