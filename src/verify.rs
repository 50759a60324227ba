//! `aem verify`: checks FMU outputs against benchmark trajectories, for CI.
//!
//! A benchmark folder (default `tests/benchmarks/`) holds one sub-folder per case, laid out in
//! the spirit of the FMI Cross-Check rules:
//!
//! - `options.toml`: what to simulate and what to compare (see [`Options`]);
//! - `reference.csv`: the reference result, made by `aem verify --generate` in the project's
//!   high-accuracy mode (the case's `reference_tolerance`, 1e-12 by default), or, for a case
//!   with an exact solution, by the case's own script (`reference_script`), without the FMUs;
//! - `reference.md`: the tool version, date and command that made it.
//!
//! A case applies to an FMU when it names its model identifier (`fmu = "ChipSatEntry"`), or,
//! for a coupled case (`system = "..."`), when every FMU the system names is in the folder being
//! verified. Each compared variable passes when at every reference point
//! |y − y_ref| ≤ atol + rtol·|y_ref|, with the result interpolated linearly to the reference's
//! time (or altitude, or swept parameter value).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::master::prepare;
use crate::system::{Connection, Experiment, FmuEntry, ParamValue, SystemFile};

/// A case's `options.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    #[serde(default)]
    pub description: String,
    /// Model identifier of the FMU this case verifies (single-FMU case).
    pub fmu: Option<String>,
    /// A system file for a coupled case, relative to the case folder and inside the benchmark
    /// set (e.g. beside `options.toml`).
    pub system: Option<PathBuf>,
    #[serde(default)]
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    /// Tolerance passed to the FMUs when verifying.
    pub tolerance: Option<f64>,
    /// Tolerance used to generate the reference.
    #[serde(default = "default_ref_tol")]
    pub reference_tolerance: f64,
    /// A script (relative to the case folder) that computes `reference.csv` from the exact
    /// solution, without the FMUs (`python3 <script>`); `aem verify --generate` leaves such a
    /// case's reference alone.
    pub reference_script: Option<PathBuf>,
    /// FMU parameters that also receive the tolerance (for FMUs that take their relative
    /// tolerance from a parameter instead of fmi2SetupExperiment), e.g. ["rtol"] or
    /// ["thermal.rtol"].
    #[serde(default)]
    pub tolerance_parameters: Vec<String>,
    /// Parameters (and input start values): `name` for a single FMU, `instance.name` for a
    /// system.
    #[serde(default)]
    pub parameters: BTreeMap<String, ParamValue>,
    /// Abscissa of the comparison: "time" (default), or a variable such as "altitude" (the
    /// result is interpolated at the reference's values of it; it must be monotonic).
    #[serde(default = "default_x")]
    pub x: String,
    /// A sweep: one run per value; the final values of the compared variables are compared,
    /// against the swept parameter.
    pub sweep: Option<Sweep>,
    pub compare: Vec<Compare>,
}

fn default_ref_tol() -> f64 {
    1e-12
}
fn default_x() -> String {
    "time".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    pub parameter: String,
    pub values: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Compare {
    pub variable: String,
    pub rtol: f64,
    pub atol: f64,
}

/// The result of one compared variable of one case.
#[derive(Debug, Clone)]
pub struct Check {
    pub case: String,
    pub variable: String,
    /// Largest |y − y_ref|.
    pub max_error: f64,
    /// |y − y_ref| at the point of the largest error ratio (error / tolerance).
    pub worst_error: f64,
    /// atol + rtol·|y_ref| at that point.
    pub tolerance: f64,
    /// Where the worst point is (x value).
    pub at: f64,
    pub passed: bool,
    /// Set when the case could not be run or compared.
    pub failure: Option<String>,
}

fn is_system(o: &Options) -> bool {
    o.system.is_some()
}

/// Builds the system a case runs: a single-FMU system named "fmu", or the case's system file
/// with its FMUs taken from `fmu_dir`.
fn case_system(
    case_dir: &Path,
    o: &Options,
    fmu_dir: &Path,
    tolerance: Option<f64>,
) -> Result<(SystemFile, PathBuf), String> {
    let experiment = Experiment {
        start_time: o.start_time,
        stop_time: o.stop_time,
        step_size: o.step_size,
        output_interval: None,
        output_schedule: vec![],
        tolerance,
        input_interpolation: true,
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
            sys.experiment = experiment;
            for f in sys.fmus.values_mut() {
                if let Some(id) = f.fmu.take() {
                    f.path = Some(fmu_dir.join(format!("{id}.fmu")));
                }
            }
            for (name, v) in &parameters {
                let (inst, p) = name.split_once('.').ok_or_else(|| {
                    format!("parameter '{name}': write instance.name in a system case")
                })?;
                sys.fmus
                    .get_mut(inst)
                    .ok_or_else(|| format!("parameter '{name}': no instance '{inst}'"))?
                    .parameters
                    .insert(p.into(), v.clone());
            }
            Ok((sys, path.parent().unwrap().to_path_buf()))
        }
        _ => Err("give exactly one of 'fmu' and 'system'".into()),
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

/// A table of named columns.
#[derive(Debug, Clone, Default)]
pub struct Table {
    pub names: Vec<String>,
    pub cols: Vec<Vec<f64>>,
}

impl Table {
    pub fn parse(text: &str, origin: &str) -> Result<Table, String> {
        let mut lines = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let names: Vec<String> = lines
            .next()
            .ok_or(format!("{origin}: empty"))?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let mut cols = vec![Vec::new(); names.len()];
        for (k, line) in lines.enumerate() {
            for (i, f) in line.split(',').enumerate().take(names.len()) {
                let v: f64 = f
                    .trim()
                    .parse()
                    .map_err(|_| format!("{origin}: data row {}: '{f}' is not a number", k + 1))?;
                cols[i].push(v);
            }
        }
        Ok(Table { names, cols })
    }

    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.cols[i].as_slice())
    }

    pub fn to_csv(&self) -> String {
        let mut s = self.names.join(",") + "\n";
        for r in 0..self.cols.first().map_or(0, |c| c.len()) {
            let row: Vec<String> = self.cols.iter().map(|c| format!("{}", c[r])).collect();
            s += &row.join(",");
            s.push('\n');
        }
        s
    }
}

/// Runs a case and returns its table: x and the compared variables.
pub fn simulate_case(
    case_dir: &Path,
    o: &Options,
    fmu_dir: &Path,
    tolerance: Option<f64>,
) -> Result<Table, String> {
    let (sys, sys_dir) = case_system(case_dir, o, fmu_dir, tolerance)?;
    let prepared = prepare(sys, &sys_dir).map_err(|e| e.to_string())?;
    let wanted: Vec<String> = std::iter::once(
        o.sweep
            .as_ref()
            .map_or(o.x.clone(), |s| s.parameter.clone()),
    )
    .chain(o.compare.iter().map(|c| c.variable.clone()))
    .collect();
    let run = |overrides: &crate::master::Overrides| -> Result<Table, String> {
        let mut buf = Vec::new();
        let out = prepared.run_with(overrides, Some(&mut buf as &mut dyn Write), |_| {});
        if let Some(e) = out.error {
            return Err(e.to_string());
        }
        Table::parse(std::str::from_utf8(&buf).unwrap(), "simulation")
    };
    match &o.sweep {
        None => {
            let t = run(&Default::default())?;
            let mut table = Table::default();
            for w in &wanted {
                let c = t
                    .col(&column(o, w))
                    .ok_or_else(|| format!("the simulation has no variable '{w}'"))?;
                table.names.push(w.clone());
                table.cols.push(c.to_vec());
            }
            Ok(table)
        }
        Some(sweep) => {
            let mut table = Table {
                names: wanted.clone(),
                cols: vec![Vec::new(); wanted.len()],
            };
            let (inst, p) = if is_system(o) {
                let (i, p) = sweep
                    .parameter
                    .split_once('.')
                    .ok_or("sweep.parameter: write instance.name in a system case")?;
                (i.to_string(), p.to_string())
            } else {
                ("fmu".to_string(), sweep.parameter.clone())
            };
            for v in &sweep.values {
                let mut ov = crate::master::Overrides::new();
                ov.entry(inst.clone())
                    .or_default()
                    .insert(p.clone(), ParamValue::Real(*v));
                let t = run(&ov)?;
                table.cols[0].push(*v);
                for (k, w) in wanted.iter().enumerate().skip(1) {
                    let c = t
                        .col(&column(o, w))
                        .ok_or_else(|| format!("the simulation has no variable '{w}'"))?;
                    table.cols[k].push(*c.last().unwrap());
                }
            }
            Ok(table)
        }
    }
}

/// Linear interpolation of (xs, ys) at x; xs monotonic (either direction). None outside.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    let increasing = xs[xs.len() - 1] >= xs[0];
    let key = |v: f64| if increasing { v } else { -v };
    let (kx, first, last) = (key(x), key(xs[0]), key(xs[xs.len() - 1]));
    let span = (last - first).abs().max(1.0);
    if kx < first - 1e-12 * span || kx > last + 1e-12 * span {
        return None;
    }
    let i = xs.partition_point(|&v| key(v) <= kx);
    if i == 0 {
        return Some(ys[0]);
    }
    if i >= xs.len() {
        return Some(ys[xs.len() - 1]);
    }
    let (x0, x1) = (xs[i - 1], xs[i]);
    if x1 == x0 {
        return Some(ys[i]);
    }
    Some(ys[i - 1] + (ys[i] - ys[i - 1]) * (x - x0) / (x1 - x0))
}

/// Compares a result with the reference, one [`Check`] per compared variable.
pub fn compare(case: &str, o: &Options, result: &Table, reference: &Table) -> Vec<Check> {
    let xname = o
        .sweep
        .as_ref()
        .map_or(o.x.clone(), |s| s.parameter.clone());
    o.compare
        .iter()
        .map(|c| {
            let mut check = Check {
                case: case.into(),
                variable: c.variable.clone(),
                max_error: 0.0,
                worst_error: 0.0,
                tolerance: c.atol,
                at: f64::NAN,
                passed: true,
                failure: None,
            };
            let (Some(xr), Some(yr), Some(xs), Some(ys)) = (
                reference.col(&xname),
                reference.col(&c.variable),
                result.col(&xname),
                result.col(&c.variable),
            ) else {
                check.passed = false;
                check.failure = Some(format!(
                    "'{}' or '{xname}' missing from the result or the reference",
                    c.variable
                ));
                return check;
            };
            let mut worst = 0.0f64;
            for (&x, &y_ref) in xr.iter().zip(yr) {
                let tol = c.atol + c.rtol * y_ref.abs();
                let Some(y) = interpolate(xs, ys, x) else {
                    check.passed = false;
                    check.failure = Some(format!("the result does not reach {xname} = {x}"));
                    return check;
                };
                let err = (y - y_ref).abs();
                let ratio = if tol > 0.0 {
                    err / tol
                } else if err > 0.0 {
                    f64::INFINITY
                } else {
                    0.0
                };
                if !(err <= tol) {
                    check.passed = false;
                }
                check.max_error =
                    check
                        .max_error
                        .max(if err.is_nan() { f64::INFINITY } else { err });
                if ratio > worst || check.at.is_nan() || err.is_nan() {
                    worst = if err.is_nan() { f64::INFINITY } else { ratio };
                    check.worst_error = if err.is_nan() { f64::INFINITY } else { err };
                    check.tolerance = tol;
                    check.at = x;
                }
            }
            check
        })
        .collect()
}

/// A benchmark case on disk.
pub struct Case {
    pub name: String,
    pub dir: PathBuf,
    pub options: Options,
}

/// Every case folder under `root` (sorted by name).
pub fn load_cases(root: &Path) -> Result<Vec<Case>, String> {
    let mut cases = Vec::new();
    let entries = std::fs::read_dir(root).map_err(|e| format!("{}: {e}", root.display()))?;
    for e in entries {
        let dir = e.map_err(|e| e.to_string())?.path();
        let opt = dir.join("options.toml");
        if !opt.is_file() {
            continue;
        }
        let text = std::fs::read_to_string(&opt).map_err(|e| format!("{}: {e}", opt.display()))?;
        let options: Options =
            toml::from_str(&text).map_err(|e| format!("{}: {e}", opt.display()))?;
        if options.fmu.is_some() == options.system.is_some() {
            return Err(format!(
                "{}: give exactly one of 'fmu' and 'system'",
                opt.display()
            ));
        }
        if let Some(system) = &options.system {
            // Inside the benchmark set, so that a copied set (a distribution's) still works.
            if !crate::locate::stays_inside(system, 1) {
                return Err(format!(
                    "{}: system = \"{}\" is outside the benchmark folder: keep the system file inside the benchmark set, relative to the case folder, so that a copied set still works",
                    opt.display(),
                    system.display()
                ));
            }
        }
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        cases.push(Case { name, dir, options });
    }
    cases.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(cases)
}

/// The model identifiers of the FMUs a case needs.
pub fn case_fmus(case: &Case) -> Result<Vec<String>, String> {
    match (&case.options.fmu, &case.options.system) {
        (Some(id), _) => Ok(vec![id.clone()]),
        (None, Some(p)) => {
            let sys = SystemFile::load(&case.dir.join(p))?;
            Ok(sys.fmus.values().filter_map(|f| f.fmu.clone()).collect())
        }
        _ => unreachable!("checked in load_cases"),
    }
}

/// Which FMUs (model identifier → folder) a verify target offers: one .fmu file or a folder.
pub fn available_fmus(target: &Path) -> Result<(PathBuf, Vec<String>), String> {
    if target.is_file() {
        let id = target.file_stem().unwrap().to_string_lossy().into_owned();
        return Ok((
            target.parent().unwrap_or(Path::new(".")).to_path_buf(),
            vec![id],
        ));
    }
    let mut ids = Vec::new();
    for e in std::fs::read_dir(target).map_err(|e| format!("{}: {e}", target.display()))? {
        let p = e.map_err(|e| e.to_string())?.path();
        if p.extension().is_some_and(|x| x == "fmu") {
            ids.push(p.file_stem().unwrap().to_string_lossy().into_owned());
        }
    }
    ids.sort();
    Ok((target.to_path_buf(), ids))
}

/// Generates a case's reference (high-accuracy mode) and its provenance note.
pub fn generate(case: &Case, fmu_dir: &Path, command: &str) -> Result<(), String> {
    let table = simulate_case(
        &case.dir,
        &case.options,
        fmu_dir,
        Some(case.options.reference_tolerance),
    )?;
    std::fs::write(case.dir.join("reference.csv"), table.to_csv()).map_err(|e| e.to_string())?;
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(&case.dir)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let note = format!(
        "# Reference of case `{}`\n\n{}\n\n- tool: aem {} at commit {commit} (`aem verify --generate`), FMUs from `{}`\n- tolerance: {:e} (the FMUs' relative tolerance: the high-accuracy mode)\n- command: `{}`\n- generated: {} UTC\n",
        case.name,
        case.options.description,
        env!("CARGO_PKG_VERSION"),
        fmu_dir.file_name().map_or(String::new(), |n| format!("<target>/{}", n.to_string_lossy())),
        case.options.reference_tolerance,
        command,
        utc_now()
    );
    std::fs::write(case.dir.join("reference.md"), note).map_err(|e| e.to_string())
}

/// The current UTC date and time, "YYYY-MM-DD HH:MM:SS" (civil-from-days, H. Hinnant).
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + (m <= 2) as i64;
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Verifies every applicable case; the checks in case order.
pub fn verify(cases: &[Case], fmu_dir: &Path, available: &[String]) -> Result<Vec<Check>, String> {
    let mut checks = Vec::new();
    for case in cases {
        let needed = case_fmus(case)?;
        if !needed.iter().all(|id| available.contains(id)) {
            continue;
        }
        let fail_all = |msg: String| {
            case.options
                .compare
                .iter()
                .map(|c| Check {
                    case: case.name.clone(),
                    variable: c.variable.clone(),
                    max_error: f64::INFINITY,
                    worst_error: f64::INFINITY,
                    tolerance: c.atol,
                    at: f64::NAN,
                    passed: false,
                    failure: Some(msg.clone()),
                })
                .collect::<Vec<_>>()
        };
        let ref_path = case.dir.join("reference.csv");
        let reference = match std::fs::read_to_string(&ref_path) {
            Ok(t) => match Table::parse(&t, &ref_path.display().to_string()) {
                Ok(t) => t,
                Err(e) => {
                    checks.extend(fail_all(e));
                    continue;
                }
            },
            Err(e) => {
                checks.extend(fail_all(format!("{}: {e}", ref_path.display())));
                continue;
            }
        };
        match simulate_case(&case.dir, &case.options, fmu_dir, case.options.tolerance) {
            Ok(result) => checks.extend(compare(&case.name, &case.options, &result, &reference)),
            Err(e) => checks.extend(fail_all(format!("simulation failed: {e}"))),
        }
    }
    Ok(checks)
}

/// The report table.
pub fn report(checks: &[Check]) -> String {
    let mut s = format!(
        "{:<22} {:<34} {:>12} {:>12} {:>12} {:>6}\n",
        "case", "variable", "max error", "worst error", "tolerance", "result"
    );
    for c in checks {
        // The worst point is the one with the largest error / tolerance; its error and its
        // tolerance side by side (the largest error may be elsewhere, where the tolerance is
        // larger).
        s += &format!(
            "{:<22} {:<34} {:>12.4e} {:>12.4e} {:>12.4e} {:>6}\n",
            c.case,
            c.variable,
            c.max_error,
            c.worst_error,
            c.tolerance,
            if c.passed { "pass" } else { "FAIL" }
        );
        if let Some(f) = &c.failure {
            s += &format!("    {f}\n");
        }
    }
    let failed = checks.iter().filter(|c| !c.passed).count();
    s += &format!("{} passed, {} failed\n", checks.len() - failed, failed);
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// JUnit XML: one testcase per case and variable.
pub fn junit(checks: &[Check]) -> String {
    let failed = checks.iter().filter(|c| !c.passed).count();
    let mut s = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"aem verify\" tests=\"{}\" failures=\"{failed}\">\n  <testsuite name=\"aem verify\" tests=\"{}\" failures=\"{failed}\">\n",
        checks.len(),
        checks.len()
    );
    for c in checks {
        s += &format!(
            "    <testcase classname=\"{}\" name=\"{}\"",
            xml_escape(&c.case),
            xml_escape(&c.variable)
        );
        if c.passed {
            s += "/>\n";
        } else {
            let msg = c.failure.clone().unwrap_or_else(|| {
                format!(
                    "error {:e} exceeds the tolerance {:e} at {} (largest error {:e})",
                    c.worst_error, c.tolerance, c.at, c.max_error
                )
            });
            s += &format!(
                ">\n      <failure message=\"{}\"/>\n    </testcase>\n",
                xml_escape(&msg)
            );
        }
    }
    s += "  </testsuite>\n</testsuites>\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_in_either_direction() {
        assert_eq!(
            interpolate(&[0.0, 1.0, 2.0], &[0.0, 10.0, 20.0], 1.5),
            Some(15.0)
        );
        assert_eq!(
            interpolate(&[2.0, 1.0, 0.0], &[20.0, 10.0, 0.0], 0.5),
            Some(5.0)
        );
        assert_eq!(interpolate(&[0.0, 1.0], &[0.0, 1.0], 2.0), None);
    }

    #[test]
    fn comparison_uses_atol_plus_rtol() {
        let o: Options = toml::from_str(
            "fmu = \"X\"\nstop_time = 1.0\nstep_size = 0.5\n[[compare]]\nvariable = \"y\"\nrtol = 0.01\natol = 0.1\n",
        )
        .unwrap();
        let reference = Table {
            names: vec!["time".into(), "y".into()],
            cols: vec![vec![0.0, 1.0], vec![10.0, 20.0]],
        };
        let ok = Table {
            names: vec!["time".into(), "y".into()],
            cols: vec![vec![0.0, 0.5, 1.0], vec![10.2, 15.0, 20.29]],
        };
        let c = &compare("c", &o, &ok, &reference)[0];
        assert!(c.passed, "{c:?}");
        assert!((c.max_error - 0.29).abs() < 1e-12);
        let bad = Table {
            names: vec!["time".into(), "y".into()],
            cols: vec![vec![0.0, 1.0], vec![10.0, 20.31]],
        };
        let c = &compare("c", &o, &bad, &reference)[0];
        assert!(!c.passed);
        assert!((c.tolerance - 0.3).abs() < 1e-12 && c.at == 1.0);
        assert!((c.worst_error - 0.31).abs() < 1e-12, "{c:?}");
        let j = junit(&[c.clone()]);
        assert!(
            j.contains("<testcase classname=\"c\" name=\"y\">") && j.contains("failures=\"1\"")
        );
    }
}
