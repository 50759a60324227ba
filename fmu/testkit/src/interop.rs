//! Generic interoperability checks of an FMU crate against its own variable table, run
//! in-process through the generated `fmi2*` functions:
//!
//! - [`check_declared_ranges`]: every declared `min`/`max` of a Real or Integer parameter or
//!   input is the bound the model validates (outside: `fmi2SetReal` refuses it naming the
//!   variable; inside: initialization succeeds; at the bound: accepted, or refused at
//!   initialization naming the variable for an exclusive bound), and a side without a
//!   declared bound has no hidden check.
//! - [`check_initialization_values`]: in Initialization Mode every output, calculated
//!   parameter and local reads (fmi2OK) the value it has right after
//!   `fmi2ExitInitializationMode`, bit for bit; a value set in Initialization Mode changes what
//!   the next get returns exactly as in a fresh instance that had it from the start.
//! - [`check_dependencies`]: the `InitialUnknowns` and `Outputs` dependencies of the table
//!   are sound: perturbing a known changes only the unknowns that list it.
//! - [`check_state_restore_per_parameter`]: for every parameter, the serialized FMU state of
//!   an instance with that parameter perturbed, restored into a fresh default instance,
//!   continues exactly as the original (the restore takes the state's parameters).
//! - [`check_refused_sets_change_nothing`]: every `fmi2Set*` the layer or the model refuses
//!   (out of range, NaN/inf, wrong type, not UTF-8, a value the model refuses in Step Mode)
//!   returns `fmi2Error` with a log line naming the function, keeps the old value and the
//!   instance's state: the run goes on bit-identically to one that never saw the call.

use crate::{take_log, Exports, Fmu, ERROR, OK};
use aem_fmu::{Causality, Initial, Start, VarType, Variability, Variable};

/// A value to set on a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// A base configuration: values set (in Initialization Mode) before the check.
pub type Config<'a> = &'a [(&'a str, Value)];

fn var(x: &Exports, name: &str) -> &'static Variable {
    x.info
        .variable(name)
        .unwrap_or_else(|| panic!("{}: no variable {name:?}", x.info.model_identifier))
}

/// Set `value` on `v`; the status.
pub fn set(fmu: &Fmu, v: &Variable, value: &Value) -> u32 {
    match value {
        Value::Real(r) => fmu.set_real(v.vr, *r),
        Value::Integer(i) => fmu.set_integer(v.vr, *i),
        Value::Boolean(b) => fmu.set_boolean(v.vr, *b),
        Value::String(s) => fmu.set_string(v.vr, s),
    }
}

fn apply(fmu: &Fmu, x: &Exports, config: Config) {
    for (name, value) in config {
        let st = set(fmu, var(x, name), value);
        assert_eq!(st, OK, "setting {name} = {value:?}: {:?}", take_log());
    }
}

/// A fresh instance in Initialization Mode (start 0, stop `stop`) with `config` set.
fn entered(x: &'static Exports, config: Config, stop: f64) -> Fmu {
    let fmu = Fmu::instantiate(x);
    assert_eq!(fmu.setup(0.0, stop), OK);
    assert_eq!(fmu.enter(), OK);
    apply(&fmu, x, config);
    fmu
}

/// The value of `v` as exact bits (Real bits, Integer, Boolean; String bytes hashed as text),
/// with the status of the get.
fn read(fmu: &Fmu, v: &Variable) -> (u32, String) {
    match v.ty {
        VarType::Real => {
            let (st, r) = fmu.try_real(v.vr);
            (st, format!("{:016x} ({r:e})", r.to_bits()))
        }
        VarType::Integer => (OK, fmu.integer(v.vr).to_string()),
        VarType::Boolean => (OK, fmu.boolean(v.vr).to_string()),
        VarType::String => (OK, fmu.string(v.vr)),
    }
}

/// The initial unknowns of the table: outputs, calculated parameters, locals.
fn unknowns(x: &Exports) -> Vec<&'static Variable> {
    x.info
        .variables
        .iter()
        .filter(|v| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter | Causality::Local
            )
        })
        .collect()
}

fn read_all(fmu: &Fmu, vars: &[&'static Variable], when: &str) -> Vec<String> {
    vars.iter()
        .map(|v| {
            let (st, val) = read(fmu, v);
            assert_eq!(
                st,
                OK,
                "{when}: get {} gave status {st}: {:?}",
                v.name,
                take_log()
            );
            val
        })
        .collect()
}

/// The knowns a master may set before initialization ends: parameters with initial exact and
/// inputs (not the independent variable).
fn knowns(x: &Exports) -> Vec<&'static Variable> {
    x.info
        .variables
        .iter()
        .filter(|v| {
            v.causality == Causality::Input
                || (v.causality == Causality::Parameter
                    && v.effective_initial() == Some(Initial::Exact)
                    && v.variability != Variability::Constant)
        })
        .collect()
}

fn start_f64(v: &Variable) -> f64 {
    match v.start {
        Some(Start::Real(r)) => r,
        Some(Start::Integer(i)) => i as f64,
        _ => 0.0,
    }
}

fn numeric(v: &Variable, x: f64) -> Value {
    match v.ty {
        VarType::Integer => Value::Integer(x as i32),
        _ => Value::Real(x),
    }
}

/// (status of the set, status of the exit, log) for `value` on `v` over `config`.
fn attempt(x: &'static Exports, config: Config, v: &Variable, value: &Value) -> (u32, u32, String) {
    let fmu = entered(x, config, 10.0);
    take_log();
    let st_set = set(&fmu, v, value);
    if st_set != OK {
        return (st_set, ERROR, format!("{:?}", take_log()));
    }
    let st_exit = fmu.exit();
    (st_set, st_exit, format!("{:?}", take_log()))
}

/// See the module documentation. `relational` names variables that are also limited by another
/// parameter (e.g. an initial temperature below the melting point, a band's upper edge above
/// its lower edge): for them only the refusal outside the declared bounds is checked.
pub fn check_declared_ranges(x: &'static Exports, configs: &[Config], relational: &[&str]) {
    let vars: Vec<&Variable> = knowns(x)
        .into_iter()
        .filter(|v| matches!(v.ty, VarType::Real | VarType::Integer))
        .collect();
    let mut problems = Vec::new();
    for config in configs {
        for v in &vars {
            let integer = v.ty == VarType::Integer;
            let nudge = |b: f64| {
                if integer {
                    1.0
                } else {
                    (b.abs() * 1e-9).max(1e-12)
                }
            };
            let mut expect = |what: &str, value: f64, ok: &dyn Fn(u32, u32, &str) -> bool| {
                let (s, e, log) = attempt(x, config, v, &numeric(v, value));
                if !ok(s, e, &log) {
                    problems.push(format!(
                        "{} = {value:e} ({what}) over {config:?}: set {s}, exit {e}, log {log}",
                        v.name
                    ));
                }
            };
            let named = |log: &str| log.contains(&format!("'{}'", v.name)) || log.contains(v.name);
            for (bound, sign) in [(v.min, -1.0), (v.max, 1.0)] {
                match bound {
                    Some(b) => {
                        expect(
                            "outside the declared bound",
                            b + sign * nudge(b),
                            &|s, _, log| s == ERROR && named(log),
                        );
                        if relational.contains(&v.name) {
                            continue;
                        }
                        expect("at the declared bound", b, &|s, e, log| {
                            s == OK && (e == OK || (e == ERROR && named(log)))
                        });
                        let other = if sign < 0.0 { v.max } else { v.min };
                        let inside = b - sign * nudge(b);
                        if other.is_none_or(|o| (inside - o) * sign > 0.0) {
                            expect("just inside the declared bound", inside, &|s, e, _| {
                                s == OK && e == OK
                            });
                        }
                    }
                    None if !relational.contains(&v.name) => {
                        let far = sign * 10.0 * (start_f64(v).abs() + 1.0);
                        let far = if integer { far.clamp(-1e6, 1e6) } else { far };
                        expect("no declared bound on this side", far, &|s, e, _| {
                            s == OK && e == OK
                        });
                    }
                    None => {}
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{}: declared ranges do not match the validation:\n  {}",
        x.info.model_identifier,
        problems.join("\n  ")
    );
}

/// See the module documentation. `probes` are (variable, other value) pairs set in
/// Initialization Mode after a first read.
pub fn check_initialization_values(x: &'static Exports, config: Config, probes: &[(&str, Value)]) {
    let vars = unknowns(x);
    // The values in Initialization Mode equal those right after exit.
    let fmu = entered(x, config, 10.0);
    let during = read_all(&fmu, &vars, "in Initialization Mode");
    assert_eq!(fmu.exit(), OK, "exit: {:?}", take_log());
    let after = read_all(&fmu, &vars, "after exit");
    for ((v, a), b) in vars.iter().zip(&during).zip(&after) {
        assert_eq!(
            a, b,
            "{}: {} in Initialization Mode, {} after exit",
            v.name, a, b
        );
    }
    // A set in Initialization Mode changes the next get as if it had been set from the start.
    for (name, value) in probes {
        let v = var(x, name);
        let fmu = entered(x, config, 10.0);
        let before = read_all(&fmu, &vars, "before the probe");
        assert_eq!(set(&fmu, v, value), OK, "set {name}: {:?}", take_log());
        let changed = read_all(&fmu, &vars, "after the probe");
        assert_ne!(
            before, changed,
            "setting {name} = {value:?} changed no initial value"
        );
        let mut with: Vec<(&str, Value)> = config.to_vec();
        with.push((name, value.clone()));
        let fresh = entered(x, &with, 10.0);
        let expected = read_all(&fresh, &vars, "fresh");
        for ((u, a), b) in vars.iter().zip(&changed).zip(&expected) {
            assert_eq!(
                a, b,
                "after setting {name}: {} is {a}, a fresh instance gives {b}",
                u.name
            );
        }
        assert_eq!(fmu.exit(), OK);
        let after = read_all(&fmu, &vars, "after exit");
        assert_eq!(after, expected, "after setting {name} and exiting");
    }
}

/// A perturbed value of a known for the dependency check (from its value in `config`, else
/// its start value).
fn perturbed(v: &Variable, probes: &[(&str, Value)], config: Config) -> Option<Value> {
    if let Some((_, p)) = probes.iter().find(|(n, _)| *n == v.name) {
        return Some(p.clone());
    }
    let clamp = |x: f64| {
        let x = v.max.map_or(x, |m| x.min(m));
        v.min.map_or(x, |m| x.max(m))
    };
    let current = match config.iter().find(|(n, _)| *n == v.name) {
        Some((_, Value::Real(r))) => Some(Start::Real(*r)),
        Some((_, Value::Integer(i))) => Some(Start::Integer(*i)),
        Some((_, Value::Boolean(b))) => Some(Start::Boolean(*b)),
        Some((_, Value::String(_))) => None,
        None => v.start,
    };
    match (v.ty, current) {
        (VarType::Real, Some(Start::Real(r))) => {
            let up = clamp(r * (1.0 + 1e-3) + 1e-3);
            let p = if up != r {
                up
            } else {
                clamp(r * (1.0 - 1e-3) - 1e-3)
            };
            Some(Value::Real(p))
        }
        (VarType::Integer, Some(Start::Integer(i))) => {
            let up = clamp(i as f64 + 1.0) as i32;
            Some(Value::Integer(if up != i {
                up
            } else {
                clamp(i as f64 - 1.0) as i32
            }))
        }
        (VarType::Boolean, Some(Start::Boolean(b))) => Some(Value::Boolean(!b)),
        _ => None,
    }
}

/// See the module documentation. `probes` give the perturbed values of Strings (and override
/// the default perturbation, start * (1 + 1e-3) + 1e-3 within the bounds); `unprobed` names
/// knowns that cannot be perturbed alone in `config` (say, a custom gas constant that the
/// built-in gas refuses); `step` is the communication step taken before the `Outputs` check.
pub fn check_dependencies(
    x: &'static Exports,
    config: Config,
    probes: &[(&str, Value)],
    unprobed: &[&str],
    step: f64,
) {
    let vars = unknowns(x);
    let mut problems = Vec::new();
    for v in &vars {
        if v.causality != Causality::Local && v.initial_dependencies.is_none() {
            problems.push(format!(
                "{}: no InitialUnknowns dependencies declared",
                v.name
            ));
        }
        if v.causality == Causality::Output && v.output_dependencies.is_none() {
            problems.push(format!("{}: no Outputs dependencies declared", v.name));
        }
    }
    let base = read_all(&entered(x, config, 1e6), &vars, "base");
    for k in knowns(x)
        .into_iter()
        .filter(|k| !unprobed.contains(&k.name))
    {
        let Some(value) = perturbed(k, probes, config) else {
            continue;
        };
        let fmu = entered(x, config, 1e6);
        assert_eq!(
            set(&fmu, k, &value),
            OK,
            "set {} = {value:?}: {:?}",
            k.name,
            take_log()
        );
        let now = read_all(&fmu, &vars, &format!("after perturbing {}", k.name));
        for ((u, a), b) in vars.iter().zip(&base).zip(&now) {
            if a != b {
                if let Some(deps) = u.initial_dependencies {
                    if !deps.contains(&k.vr) {
                        problems.push(format!(
                            "InitialUnknowns: {} changes with {} ({a} -> {b}) but does not list it",
                            u.name, k.name
                        ));
                    }
                }
            }
        }
    }
    // Outputs: inputs set at a communication point, read before the next step.
    let outputs: Vec<&Variable> = vars
        .iter()
        .copied()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    for k in knowns(x)
        .into_iter()
        .filter(|v| v.causality == Causality::Input)
    {
        let Some(value) = perturbed(k, probes, config) else {
            continue;
        };
        let fmu = entered(x, config, 1e6);
        assert_eq!(fmu.exit(), OK, "exit: {:?}", take_log());
        assert_eq!(fmu.step(0.0, step), OK, "step: {:?}", take_log());
        let before = read_all(&fmu, &outputs, "after the step");
        assert_eq!(set(&fmu, k, &value), OK, "set {}: {:?}", k.name, take_log());
        let after = read_all(&fmu, &outputs, "after the input");
        for ((u, a), b) in outputs.iter().zip(&before).zip(&after) {
            if a != b {
                if let Some(deps) = u.output_dependencies {
                    if !deps.contains(&k.vr) {
                        problems.push(format!(
                            "Outputs: {} changes at once with input {} ({a} -> {b}) but does not list it",
                            u.name, k.name
                        ));
                    }
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{}: unsound dependencies:\n  {}",
        x.info.model_identifier,
        problems.join("\n  ")
    );
}

/// The experiment of [`check_state_restore_per_parameter`].
pub struct RestoreCheck<'a> {
    /// Settings of every instance (the perturbed, the fresh one and the references), e.g.
    /// inputs that make the parameters act.
    pub base: Config<'a>,
    /// Perturbed values instead of the generic one (start * (1 + 1e-3) + 1e-3 within the
    /// declared bounds; Integer + 1; Boolean flipped): every String parameter needs one.
    pub probes: &'a [(&'a str, Value)],
    /// Settings that go with a parameter's perturbation (say, gas = "custom" with a custom
    /// gas constant); the generic perturbation starts from the value they give it. The
    /// reference of that parameter is a run with these settings, unperturbed.
    pub along: &'a [(&'a str, Config<'a>)],
    /// Parameters that are not perturbed, each with the reason.
    pub unprobed: &'a [(&'a str, &'a str)],
    /// Communication steps before the state is taken, and after it.
    pub steps_before: usize,
    pub steps_after: usize,
    /// The communication step size.
    pub step: f64,
    /// The least fraction of the perturbed parameters that must change some output or
    /// calculated parameter in the steps after the restore (else the check could not see a
    /// restore that reuses the unperturbed simulation).
    pub min_effective: f64,
}

/// The variables a restored instance must reproduce: every one but the independent variable.
fn restored(x: &Exports) -> Vec<&'static Variable> {
    x.info
        .variables
        .iter()
        .filter(|v| v.causality != Causality::Independent)
        .collect()
}

/// A fresh instance with `settings` set, initialized.
fn initialized(x: &'static Exports, settings: &[Config], what: &str) -> Fmu {
    let fmu = Fmu::instantiate_quiet(x);
    assert_eq!(fmu.setup(0.0, 1e6), OK);
    assert_eq!(fmu.enter(), OK);
    for config in settings {
        apply(&fmu, x, config);
    }
    assert_eq!(
        fmu.exit(),
        OK,
        "{what}: exit refused {settings:?} (give the parameter a probe, settings along or \
         list it as unprobed): {:?}",
        take_log()
    );
    fmu
}

/// `n` steps of `h` from step index `from`, the values of `vars` after each.
fn run(
    fmu: &Fmu,
    vars: &[&'static Variable],
    from: usize,
    n: usize,
    h: f64,
    what: &str,
) -> Vec<Vec<String>> {
    (from..from + n)
        .map(|i| {
            let t = i as f64 * h;
            assert_eq!(
                fmu.step(t, h),
                OK,
                "{what}: step at t = {t}: {:?}",
                take_log()
            );
            read_all(fmu, vars, what)
        })
        .collect()
}

/// See the module documentation: for every parameter (causality parameter, not
/// [`RestoreCheck::unprobed`]), instance A has it perturbed, is initialized and takes
/// `steps_before` steps; its serialized FMU state is deserialized and set into a fresh
/// instance B with the default parameters (initialized); then A and B take `steps_after`
/// steps, and every variable of B equals A's bit for bit, right after the restore and after
/// each step. A's steps after the restore are also compared with those of an unperturbed
/// reference: at least `min_effective` of the parameters must change them (those that do
/// not are printed), so choose `base` and the steps such that the parameters act after the
/// state is taken.
pub fn check_state_restore_per_parameter(x: &'static Exports, c: &RestoreCheck) {
    let id = x.info.model_identifier;
    let all = restored(x);
    let unknowns = unknowns(x);
    // where the unknowns are in `all`
    let in_unknowns: Vec<usize> = unknowns
        .iter()
        .map(|u| {
            all.iter()
                .position(|v| std::ptr::eq(*v, *u))
                .expect("an unknown is restored")
        })
        .collect();
    let (k, m, h) = (c.steps_before, c.steps_after, c.step);
    // The steps after the restore point of an unperturbed run: where a restore that
    // reused the unperturbed simulation would show.
    let reference = |along: Config| {
        let fmu = initialized(x, &[c.base, along], "reference");
        run(&fmu, &unknowns, 0, k + m, h, "reference").split_off(k)
    };
    let default_run = reference(&[]);
    let mut problems = Vec::new();
    let (mut probed, mut ineffective) = (Vec::new(), Vec::new());
    for p in x.info.variables.iter().filter(|v| {
        v.causality == Causality::Parameter && !c.unprobed.iter().any(|(n, _)| *n == v.name)
    }) {
        let along = c
            .along
            .iter()
            .find(|(n, _)| *n == p.name)
            .map_or(&[][..], |(_, a)| *a);
        let Some(value) = perturbed(p, c.probes, along) else {
            problems.push(format!(
                "{}: no perturbation (give a probe or list it as unprobed)",
                p.name
            ));
            continue;
        };
        probed.push(p.name);
        let perturbation = [(p.name, value.clone())];
        let what = format!("{} = {value:?}", p.name);
        // A: perturbed, `k` steps, its state.
        let a = initialized(x, &[c.base, along, &perturbation], &what);
        run(&a, &unknowns, 0, k, h, &what);
        let mut a_run: Vec<Vec<String>> = Vec::new();
        let s = a.get_state();
        let bytes = a.serialize(s);
        a.free_state(s);
        // B: the default parameters, A's state.
        let b = initialized(x, &[c.base], "the default instance");
        let sb = b
            .deserialize(&bytes)
            .unwrap_or_else(|st| panic!("{what}: deserialize gave {st}: {:?}", take_log()));
        assert_eq!(b.set_state(sb), OK, "{what}: set state: {:?}", take_log());
        b.free_state(sb);
        let mut diverged = None;
        for i in 0..=m {
            let (va, vb) = if i == 0 {
                (read_all(&a, &all, &what), read_all(&b, &all, "restored"))
            } else {
                let step = |fmu: &Fmu, what: &str| run(fmu, &all, k + i - 1, 1, h, what).remove(0);
                (step(&a, &what), step(&b, "restored"))
            };
            if let Some(j) = (0..all.len()).find(|&j| va[j] != vb[j]) {
                diverged = Some(format!(
                    "{what}: {i} step(s) after the restore, {} is {} in the restored instance, {} in the original",
                    all[j].name, vb[j], va[j]
                ));
                break;
            }
            if i > 0 {
                a_run.push(in_unknowns.iter().map(|&j| va[j].clone()).collect());
            }
        }
        if let Some(d) = diverged {
            problems.push(d);
            continue;
        }
        let unperturbed = if along.is_empty() {
            &default_run
        } else {
            &reference(along)
        };
        if a_run == *unperturbed {
            ineffective.push(p.name);
        }
    }
    assert!(
        problems.is_empty(),
        "{id}: restored states do not continue as the original:\n  {}",
        problems.join("\n  ")
    );
    if !ineffective.is_empty() {
        eprintln!("{id}: perturbing these parameters changes no output after the restore: {ineffective:?}");
    }
    let effective = probed.len() - ineffective.len();
    assert!(
        effective as f64 >= c.min_effective * probed.len() as f64,
        "{id}: only {effective} of {} perturbed parameters change the run (not changed by {ineffective:?}): \
         the check cannot tell a restore from the default simulation",
        probed.len()
    );
}

/// Values of `v` that `fmi2Set*` refuses whatever the model, with what the log line says: NaN
/// and inf, just outside a declared bound, a value of another type.
fn refused_values(v: &Variable) -> Vec<(Value, &'static str)> {
    let outside = |bound: Option<f64>, dir: f64| {
        let in_i32 = |b: &f64| v.ty != VarType::Integer || b.abs() < i32::MAX as f64;
        bound.filter(in_i32).map(|b| match v.ty {
            VarType::Integer => (Value::Integer((b + dir) as i32), "is outside"),
            _ => (Value::Real(b + dir * b.abs().max(1.0)), "is outside"),
        })
    };
    let mut vals = match v.ty {
        VarType::Real => vec![
            (Value::Real(f64::NAN), "must be finite"),
            (Value::Real(f64::INFINITY), "must be finite"),
        ],
        _ => vec![],
    };
    if matches!(v.ty, VarType::Real | VarType::Integer) {
        vals.extend(outside(v.min, -1.0));
        vals.extend(outside(v.max, 1.0));
    }
    vals.push((wrong_type(v), "is of type"));
    vals
}

/// A value of another FMI type than `v`'s.
fn wrong_type(v: &Variable) -> Value {
    match v.ty {
        VarType::Real => Value::Integer(1),
        _ => Value::Real(1.0),
    }
}

/// Every refused set on the variables `vars` of `fmu`: fmi2Error, a log line naming `fname`
/// (the function), and the value read back unchanged (`when` names the phase in messages).
fn refuse_all(
    fmu: &Fmu,
    vars: &[&'static Variable],
    model_refused: &[(&Variable, Value)],
    when: &str,
) {
    for v in vars {
        let before = read(fmu, v);
        let mut tries = refused_values(v);
        tries.extend(
            model_refused
                .iter()
                .filter(|(m, _)| m.vr == v.vr)
                .map(|(_, val)| (val.clone(), "(the call changed nothing)")),
        );
        for (val, needle) in tries {
            take_log();
            let st = match val {
                Value::Integer(i) if v.ty != VarType::Integer => fmu.set_integer(v.vr, i),
                Value::Real(r) if v.ty != VarType::Real => fmu.set_real(v.vr, r),
                ref val => set(fmu, v, val),
            };
            let log = take_log();
            assert_eq!(
                st, ERROR,
                "{when}: {} = {val:?} was accepted: {log:?}",
                v.name
            );
            assert!(
                log.iter()
                    .any(|(_, m)| m.contains("fmi2Set") && m.contains(needle)),
                "{when}: {} = {val:?}: no log line with {needle:?}: {log:?}",
                v.name
            );
            assert_eq!(
                read(fmu, v),
                before,
                "{when}: {} = {val:?} changed it",
                v.name
            );
        }
        if v.ty == VarType::String {
            take_log();
            assert_eq!(
                fmu.set_string_bytes(v.vr, c"caf\xe9"),
                ERROR,
                "{when}: {}",
                v.name
            );
            crate::assert_logged(&["fmi2SetString: argument value[0] is not valid UTF-8"]);
            assert_eq!(
                read(fmu, v),
                before,
                "{when}: {} = invalid UTF-8 changed it",
                v.name
            );
        }
    }
}

/// See the module documentation: over `config`, refused sets of every parameter and input
/// before initialization and of every input and tunable parameter in Step Mode, plus the
/// values `model_refused` (name, value) that only the model refuses in Step Mode; then one
/// step of `step`, whose outputs must equal, bit for bit, those of an instance that never saw
/// the refused calls.
pub fn check_refused_sets_change_nothing(
    x: &'static Exports,
    config: Config,
    model_refused: &[(&str, Value)],
    step: f64,
) {
    let model_refused: Vec<(&Variable, Value)> = model_refused
        .iter()
        .map(|(n, val)| (var(x, n), val.clone()))
        .collect();
    let outputs: Vec<&Variable> = unknowns(x);
    let run = |probe: bool| {
        let fmu = entered(x, config, 10.0 * step);
        if probe {
            refuse_all(&fmu, &knowns(x), &[], "Initialization Mode");
        }
        assert_eq!(fmu.exit(), OK, "exit: {:?}", take_log());
        if probe {
            let settable: Vec<&Variable> = x
                .info
                .variables
                .iter()
                .filter(|v| v.settable_after_init())
                .collect();
            refuse_all(&fmu, &settable, &model_refused, "Step Mode");
        }
        assert_eq!(fmu.step(0.0, step), OK, "step: {:?}", take_log());
        read_all(&fmu, &outputs, "after the step")
    };
    let reference = run(false);
    assert_eq!(run(true), reference, "refused sets changed the run");
}
