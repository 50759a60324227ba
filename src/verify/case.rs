//! The benchmark cases on disk, and how one is simulated.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::master::{prepare, Overrides};
use crate::system::{Connection, Experiment, FmuEntry, ParamValue, SystemFile};
use crate::table::Table;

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

/// Runs a case and returns its table: x and the compared variables.
pub fn simulate_case(
    case_dir: &Path,
    o: &Options,
    fmu_dir: &Path,
    tolerance: Option<f64>,
) -> Result<Table, VerifyError> {
    let (sys, sys_dir) = case_system(case_dir, o, fmu_dir, tolerance)?;
    let prepared = prepare(sys, &sys_dir)?;
    let wanted: Vec<String> = std::iter::once(
        o.sweep
            .as_ref()
            .map_or(o.x.clone(), |s| s.parameter.clone()),
    )
    .chain(o.compare.iter().map(|c| c.variable.clone()))
    .collect();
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
    match &o.sweep {
        None => {
            let t = run(&Default::default())?;
            let mut table = Table::default();
            for w in &wanted {
                let c = t
                    .col(&column(o, w))
                    .ok_or_else(|| VerifyError::NoVariable(w.clone()))?;
                table.names.push(w.clone());
                table.cols.push(c.to_vec());
            }
            Ok(table)
        }
        Some(sweep) => {
            let mut table = Table {
                names: wanted.clone(),
                cols: vec![Vec::new(); wanted.len()],
                origin: "simulation".into(),
            };
            let (inst, p) = if is_system(o) {
                let (i, p) = sweep.parameter.split_once('.').ok_or_else(|| {
                    VerifyError::Options(
                        "sweep.parameter: write instance.name in a system case".into(),
                    )
                })?;
                (i.to_string(), p.to_string())
            } else {
                ("fmu".to_string(), sweep.parameter.clone())
            };
            for v in &sweep.values {
                let mut ov = Overrides::new();
                ov.entry(inst.clone())
                    .or_default()
                    .insert(p.clone(), ParamValue::Real(*v));
                let t = run(&ov)?;
                table.cols[0].push(*v);
                for (k, w) in wanted.iter().enumerate().skip(1) {
                    let c = t
                        .col(&column(o, w))
                        .ok_or_else(|| VerifyError::NoVariable(w.clone()))?;
                    table.cols[k].push(*c.last().unwrap());
                }
            }
            Ok(table)
        }
    }
}

/// A benchmark case on disk.
pub struct Case {
    pub name: String,
    pub dir: PathBuf,
    pub options: Options,
}

/// Every case folder under `root` (sorted by name).
pub fn load_cases(root: &Path) -> Result<Vec<Case>, VerifyError> {
    let mut cases = Vec::new();
    let entries = std::fs::read_dir(root).map_err(|e| VerifyError::file(root, e))?;
    for e in entries {
        let dir = e.map_err(|e| VerifyError::file(root, e))?.path();
        let opt = dir.join("options.toml");
        if !opt.is_file() {
            continue;
        }
        let text = std::fs::read_to_string(&opt).map_err(|e| VerifyError::file(&opt, e))?;
        let options: Options = toml::from_str(&text).map_err(|e| VerifyError::file(&opt, e))?;
        if options.fmu.is_some() == options.system.is_some() {
            return Err(VerifyError::file(
                &opt,
                "give exactly one of 'fmu' and 'system'",
            ));
        }
        if let Some(system) = &options.system {
            // Inside the benchmark set, so that a copied set (a distribution's) still works.
            if !crate::locate::stays_inside(system, 1) {
                return Err(VerifyError::file(
                    &opt,
                    format!(
                        "system = \"{}\" is outside the benchmark folder: keep the system file inside the benchmark set, relative to the case folder, so that a copied set still works",
                        system.display()
                    ),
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
pub fn case_fmus(case: &Case) -> Result<Vec<String>, VerifyError> {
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
