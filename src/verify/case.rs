//! The benchmark cases on disk, and how one is simulated.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::master::{prepare, Overrides};
use crate::system::{Connection, Experiment, FmuEntry, ParamValue, SystemFile};
use crate::table::Table;

use super::units::{units_of_fmu_folder, Unit};
use super::{Options, VerifyError};

pub(crate) fn is_system(o: &Options) -> bool {
    o.system.is_some()
}

/// Builds the system a case runs: a single-FMU system named "fmu", or the case's system file
/// with its FMUs taken from `fmu_dir`.
fn case_system(
    case_dir: &Path,
    o: &Options,
    fmu_dir: &Path,
    tolerance: Option<f64>,
) -> Result<(SystemFile, PathBuf), VerifyError> {
    let experiment = Experiment {
        start_time: o.start_time,
        stop_time: o.stop_time,
        step_size: o.step_size,
        output_interval: None,
        output_schedule: vec![],
        tolerance,
        input_interpolation: true,
        mode: Default::default(),
    };
    let mut parameters = o.parameters.clone();
    if let Some(t) = tolerance {
        for p in &o.tolerance_parameters {
            parameters.insert(p.clone(), ParamValue::Real(t));
        }
    }
    match (&o.fmu, &o.system) {
        (Some(id), None) => {
            let entry = FmuEntry {
                fmu: None,
                path: Some(fmu_dir.join(format!("{id}.fmu"))),
                parameters,
            };
            let sys = SystemFile {
                description: o.description.clone(),
                experiment,
                fmus: BTreeMap::from([("fmu".to_string(), entry)]),
                connections: Vec::<Connection>::new(),
                metrics: BTreeMap::new(),
            };
            Ok((sys, case_dir.to_path_buf()))
        }
        (None, Some(path)) => {
            let path = case_dir.join(path);
            let mut sys = SystemFile::load(&path)?;
            // The system file's mode (co-simulation or model exchange) is the case's.
            let mode = std::mem::take(&mut sys.experiment.mode);
            sys.experiment = Experiment { mode, ..experiment };
            for f in sys.fmus.values_mut() {
                if let Some(id) = f.fmu.take() {
                    f.path = Some(fmu_dir.join(format!("{id}.fmu")));
                }
            }
            for (name, v) in &parameters {
                let (inst, p) = name.split_once('.').ok_or_else(|| {
                    VerifyError::Options(format!(
                        "parameter '{name}': write instance.name in a system case"
                    ))
                })?;
                sys.fmus
                    .get_mut(inst)
                    .ok_or_else(|| {
                        VerifyError::Options(format!("parameter '{name}': no instance '{inst}'"))
                    })?
                    .parameters
                    .insert(p.into(), v.clone());
            }
            Ok((sys, path.parent().unwrap().to_path_buf()))
        }
        _ => Err(VerifyError::Options(
            "give exactly one of 'fmu' and 'system'".into(),
        )),
    }
}

/// Column name of a case variable in the master's CSV.
fn column(o: &Options, var: &str) -> String {
    if var == "time" {
        "time".into()
    } else if is_system(o) {
        var.to_string()
    } else {
        format!("fmu.{var}")
    }
}

/// A case's simulation: its table and the units of its variables.
pub struct Simulated {
    /// x (time, the abscissa variable or the swept parameter) and the compared variables; a
    /// variable the FMUs do not have is left out (the comparison says so).
    pub table: Table,
    /// The units of the table's variables, from the FMUs' model descriptions.
    pub units: BTreeMap<String, Unit>,
}

/// (instance, variable) of a case variable.
fn instance_var<'a>(o: &Options, var: &'a str) -> Option<(&'a str, &'a str)> {
    if is_system(o) {
        var.split_once('.')
    } else {
        Some(("fmu", var))
    }
}

/// The units of `vars`, from the model descriptions of the prepared system's FMUs.
fn units_of(
    o: &Options,
    prepared: &crate::master::Prepared,
    vars: &[String],
) -> Result<BTreeMap<String, Unit>, VerifyError> {
    use fmi::traits::FmiImport;
    let mut by_instance = BTreeMap::new();
    for u in &prepared.units {
        let units = units_of_fmu_folder(u.import.archive_path())
            .map_err(|e| VerifyError::Options(format!("{}: {e}", u.path.display())))?;
        by_instance.insert(u.name.as_str(), units);
    }
    let mut out = BTreeMap::new();
    for v in vars {
        let unit = if v == "time" {
            Some(Unit::plain("s"))
        } else {
            instance_var(o, v)
                .and_then(|(inst, name)| by_instance.get(inst).and_then(|u| u.get(name)))
                .cloned()
        };
        out.insert(v.clone(), unit.unwrap_or_default());
    }
    Ok(out)
}

/// A single-FMU case's parameter that does not fit the FMU is its `options.toml`'s error:
/// "<dir>/options.toml: key `parameters.esr`: 'esr' is a Real variable, got \"none\"".
fn options_error(case_dir: &Path, o: &Options, e: crate::master::MasterError) -> VerifyError {
    // "fmus.fmu.parameters.esr: why" (the value does not fit the variable's type) or
    // "fmu.esr = -1 Ohm is below the minimum 0 Ohm" (outside its declared range).
    let parameter = e
        .message
        .strip_prefix("fmus.fmu.parameters.")
        .and_then(|m| m.split_once(": "))
        .or_else(|| {
            let m = e.message.strip_prefix("fmu.")?;
            let name = m.split([' ', '=']).next()?;
            Some((name.strip_suffix("_deg").unwrap_or(name), m))
        });
    match parameter {
        Some((name, why)) if e.call == "system file" && !is_system(o) => {
            VerifyError::Options(format!(
                "{}: key `parameters.{name}`: {why}",
                case_dir.join("options.toml").display()
            ))
        }
        _ => e.into(),
    }
}

/// Runs a case: its table and units.
pub fn simulate_case(
    case_dir: &Path,
    o: &Options,
    fmu_dir: &Path,
    tolerance: Option<f64>,
) -> Result<Simulated, VerifyError> {
    let (sys, sys_dir) = case_system(case_dir, o, fmu_dir, tolerance)?;
    let prepared = prepare(sys, &sys_dir).map_err(|e| options_error(case_dir, o, e))?;
    let mut wanted: Vec<String> = vec![o
        .sweep
        .as_ref()
        .map_or(o.x.clone(), |s| s.parameter.clone())];
    for c in &o.compare {
        if !wanted.contains(&c.variable) {
            wanted.push(c.variable.clone());
        }
    }
    let units = units_of(o, &prepared, &wanted)?;
    let run = |overrides: &Overrides| -> Result<Table, VerifyError> {
        let mut buf = Vec::new();
        let out = prepared.run_with(overrides, Some(&mut buf as &mut dyn Write), |_| {});
        if let Some(e) = out.error {
            return Err(e.into());
        }
        Ok(Table::parse(
            std::str::from_utf8(&buf).unwrap(),
            "simulation",
        )?)
    };
    let mut table = Table {
        origin: "simulation".into(),
        ..Table::default()
    };
    match &o.sweep {
        None => {
            let t = run(&Default::default())?;
            for w in &wanted {
                if let Some(c) = t.col(&column(o, w)) {
                    table.names.push(w.clone());
                    table.cols.push(c.to_vec());
                }
            }
        }
        Some(sweep) => {
            let (inst, p) = instance_var(o, &sweep.parameter).ok_or_else(|| {
                VerifyError::Options("sweep.parameter: write instance.name in a system case".into())
            })?;
            let mut cols: Vec<Option<Vec<f64>>> = vec![Some(Vec::new()); wanted.len()];
            for v in &sweep.values {
                let mut ov = Overrides::new();
                ov.entry(inst.to_string())
                    .or_default()
                    .insert(p.to_string(), ParamValue::Real(*v));
                let t = run(&ov)?;
                for (k, w) in wanted.iter().enumerate() {
                    let last = if k == 0 {
                        Some(*v)
                    } else {
                        t.col(&column(o, w)).and_then(|c| c.last().copied())
                    };
                    cols[k] = cols[k].take().zip(last).map(|(mut c, x)| {
                        c.push(x);
                        c
                    });
                }
            }
            for (w, c) in wanted.iter().zip(cols) {
                if let Some(c) = c {
                    table.names.push(w.clone());
                    table.cols.push(c);
                }
            }
        }
    }
    Ok(Simulated { table, units })
}

/// A benchmark case on disk.
pub struct Case {
    pub name: String,
    pub dir: PathBuf,
    pub options: Options,
}

/// A case folder whose `options.toml` could not be read or is wrong.
#[derive(Debug, Clone)]
pub struct BrokenCase {
    pub name: String,
    pub file: PathBuf,
    /// "<file>: line 7, key `compare.rtol`: invalid type: string \"tight\", expected f64".
    pub error: String,
}

/// Every case folder under `root` (sorted by name): a case, or why its `options.toml` is
/// wrong. Only an unreadable `root` is an error.
pub fn load_cases(root: &Path) -> Result<Vec<Result<Case, BrokenCase>>, VerifyError> {
    let mut cases = Vec::new();
    let entries = std::fs::read_dir(root).map_err(|e| VerifyError::file(root, e))?;
    for e in entries {
        let dir = e.map_err(|e| VerifyError::file(root, e))?.path();
        let opt = dir.join("options.toml");
        if !opt.is_file() {
            continue;
        }
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        cases.push(match load_options(&opt) {
            Ok(options) => Ok(Case { name, dir, options }),
            Err(error) => Err(BrokenCase {
                name,
                file: opt,
                error,
            }),
        });
    }
    let name = |c: &Result<Case, BrokenCase>| match c {
        Ok(c) => c.name.clone(),
        Err(b) => b.name.clone(),
    };
    cases.sort_by_key(name);
    Ok(cases)
}

/// A case's options, or an error naming the file, the line and the key.
fn load_options(opt: &Path) -> Result<Options, String> {
    let file = opt.display();
    let text = std::fs::read_to_string(opt).map_err(|e| format!("{file}: {e}"))?;
    let options: Options = toml::from_str(&text).map_err(|e| toml_error(opt, &text, &e))?;
    if options.fmu.is_some() == options.system.is_some() {
        return Err(format!(
            "{file}: keys `fmu` and `system`: give exactly one of them"
        ));
    }
    if let Some(system) = &options.system {
        // Inside the benchmark set, so that a copied set (a distribution's) still works.
        if !crate::locate::stays_inside(system, 1) {
            return Err(format!(
                "{file}: key `system`: system = \"{}\" is outside the benchmark folder: keep the system file inside the benchmark set, relative to the case folder, so that a copied set still works",
                system.display()
            ));
        }
    }
    Ok(options)
}

/// "<file>: line 7, key `compare.rtol`: invalid type: string \"tight\", expected f64": the
/// line from the error's span, the key from the message (unknown or missing field) or from
/// the line (`key = value`), under the table the line is in.
pub(crate) fn toml_error(file: &Path, text: &str, e: &toml::de::Error) -> String {
    let message = e.message().trim();
    let line_no = e
        .span()
        .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let lines: Vec<&str> = text.lines().collect();
    let line = line_no.and_then(|n| lines.get(n - 1)).copied();
    // "[parameters]" -> "parameters", "[[compare]]" -> "compare".
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[')
            .then(|| l.trim_matches(|c| c == '[' || c == ']').trim().to_string())
    };
    let missing = message.starts_with("missing field");
    let table = if missing {
        // A missing field's span is its whole table, from its header (none at the top).
        line.and_then(header)
    } else {
        // The last header above the line, or the line's own (an unknown table's header is
        // not its table).
        let above = |n: usize| {
            if line.and_then(header).is_some() {
                n - 1
            } else {
                n
            }
        };
        line_no.and_then(|n| {
            lines[..above(n).min(lines.len())]
                .iter()
                .rev()
                .find_map(|l| header(l))
        })
    };
    let named = ["unknown field `", "missing field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
        .and_then(|rest| rest.split_once('`'))
        .map(|(k, _)| k.to_string());
    let on_line = line
        .and_then(|l| l.split_once('='))
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    let key = named.or(on_line).map(|k| match &table {
        Some(t) => format!("{t}.{k}"),
        None => k,
    });
    // The top level's missing field has no line of its own.
    let line_no = line_no.filter(|_| !(missing && table.is_none()));
    let place = match (line_no, key) {
        (Some(n), Some(k)) => format!(": line {n}, key `{k}`"),
        (Some(n), None) => format!(": line {n}"),
        (None, Some(k)) => format!(": key `{k}`"),
        (None, None) => String::new(),
    };
    format!("{}{place}: {message}", file.display())
}

/// The model identifiers of the FMUs a case needs.
pub fn case_fmus(case: &Case) -> Result<Vec<String>, VerifyError> {
    match (&case.options.fmu, &case.options.system) {
        (Some(id), _) => Ok(vec![id.clone()]),
        (None, Some(p)) => {
            let sys = SystemFile::load(&case.dir.join(p))?;
            Ok(sys.fmus.values().filter_map(|f| f.fmu.clone()).collect())
        }
        _ => Err(VerifyError::Options(format!(
            "{}: give exactly one of `fmu` and `system`",
            case.dir.join("options.toml").display()
        ))),
    }
}

/// Which FMUs (model identifier → folder) a verify target offers: one .fmu file or a folder.
pub fn available_fmus(target: &Path) -> Result<(PathBuf, Vec<String>), VerifyError> {
    if target.is_file() {
        let id = target.file_stem().unwrap().to_string_lossy().into_owned();
        return Ok((
            target.parent().unwrap_or(Path::new(".")).to_path_buf(),
            vec![id],
        ));
    }
    let mut ids = Vec::new();
    for e in std::fs::read_dir(target).map_err(|e| VerifyError::file(target, e))? {
        let p = e.map_err(|e| VerifyError::file(target, e))?.path();
        if p.extension().is_some_and(|x| x == "fmu") {
            ids.push(p.file_stem().unwrap().to_string_lossy().into_owned());
        }
    }
    ids.sort();
    Ok((target.to_path_buf(), ids))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(text: &str) -> String {
        let e = toml::from_str::<Options>(text).unwrap_err();
        toml_error(Path::new("bad/options.toml"), text, &e)
    }

    const HEAD: &str = "fmu = \"X\"\nstop_time = 1.0\nstep_size = 1.0\n";
    const FIELDS: &str = "expected one of `description`, `fmu`, `system`, `start_time`, \
        `stop_time`, `step_size`, `tolerance`, `reference_tolerance`, `reference_script`, \
        `tolerance_parameters`, `parameters`, `x`, `sweep`, `compare`";
    const COMPARE: &str = "[[compare]]\nvariable = \"y\"\nrtol = 1.0\natol = 1.0\n";

    #[test]
    fn a_toml_error_names_the_file_the_line_and_the_key() {
        assert_eq!(
            error(&format!("{HEAD}bogus = 3\n{COMPARE}")),
            format!("bad/options.toml: line 4, key `bogus`: unknown field `bogus`, {FIELDS}")
        );
        assert_eq!(
            error(&format!(
                "fmu = \"X\"\nstop_time = \"one\"\nstep_size = 1.0\n{COMPARE}"
            )),
            "bad/options.toml: line 2, key `stop_time`: invalid type: string \"one\", expected f64"
        );
        assert_eq!(
            error(&format!(
                "{HEAD}{COMPARE}[[compare]]\nvariable = \"z\"\nrtol = \"tight\"\natol = 1.0\n"
            )),
            "bad/options.toml: line 10, key `compare.rtol`: invalid type: string \"tight\", \
             expected f64"
        );
        assert_eq!(
            error(&format!(
                "{HEAD}[[compare]]\nvariable = \"y\"\nrtol = 1.0\n"
            )),
            "bad/options.toml: line 4, key `compare.atol`: missing field `atol`"
        );
        assert_eq!(
            error(&format!("fmu = \"X\"\nstep_size = 1.0\n{COMPARE}")),
            "bad/options.toml: key `stop_time`: missing field `stop_time`"
        );
        assert_eq!(
            error(&format!(
                "fmu = \"X\"\nstop_time = 1.0 2\nstep_size = 1.0\n{COMPARE}"
            )),
            "bad/options.toml: line 2, key `stop_time`: expected newline, `#`"
        );
        assert_eq!(
            error(&format!("{HEAD}[extra]\nx = 1\n{COMPARE}")),
            format!("bad/options.toml: line 4, key `extra`: unknown field `extra`, {FIELDS}")
        );
    }
}
