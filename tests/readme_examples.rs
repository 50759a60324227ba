//! The README's examples, run as written, so that they cannot go stale.
//!
//! Every line of a fenced code block that holds `cargo run --release -- ARGS` is run as
//! `aem ARGS` from the repository root, with the files it writes (`--out`, `--json`,
//! `--junit`) sent to a scratch folder instead. Each must exit 0. Where the README states the
//! numbers an example gives (the mission's headline table, Table 8, the Venus scenario's
//! results against the paper, the FMPy snippet's printed values), they are compared with what
//! the run wrote, to the digits the README gives. Every subcommand of `aem` has an example.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn readme() -> String {
    std::fs::read_to_string(repo().join("README.md")).unwrap()
}

/// The cargo target folder of this test's `aem` (`target/release/aem` → `target`).
fn target_dir() -> PathBuf {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_aem"));
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-readme-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One example: its README line and the arguments after `aem`.
#[derive(Debug, Clone)]
struct Example {
    line: usize,
    args: Vec<String>,
}

/// Splits a shell command line into words: whitespace-separated, with '…' and "…" quoting.
fn shell_words(s: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut cur = String::new();
    let mut in_word = false;
    let mut quote: Option<char> = None;
    for c in s.chars() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => cur.push(c),
            None if c == '\'' || c == '"' => {
                quote = Some(c);
                in_word = true;
            }
            None if c.is_whitespace() => {
                if in_word {
                    words.push(std::mem::take(&mut cur));
                    in_word = false;
                }
            }
            None => {
                cur.push(c);
                in_word = true;
            }
        }
    }
    if in_word {
        words.push(cur);
    }
    words
}

/// The `cargo run --release -- …` lines of the README's fenced code blocks.
fn examples(text: &str) -> Vec<Example> {
    const RUN: &str = "cargo run --release -- ";
    let mut out = Vec::new();
    let mut fenced = false;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            continue;
        }
        let Some(at) = line.find(RUN) else { continue };
        let rest = &line[at + RUN.len()..];
        // A shell comment starts at " #".
        let rest = rest.split(" #").next().unwrap();
        out.push(Example {
            line: i + 1,
            args: shell_words(rest),
        });
    }
    out
}

/// `args` with every output path sent into `dir`, and `target/` read as the real target folder.
fn redirected(args: &[String], dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if ["--out", "--json", "--junit"].contains(&a.as_str()) {
            let v = it.next().expect("an output flag without its value");
            out.push(a.clone());
            out.push(dir.join(v).display().to_string());
        } else if let Some(t) = a.strip_prefix("target/") {
            out.push(target_dir().join(t).display().to_string());
        } else {
            out.push(a.clone());
        }
    }
    out
}

/// Runs one example in `dir`; returns its stdout.
fn run(ex: &Example, dir: &Path) -> String {
    let mut args = redirected(&ex.args, dir);
    // A command that writes into its default `--out` folder writes into `dir` instead.
    let writes = ["simulate", "mission", "sweep", "montecarlo", "cosim"];
    if writes.contains(&ex.args[0].as_str()) && !ex.args.iter().any(|a| a == "--out") {
        args.push("--out".into());
        args.push(dir.join("default-out").display().to_string());
    }
    let o = Command::new(env!("CARGO_BIN_EXE_aem"))
        .args(&args)
        .current_dir(repo())
        .env("AEM_FMU_DIR", target_dir().join("fmu"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "README.md:{}: `aem {}` failed ({}):\n{}\n{}",
        ex.line,
        ex.args.join(" "),
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The number a README cell begins with: "248,224 s = 68.95 h" → (248224, 1), "7.3 × 10⁵ J/m²"
/// → (7.3e5, 0.1e5): the value and the unit of its last printed digit.
fn leading_number(cell: &str) -> Option<(f64, f64)> {
    let s = cell.trim().trim_start_matches(['~', '`']);
    let num: String = s
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == ',' || *c == '-')
        .collect();
    if num.is_empty() {
        return None;
    }
    let plain = num.replace(',', "");
    let v: f64 = plain.parse().ok()?;
    let decimals = plain.split_once('.').map_or(0, |(_, d)| d.len());
    let mut ulp = 10f64.powi(-(decimals as i32));
    let mut scale = 1.0;
    let rest = s[num.len()..].trim_start();
    if let Some(exp) = rest.strip_prefix("× 10") {
        let sup: String = exp
            .chars()
            .take_while(|c| "⁰¹²³⁴⁵⁶⁷⁸⁹⁻".contains(*c))
            .map(|c| match c {
                '⁻' => '-',
                c => char::from_digit(
                    "⁰¹²³⁴⁵⁶⁷⁸⁹".chars().position(|d| d == c).unwrap() as u32,
                    10,
                )
                .unwrap(),
            })
            .collect();
        scale = 10f64.powi(sup.parse().ok()?);
    }
    ulp *= scale;
    Some((v * scale, ulp))
}

/// `actual` rounds to the README's `(value, ulp)`: within half a unit of the last digit (and a
/// hair for the rounding of the printout itself).
fn assert_as_printed(what: &str, actual: f64, (value, ulp): (f64, f64)) {
    assert!(
        (actual - value).abs() <= 0.5 * ulp * (1.0 + 1e-9) + 1e-12 * value.abs(),
        "README: {what} is {value} (to {ulp}), the run gives {actual}"
    );
}

/// The rows of the README table whose header row starts with `header`: first cell → cells.
fn table_rows(text: &str, header: &str) -> Vec<Vec<String>> {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.starts_with(header))
        .unwrap_or_else(|| panic!("README: no table headed {header:?}"));
    lines[start + 2..]
        .iter()
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The mission's headline table against the summary.json of the README's mission command.
fn check_mission_headline(text: &str, summary: &serde_json::Value) {
    let rows = table_rows(text, "| metric (`summary.json`)");
    assert!(rows.len() >= 8, "{rows:?}");
    for row in rows {
        let key = row[0].split('`').nth(1).unwrap();
        let printed = leading_number(&row[1]).unwrap_or_else(|| panic!("{row:?}"));
        let actual = summary[key]
            .as_f64()
            .unwrap_or_else(|| panic!("summary.json: {key} = {}", summary[key]));
        assert_as_printed(key, actual, printed);
    }
}

/// README Table 8 ("AEM [h]") against the sweep's useful times.
fn check_table8(text: &str, sweep_csv: &Path) {
    let rows = table_rows(text, "| thickness | 2.5 mm");
    let aem = rows.iter().find(|r| r[0] == "AEM [h]").unwrap();
    let mut rdr = csv::Reader::from_path(sweep_csv).unwrap();
    let headers = rdr.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (ti, ui) = (col("thickness"), col("useful_time_s"));
    let mut by_thickness = BTreeMap::new();
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let t: f64 = rec[ti].parse().unwrap();
        let u: f64 = rec[ui].parse().unwrap();
        by_thickness.insert((t * 1e7).round() as i64, u / 3600.0);
    }
    let thick_mm = [2.5, 1.0, 0.5, 0.25, 0.1, 0.05, 0.025];
    for (cell, mm) in aem[1..].iter().zip(thick_mm) {
        let h = by_thickness[&((mm * 1e4_f64).round() as i64)];
        assert_as_printed(
            &format!("Table 8 at {mm} mm"),
            h,
            leading_number(cell).unwrap(),
        );
    }
}

/// A row `label` of the README's table of useful times by model setting ("Beyond the paper")
/// against the useful times of a Table 8 sweep.
fn check_setting_row(text: &str, label: &str, sweep_csv: &Path) {
    let rows = table_rows(text, "| useful time by setting | 2.5 mm");
    let row = rows
        .iter()
        .find(|r| r[0] == label)
        .unwrap_or_else(|| panic!("README: no row {label:?} in {rows:?}"));
    let mut rdr = csv::Reader::from_path(sweep_csv).unwrap();
    let headers = rdr.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (ti, ui) = (col("thickness"), col("useful_time_s"));
    let mut by_thickness = BTreeMap::new();
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let t: f64 = rec[ti].parse().unwrap();
        let u: f64 = rec[ui].parse().unwrap();
        by_thickness.insert((t * 1e7).round() as i64, u / 3600.0);
    }
    let thick_mm = [2.5, 1.0, 0.5, 0.25, 0.1, 0.05, 0.025];
    assert_eq!(row.len(), 8, "{row:?}");
    for (cell, mm) in row[1..].iter().zip(thick_mm) {
        let h = by_thickness[&((mm * 1e4_f64).round() as i64)];
        assert_as_printed(
            &format!("{label} at {mm} mm"),
            h,
            leading_number(cell).unwrap(),
        );
    }
}

/// The shield table ("Does the chip survive the entry heating?") against the shield sweep.
fn check_shield(text: &str, sweep_csv: &Path) {
    let rows = table_rows(
        text,
        "| chip thickness | bare | aerogel 1 mm | aerogel 5 mm |",
    );
    assert_eq!(rows.len(), 7, "{rows:?}");
    let mut rdr = csv::Reader::from_path(sweep_csv).unwrap();
    let headers = rdr.headers().unwrap().clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{}: no column {name}", sweep_csv.display()))
    };
    let (ci, si) = (
        col("entry.thickness+thermal.chip_thickness"),
        col("entry.shield_thickness+thermal.aerogel_thickness"),
    );
    let (ti, ui) = (col("peak_entry_chip_temperature_K"), col("useful_time_s"));
    // (chip thickness in nm, shield thickness in um) -> (peak K, useful time h)
    let mut runs = BTreeMap::new();
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let f = |i: usize| rec[i].parse::<f64>().unwrap();
        let key = ((f(ci) * 1e9).round() as i64, (f(si) * 1e6).round() as i64);
        runs.insert(key, (f(ti), f(ui) / 3600.0));
    }
    for row in rows {
        let chip_um: f64 = row[0].trim_end_matches(" µm").parse().unwrap();
        let chip = (chip_um * 1e3).round() as i64;
        let times: Vec<&str> = row[4].trim_end_matches(" h").split(" / ").collect();
        for (k, shield_um) in [0, 1000, 5000].into_iter().enumerate() {
            let (peak, useful) = runs[&(chip, shield_um)];
            let what = format!("shield table, {chip_um} µm chip, {shield_um} µm aerogel");
            assert_as_printed(&what, peak, leading_number(&row[1 + k]).unwrap());
            assert_as_printed(&what, useful, leading_number(times[k]).unwrap());
        }
    }
}

/// The Venus scenario's "Results against the paper" table against its metrics.json.
fn check_venus_results(text: &str, metrics: &serde_json::Value) {
    let rows = table_rows(text, "| quantity | AEM (this code) | paper |");
    let m = &metrics["metrics"];
    let get = |k: &str| m[k].as_f64().unwrap_or_else(|| panic!("metrics.json: {k}"));
    for row in rows {
        let printed = leading_number(&row[1]);
        let actual = match row[0].as_str() {
            "time to the surface" => get("time_to_ground_s") / 3600.0,
            "useful time at 47–51 km" => get("useful_time_s") / 3600.0,
            "peak acceleration load" => get("peak_acceleration_load"),
            "Mach 1 altitude" => get("mach1_altitude_m") / 1e3,
            "Kn = 10 / Kn = 0.1 altitudes" => get("kn10_altitude_m") / 1e3,
            _ => continue,
        };
        assert_as_printed(&row[0], actual, printed.unwrap());
    }
}

/// The sensitivity table's row of `file` (its system-file cell) against the run's summary.json:
/// the useful time, the peak entry-pulse chip temperature and, where the row states it, the
/// drift across the band (downrange leaving at 47 km minus entering at 51 km).
fn check_sensitivity_row(text: &str, file: &str, summary: &serde_json::Value) {
    let rows = table_rows(text, "| effect | system file |");
    let row = rows
        .iter()
        .find(|r| r[1] == format!("`{file}`"))
        .unwrap_or_else(|| panic!("README: no sensitivity row for {file}"));
    let number = |cell: &str| leading_number(cell).unwrap_or_else(|| panic!("{row:?}"));
    let f = |key: &str| {
        summary[key]
            .as_f64()
            .unwrap_or_else(|| panic!("summary.json: {key}"))
    };
    assert_as_printed("useful time", f("useful_time_s"), number(&row[2]));
    assert_as_printed(
        "peak entry-pulse chip temperature",
        f("peak_entry_chip_temperature_K"),
        number(&row[4]),
    );
    if let Some((_, drift)) = row[3].split_once("drift across the band ") {
        let drift_m = f("downrange_at_47km_m") - f("downrange_at_51km_m");
        let (v, ulp) = number(drift);
        assert_as_printed("drift across the band [km]", drift_m / 1e3, (v, ulp));
    }
}

#[test]
fn every_readme_example_runs_and_gives_the_numbers_the_readme_states() {
    let text = readme();
    let all = examples(&text);
    // Every subcommand has an example.
    for cmd in [
        "simulate",
        "mission",
        "sweep",
        "montecarlo",
        "verify",
        "cosim",
    ] {
        assert!(
            all.iter()
                .any(|e| e.args.first().map(String::as_str) == Some(cmd)),
            "README.md has no `cargo run --release -- {cmd}` example in a code block"
        );
    }
    let dir = scratch("all");
    for (k, ex) in all.iter().enumerate() {
        // Each example in its own folder, so that two with the same --out do not meet.
        let d = dir.join(format!("{k:02}"));
        std::fs::create_dir_all(&d).unwrap();
        run(ex, &d);
        let out_of = |flag: &str| {
            let i = ex.args.iter().position(|a| a == flag)?;
            Some(d.join(&ex.args[i + 1]))
        };
        match ex.args[0].as_str() {
            "mission" if ex.args.len() <= 3 => {
                let out = out_of("--out").unwrap_or_else(|| repo().join("results"));
                check_mission_headline(&text, &json(&out.join("summary.json")));
            }
            "sweep" if ex.args.iter().any(|a| a.contains("aerogel_thickness")) => {
                check_shield(&text, &out_of("--out").unwrap().join("sweep.csv"));
            }
            "sweep"
                if ex
                    .args
                    .iter()
                    .any(|a| a == "examples/entry_venus_disc.toml") =>
            {
                let csv = out_of("--out").unwrap().join("sweep.csv");
                check_setting_row(&text, "`disc` [h]", &csv);
            }
            "sweep"
                if ex
                    .args
                    .iter()
                    .any(|a| a == "examples/entry_venus_tumbling.toml") =>
            {
                let csv = out_of("--out").unwrap().join("sweep.csv");
                check_setting_row(&text, "`tumbling` (constant) [h]", &csv);
            }
            "sweep" if ex.args.iter().all(|a| a != "--param") => {
                let out = out_of("--out").unwrap();
                check_table8(&text, &out.join("sweep.csv"));
                check_setting_row(&text, "`constant` (default) [h]", &out.join("sweep.csv"));
            }
            "mission"
                if ex
                    .args
                    .iter()
                    .any(|a| a.starts_with("examples/sensitivity/")) =>
            {
                let file = &ex.args[ex.args.iter().position(|a| a == "--system").unwrap() + 1];
                let out = out_of("--out").unwrap();
                check_sensitivity_row(&text, file, &json(&out.join("summary.json")));
            }
            "simulate" if ex.args[1] == "examples/chipsat_venus.toml" => {
                check_venus_results(&text, &json(&out_of("--json").unwrap()));
            }
            _ => {}
        }
    }
}

/// The FMPy snippet (the README's python block), run with the test venv: every value it prints
/// matches the number in its line's comment, to the comment's digits.
#[test]
fn the_readme_fmpy_snippet_prints_the_values_in_its_comments() {
    // python_with skips (or fails under AEM_REQUIRE_FMPY=1) when the venv lacks them.
    let Some(python) = aem_fmu_testkit::python_with(&["fmpy", "numpy"]) else {
        return;
    };
    let text = readme();
    let block: String = text
        .split("```python\n")
        .nth(1)
        .expect("README.md has a python block")
        .split("```")
        .next()
        .unwrap()
        .replace(
            "target/fmu/",
            &format!("{}/", target_dir().join("fmu").display()),
        );
    let o = Command::new(python)
        .arg("-c")
        .arg(&block)
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    // FMPy itself prints warnings ("Warning: missing input for ..."): the snippet's own
    // lines are those made of numbers only.
    let printed: Vec<&str> = stdout
        .lines()
        .filter(|l| l.split_whitespace().all(|w| w.parse::<f64>().is_ok()))
        .collect();
    let expected: Vec<&str> = block
        .lines()
        .filter(|l| l.trim_start().starts_with("print("))
        .map(|l| {
            l.split('#')
                .nth(1)
                .expect("a print line with its value as a comment")
        })
        .collect();
    assert_eq!(printed.len(), expected.len(), "{stdout}");
    for (line, comment) in printed.iter().zip(&expected) {
        let got: Vec<f64> = line
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        let want: Vec<(f64, f64)> = comment
            .split(',')
            .map(|c| {
                let c = c.trim();
                // "9.7e4 W/m2": a mantissa with an exponent.
                let word = c.split_whitespace().next().unwrap();
                match word.split_once('e') {
                    Some((m, e)) => {
                        let (v, ulp) = leading_number(m).unwrap();
                        let s = 10f64.powi(e.parse().unwrap());
                        (v * s, ulp * s)
                    }
                    None => leading_number(word).unwrap(),
                }
            })
            .collect();
        assert_eq!(got.len(), want.len(), "{line} against #{comment}");
        for (g, w) in got.iter().zip(want) {
            assert_as_printed(&format!("FMPy snippet `{comment}`"), *g, w);
        }
    }
}

#[test]
fn the_example_parser_reads_quotes_comments_and_numbers() {
    let ex = examples(
        "text `cargo run --release -- mission` outside\n```sh\ncargo run --release -- sweep \
         --param \"a+b=1,2\" --out x   # comment\n```\n",
    );
    assert_eq!(ex.len(), 1);
    assert_eq!(ex[0].line, 3);
    assert_eq!(ex[0].args, ["sweep", "--param", "a+b=1,2", "--out", "x"]);
    assert_eq!(leading_number("248,224 s = 68.95 h"), Some((248224.0, 1.0)));
    let (v, ulp) = leading_number("7.3 × 10⁵ J/m²").unwrap();
    assert!((v - 7.3e5).abs() < 1e-6 && (ulp - 1e4).abs() < 1e-6);
    assert_eq!(leading_number("n/a"), None);
}
