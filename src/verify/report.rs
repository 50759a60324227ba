//! The report of `aem verify`: a text table and JUnit XML.
//!
//! The table has a row per case and variable: its unit, the largest error, the error at the
//! worst point (largest error / tolerance) beside that point's tolerance and abscissa, and
//! pass/FAIL; a failing row is followed by its message. A case that could not be loaded or
//! run has one row, ending in ERROR, and its message.
//!
//! The JUnit XML has a testsuite per case (its wall time, its table as `<system-out>`) with a
//! testcase per variable (a `<failure>` with the message when it fails), or, for a case that
//! could not be loaded or run, one testcase named after what failed (`options.toml`,
//! `reference.csv`, `simulation`) with an `<error>`.

use quick_xml::events::{BytesDecl, BytesText, Event};
use quick_xml::Writer;

use super::compare::{abscissa, number};
use super::{CaseReport, Check, Outcome};

const HEADER: [&str; 8] = [
    "case",
    "variable",
    "unit",
    "max error",
    "worst error",
    "tolerance",
    "at",
    "result",
];
/// The columns aligned right (the numbers).
const RIGHT: [bool; 8] = [false, false, false, true, true, true, false, false];

/// One table row: cells, and the message printed below it.
type Row = ([String; 8], Option<String>);

fn check_row(c: &Check) -> Row {
    let unit = if c.unit.name.is_empty() {
        "-".to_string()
    } else {
        c.unit.name.clone()
    };
    let placeholder = |s: &str| [s, s, s, "-"].map(str::to_string);
    let [max, worst, tol, at] = match (&c.worst, c.missing) {
        (_, true) => placeholder("missing"),
        (Some(w), false) => [
            number(c.max_error, 3),
            number(w.error, 3),
            number(w.tolerance, 3),
            abscissa(&c.x, &c.x_unit, w.at),
        ],
        (None, false) => placeholder("-"),
    };
    let result = if c.passed { "pass" } else { "FAIL" };
    (
        [
            c.case.clone(),
            c.variable.clone(),
            unit,
            max,
            worst,
            tol,
            at,
            result.into(),
        ],
        c.message(),
    )
}

fn case_rows(r: &CaseReport) -> Vec<Row> {
    match &r.outcome {
        Outcome::Checked(checks) => checks.iter().map(check_row).collect(),
        Outcome::Error { stage, message } => {
            let dash = || "-".to_string();
            vec![(
                [
                    r.name.clone(),
                    stage.to_string(),
                    dash(),
                    dash(),
                    dash(),
                    dash(),
                    dash(),
                    "ERROR".into(),
                ],
                Some(message.clone()),
            )]
        }
    }
}

/// The rows under the header, the columns as wide as their widest cell.
fn table(rows: &[Row]) -> String {
    let mut widths = HEADER.map(str::len);
    for (cells, _) in rows {
        for (w, c) in widths.iter_mut().zip(cells) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String; 8]| {
        let mut s = String::new();
        for (k, c) in cells.iter().enumerate() {
            let w = widths[k];
            s += &match (k, RIGHT[k]) {
                (7, _) => c.clone(),
                (_, true) => format!("{c:>w$}  "),
                (_, false) => format!("{c:<w$}  "),
            };
        }
        s + "\n"
    };
    let mut s = line(&HEADER.map(str::to_string));
    for (cells, message) in rows {
        s += &line(cells);
        if let Some(m) = message {
            s += &format!("    {m}\n");
        }
    }
    s
}

/// One case's table (its JUnit `<system-out>`).
pub fn case_table(r: &CaseReport) -> String {
    table(&case_rows(r))
}

/// The report: every case's rows, then "N passed, M failed" (and the cases not run).
pub fn report(reports: &[CaseReport]) -> String {
    let rows: Vec<Row> = reports.iter().flat_map(case_rows).collect();
    let mut s = table(&rows);
    let checks = reports.iter().flat_map(CaseReport::checks);
    let failed = checks.clone().filter(|c| !c.passed).count();
    let passed = checks.count() - failed;
    s += &format!("{passed} passed, {failed} failed");
    let errors = errors(reports);
    if errors > 0 {
        let cases = if errors == 1 { "case" } else { "cases" };
        s += &format!(", {errors} {cases} could not run");
    }
    s + "\n"
}

fn errors(reports: &[CaseReport]) -> usize {
    reports
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Error { .. }))
        .count()
}

/// Seconds with millisecond resolution.
fn seconds(s: f64) -> String {
    format!("{:.3}", s.max(0.0))
}

/// The counts of a testsuite(s) element: name, tests, failures, errors, time.
fn counts(name: &str, reports: &[CaseReport]) -> [(&'static str, String); 5] {
    let tests: usize = reports.iter().map(|r| r.checks().len().max(1)).sum();
    let failures = reports
        .iter()
        .flat_map(CaseReport::checks)
        .filter(|c| !c.passed)
        .count();
    [
        ("name", name.to_string()),
        ("tests", tests.to_string()),
        ("failures", failures.to_string()),
        ("errors", errors(reports).to_string()),
        ("time", seconds(reports.iter().map(|r| r.seconds).sum())),
    ]
}

/// The XML document around `body` (the testsuites element's content).
fn document(
    attrs: &[(&'static str, String)],
    body: impl FnOnce(&mut Writer<Vec<u8>>) -> std::io::Result<()>,
) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .and_then(|()| {
            w.create_element("testsuites")
                .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
                .write_inner_content(body)?;
            Ok(())
        })
        .expect("writing XML to memory");
    let mut s = String::from_utf8(w.into_inner()).expect("UTF-8 XML");
    s.push('\n');
    s
}

/// JUnit XML: a testsuite per case, a testcase per variable. A testcase's time is its share
/// of the case's wall time (one run serves every variable), so that they add up to the
/// testsuite's.
pub fn junit(reports: &[CaseReport]) -> String {
    document(&counts("aem verify", reports), |w| {
        for r in reports {
            let attrs = counts(&r.name, std::slice::from_ref(r));
            w.create_element("testsuite")
                .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
                .write_inner_content(|w| {
                    testcases(w, r)?;
                    w.create_element("system-out")
                        .write_text_content(BytesText::new(&case_table(r)))?;
                    Ok(())
                })?;
        }
        Ok(())
    })
}

fn testcases(w: &mut Writer<Vec<u8>>, r: &CaseReport) -> std::io::Result<()> {
    let testcase =
        |w: &mut Writer<Vec<u8>>, name: &str, time: f64, problem: Option<(&str, String)>| {
            let e = w.create_element("testcase").with_attributes([
                ("classname", r.name.as_str()),
                ("name", name),
                ("time", seconds(time).as_str()),
            ]);
            match problem {
                None => {
                    e.write_empty()?;
                }
                Some((tag, message)) => {
                    e.write_inner_content(|w| write_problem(w, tag, &message))?;
                }
            }
            Ok::<(), std::io::Error>(())
        };
    match &r.outcome {
        Outcome::Checked(checks) => {
            let share = r.seconds / checks.len().max(1) as f64;
            for c in checks {
                testcase(w, &c.variable, share, c.message().map(|m| ("failure", m)))?;
            }
        }
        Outcome::Error { stage, message } => {
            testcase(
                w,
                &stage.to_string(),
                r.seconds,
                Some(("error", message.clone())),
            )?;
        }
    }
    Ok(())
}

/// `<failure>` or `<error>`: the message's first line as its `message` (an attribute keeps no
/// line break), and the whole message, with the FMU's log, as its text when it has more lines.
fn write_problem(w: &mut Writer<Vec<u8>>, tag: &str, message: &str) -> std::io::Result<()> {
    let first = message.lines().next().unwrap_or_default();
    let e = w.create_element(tag).with_attribute(("message", first));
    if first == message {
        e.write_empty()?;
    } else {
        e.write_text_content(BytesText::new(message))?;
    }
    Ok(())
}

/// JUnit XML for a run that stopped before any case (no FMU, no benchmark set): one testcase
/// `aem verify`/`setup` with the error, so that CI still finds a report.
pub fn junit_error(message: &str) -> String {
    let attrs = [
        ("name", "aem verify".to_string()),
        ("tests", "1".into()),
        ("failures", "0".into()),
        ("errors", "1".into()),
        ("time", seconds(0.0)),
    ];
    document(&attrs, |w| {
        w.create_element("testsuite")
            .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
            .write_inner_content(|w| {
                w.create_element("testcase")
                    .with_attributes([
                        ("classname", "aem verify"),
                        ("name", "setup"),
                        ("time", "0.000"),
                    ])
                    .write_inner_content(|w| write_problem(w, "error", message))?;
                Ok(())
            })?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verify::{Stage, Unit, Worst};

    fn check(variable: &str, passed: bool) -> Check {
        Check {
            case: "c".into(),
            variable: variable.into(),
            unit: Unit::plain("m/s"),
            x: "time".into(),
            x_unit: Unit::plain("s"),
            max_error: 0.5,
            worst: Some(Worst {
                at: 2.0,
                got: 10.25,
                reference: 10.0,
                error: 0.25,
                tolerance: if passed { 0.5 } else { 0.125 },
            }),
            passed,
            missing: false,
            failure: None,
        }
    }

    /// Case "c" (x passes, `failing` fails, 0.5 s) and case "bad", stopped at `stage`.
    fn two_cases(failing: &str, stage: Stage, message: &str) -> [CaseReport; 2] {
        [
            CaseReport {
                name: "c".into(),
                seconds: 0.5,
                outcome: Outcome::Checked(vec![check("x", true), check(failing, false)]),
            },
            CaseReport {
                name: "bad".into(),
                seconds: 0.0,
                outcome: Outcome::Error {
                    stage,
                    message: message.into(),
                },
            },
        ]
    }

    #[test]
    fn the_table_has_units_plain_numbers_and_the_failures_below_their_rows() {
        let reports = two_cases(
            "y",
            Stage::Options,
            "bad: options.toml: line 3, key `stop_time`: invalid type",
        );
        assert_eq!(
            report(&reports),
            "case  variable      unit  max error  worst error  tolerance  at        result\n\
             c     x             m/s       0.500        0.250      0.500  time 2 s  pass\n\
             c     y             m/s       0.500        0.250      0.125  time 2 s  FAIL\n    \
             c: y at time 2 s: got 10.250 m/s, reference 10.000 m/s, error 0.250 > tolerance 0.12\n\
             bad   options.toml  -             -            -          -  -         ERROR\n    \
             bad: options.toml: line 3, key `stop_time`: invalid type\n\
             1 passed, 1 failed, 1 case could not run\n"
        );
    }

    #[test]
    fn junit_has_a_testsuite_per_case_with_times_system_out_and_failures() {
        let reports = two_cases(
            "a<b",
            Stage::Simulation,
            "bad: the simulation failed: \"x\" & y",
        );
        let j = junit(&reports);
        let expected_start = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <testsuites name=\"aem verify\" tests=\"3\" failures=\"1\" errors=\"1\" time=\"0.500\">\n  \
             <testsuite name=\"c\" tests=\"2\" failures=\"1\" errors=\"0\" time=\"0.500\">\n    \
             <testcase classname=\"c\" name=\"x\" time=\"0.250\"/>\n    \
             <testcase classname=\"c\" name=\"a&lt;b\" time=\"0.250\">\n      \
             <failure message=\"c: a&lt;b at time 2 s: got 10.250 m/s, reference 10.000 m/s, error 0.250 &gt; tolerance 0.12\"/>\n    \
             </testcase>\n    \
             <system-out>case  variable";
        assert!(j.starts_with(expected_start), "{j}");
        assert!(
            j.ends_with(
                "<testsuite name=\"bad\" tests=\"1\" failures=\"0\" errors=\"1\" time=\"0.000\">\n    \
                 <testcase classname=\"bad\" name=\"simulation\" time=\"0.000\">\n      \
                 <error message=\"bad: the simulation failed: &quot;x&quot; &amp; y\"/>\n    \
                 </testcase>\n    \
                 <system-out>case  variable    unit  max error  worst error  tolerance  at  result\n\
                 bad   simulation  -             -            -          -  -   ERROR\n    \
                 bad: the simulation failed: &quot;x&quot; &amp; y\n\
                 </system-out>\n  \
                 </testsuite>\n\
                 </testsuites>\n"
            ),
            "{j}"
        );
    }
}
