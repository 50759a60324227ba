//! `ModelStructure` against the model, numerically: in Continuous-Time Mode of a Model Exchange
//! instance, each continuous state, each input (a discrete one in Event Mode) and the time are
//! perturbed in turn,
//! and every output and every derivative that changes must list that known in its
//! `dependencies` (FMI 2.0 §2.2.8: the knowns of `<Outputs>` and `<Derivatives>` are the
//! inputs, the continuous states and the independent variable). Across the operating points
//! of one [`Structure`], each input an output or a derivative declares (direct feedthrough)
//! must have changed it at least once.

use crate::{take_log, Fmu, OK};
use aem_fmu::{Causality, VarType, Variable};
use std::collections::{BTreeMap, BTreeSet, HashSet};

/// What the perturbations saw, over one or more operating points.
pub struct Structure {
    info: &'static aem_fmu::ModelInfo,
    /// (unknown vr, input vr) pairs of a real direct feedthrough that some perturbation showed.
    seen: HashSet<(u32, u32)>,
    /// Every unknown's knowns that changed it (by name), for the report.
    observed: BTreeMap<&'static str, BTreeSet<&'static str>>,
    /// The changes an undeclared known made.
    missing: Vec<String>,
    points: usize,
}

/// One unknown: an output (by `fmi2Get*`) or a derivative (by `fmi2GetDerivatives`).
#[derive(Clone, Copy)]
enum Unknown {
    Output(&'static Variable),
    Derivative(usize, &'static Variable),
}

impl Unknown {
    fn var(self) -> &'static Variable {
        match self {
            Unknown::Output(v) | Unknown::Derivative(_, v) => v,
        }
    }
}

impl Structure {
    pub fn new(info: &'static aem_fmu::ModelInfo) -> Self {
        Structure {
            info,
            seen: HashSet::new(),
            observed: BTreeMap::new(),
            missing: Vec::new(),
            points: 0,
        }
    }

    fn unknowns(&self) -> Vec<Unknown> {
        let outputs = self
            .info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output && v.ty != VarType::String)
            .map(Unknown::Output);
        let derivatives = self
            .info
            .derivatives()
            .into_iter()
            .enumerate()
            .map(|(i, v)| Unknown::Derivative(i, v));
        outputs.chain(derivatives).collect()
    }

    /// Every unknown's value (Integer and Boolean as f64), the derivatives read together.
    fn read(&self, fmu: &Fmu, unknowns: &[Unknown]) -> Vec<f64> {
        let n = self.info.derivatives().len();
        let (st, dx) = fmu.derivatives(n);
        assert_eq!(st, OK, "fmi2GetDerivatives: {:?}", take_log());
        unknowns
            .iter()
            .map(|u| match *u {
                Unknown::Derivative(i, _) => dx[i],
                Unknown::Output(v) => match v.ty {
                    VarType::Real => {
                        let (st, x) = fmu.try_real(v.vr);
                        assert_eq!(st, OK, "fmi2GetReal {}: {:?}", v.name, take_log());
                        x
                    }
                    VarType::Integer => f64::from(fmu.integer(v.vr)),
                    VarType::Boolean => f64::from(u8::from(fmu.boolean(v.vr))),
                    VarType::String => unreachable!("no String unknowns"),
                },
            })
            .collect()
    }

    /// Records every unknown that differs between `base` and `now`, and whether it declares
    /// `known`.
    fn check(&mut self, unknowns: &[Unknown], base: &[f64], now: &[f64], known: &Variable) {
        for ((u, a), b) in unknowns.iter().zip(base).zip(now) {
            if a.to_bits() == b.to_bits() {
                continue;
            }
            let v = u.var();
            self.observed.entry(v.name).or_default().insert(known.name);
            let declared = v
                .output_dependencies
                .is_none_or(|deps| deps.contains(&known.vr));
            if !declared {
                self.missing.push(format!(
                    "{} changed ({a:e} -> {b:e}) when the known {} was perturbed (point {}), \
                     but its dependencies do not list it",
                    v.name, known.name, self.points
                ));
            }
            if known.causality == Causality::Input {
                self.seen.insert((v.vr, known.vr));
            }
        }
    }

    /// Perturbs every state, every input and the time of `fmu`, a Model Exchange
    /// instance in Continuous-Time Mode at time `t`, and checks the declared dependencies. The
    /// instance is left as it was found (states, inputs and time restored).
    pub fn perturb(&mut self, fmu: &Fmu, t: f64) {
        self.points += 1;
        let unknowns = self.unknowns();
        let states: Vec<&'static Variable> = self
            .info
            .states()
            .into_iter()
            .map(|s| s.expect("a state in the table"))
            .collect();
        let (st, x0) = fmu.states(states.len());
        assert_eq!(st, OK);
        // the baseline as every perturbation's restore leaves it
        assert_eq!(fmu.set_states(&x0), OK);
        let base = self.read(fmu, &unknowns);
        for (j, s) in states.iter().enumerate() {
            let mut x = x0.clone();
            x[j] += step(x0[j], s.nominal.unwrap_or(1.0), s);
            assert_eq!(fmu.set_states(&x), OK, "state {}: {:?}", s.name, take_log());
            let now = self.read(fmu, &unknowns);
            self.check(&unknowns, &base, &now, s);
            assert_eq!(fmu.set_states(&x0), OK);
            assert_eq!(
                self.read(fmu, &unknowns),
                base,
                "not restored after {}",
                s.name
            );
        }
        let inputs = self
            .info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input && v.ty == VarType::Real);
        for u in inputs {
            let u0 = fmu.real(u.vr);
            let h = step(u0, 1.0, u);
            assert_eq!(
                fmu.set_real(u.vr, u0 + h),
                OK,
                "{}: {:?}",
                u.name,
                take_log()
            );
            let now = self.read(fmu, &unknowns);
            self.check(&unknowns, &base, &now, u);
            assert_eq!(fmu.set_real(u.vr, u0), OK);
            assert_eq!(
                self.read(fmu, &unknowns),
                base,
                "not restored after {}",
                u.name
            );
        }
        if let Some(time) = self
            .info
            .variables
            .iter()
            .find(|v| v.causality == Causality::Independent)
        {
            assert_eq!(fmu.set_time(t + 1e-3), OK, "{:?}", take_log());
            let now = self.read(fmu, &unknowns);
            self.check(&unknowns, &base, &now, time);
            assert_eq!(fmu.set_time(t), OK, "{:?}", take_log());
        }
        // The discrete inputs change in Event Mode only: set there, the event iterated, and
        // read back in Continuous-Time Mode.
        let discrete = self.info.variables.iter().filter(|v| {
            v.causality == Causality::Input && matches!(v.ty, VarType::Integer | VarType::Boolean)
        });
        for u in discrete {
            let (was, perturbed) = match u.ty {
                VarType::Boolean => {
                    let b = fmu.boolean(u.vr);
                    (Discrete::Boolean(b), Discrete::Boolean(!b))
                }
                _ => {
                    let i = fmu.integer(u.vr);
                    let up = u.max.is_none_or(|m| f64::from(i) + 1.0 <= m);
                    (
                        Discrete::Integer(i),
                        Discrete::Integer(if up { i + 1 } else { i - 1 }),
                    )
                }
            };
            event(fmu, u, perturbed);
            let now = self.read(fmu, &unknowns);
            self.check(&unknowns, &base, &now, u);
            event(fmu, u, was);
            assert_eq!(
                self.read(fmu, &unknowns),
                base,
                "not restored after {}",
                u.name
            );
        }
        assert_eq!(
            self.read(fmu, &unknowns),
            base,
            "not restored after the time"
        );
    }

    /// Asserts, after the operating points, that every output and derivative declares its
    /// dependencies, that every change seen was declared, and that
    /// every input a Real output or derivative declares changed it at one of them at least
    /// (Integer and Boolean outputs, which a small perturbation need not flip, are left out;
    /// String inputs are not perturbed).
    pub fn assert_declared(&self) {
        assert!(self.points > 0, "no operating point was perturbed");
        if report() {
            eprintln!("{}: {:#?}", self.info.model_identifier, self.observed);
        }
        assert!(
            self.missing.is_empty(),
            "{}: undeclared dependencies:\n{}\nobserved: {:#?}",
            self.info.model_identifier,
            self.missing.join("\n"),
            self.observed
        );
        let undeclared: Vec<&str> = self
            .unknowns()
            .iter()
            .map(|u| u.var())
            .filter(|v| v.output_dependencies.is_none())
            .map(|v| v.name)
            .collect();
        assert!(
            undeclared.is_empty(),
            "{}: no dependencies declared (a master must assume every known) for {undeclared:?}",
            self.info.model_identifier
        );
        let mut unreal = Vec::new();
        for u in self.unknowns() {
            let v = u.var();
            if v.ty != VarType::Real {
                continue;
            }
            for d in v.output_dependencies.unwrap_or(&[]) {
                let k = self.info.variables.iter().find(|k| k.vr == *d).unwrap();
                let perturbed = k.causality == Causality::Input && k.ty != VarType::String;
                if perturbed && !self.seen.contains(&(v.vr, k.vr)) {
                    unreal.push(format!("{} <- {}", v.name, k.name));
                }
            }
        }
        assert!(
            unreal.is_empty() || report(),
            "{}: declared direct feedthroughs that perturbing the input never showed at the {} \
             operating points:\n{}",
            self.info.model_identifier,
            self.points,
            unreal.join("\n")
        );
    }
}

/// A value of a discrete input.
#[derive(Clone, Copy)]
enum Discrete {
    Boolean(bool),
    Integer(i32),
}

/// Sets the discrete input `u` to `value` in Event Mode, iterates the event, and goes back to
/// Continuous-Time Mode.
fn event(fmu: &Fmu, u: &Variable, value: Discrete) {
    assert_eq!(fmu.enter_event_mode(), OK, "{:?}", take_log());
    let st = match value {
        Discrete::Boolean(b) => fmu.set_boolean(u.vr, b),
        Discrete::Integer(i) => fmu.set_integer(u.vr, i),
    };
    assert_eq!(st, OK, "{}: {:?}", u.name, take_log());
    loop {
        let (st, e) = fmu.new_discrete_states();
        assert_eq!(st, OK, "{}: {:?}", u.name, take_log());
        if e.newDiscreteStatesNeeded == 0 {
            break;
        }
    }
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
}

/// A small relative step of `x` (at least `scale` x 1e-6), inward of `v`'s upper bound.
fn step(x: f64, scale: f64, v: &Variable) -> f64 {
    let h = 1e-6 * x.abs().max(scale);
    match v.max {
        Some(max) if x + h > max => -h,
        _ => h,
    }
}

/// Set AEM_STRUCTURE_REPORT=1 to print what was observed instead of failing on an unreal
/// feedthrough (to write the declarations from).
fn report() -> bool {
    std::env::var_os("AEM_STRUCTURE_REPORT").is_some()
}
