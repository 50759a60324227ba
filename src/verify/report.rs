//! The report of `aem verify`: a text table and JUnit XML.

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use super::Check;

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

/// JUnit XML: one testcase per case and variable.
pub fn junit(checks: &[Check]) -> String {
    let failed = checks.iter().filter(|c| !c.passed).count().to_string();
    let tests = checks.len().to_string();
    let counts = [
        ("name", "aem verify"),
        ("tests", tests.as_str()),
        ("failures", failed.as_str()),
    ];
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .and_then(|()| {
            w.create_element("testsuites")
                .with_attributes(counts)
                .write_inner_content(|w| {
                    w.create_element("testsuite")
                        .with_attributes(counts)
                        .write_inner_content(|w| {
                            for c in checks {
                                testcase(w, c)?;
                            }
                            Ok(())
                        })?;
                    Ok(())
                })?;
            Ok(())
        })
        .expect("writing XML to memory");
    let mut s = String::from_utf8(w.into_inner()).expect("UTF-8 XML");
    s.push('\n');
    s
}

fn testcase(w: &mut Writer<Vec<u8>>, c: &Check) -> std::io::Result<()> {
    let e = w.create_element("testcase").with_attributes([
        ("classname", c.case.as_str()),
        ("name", c.variable.as_str()),
    ]);
    if c.passed {
        e.write_empty()?;
        return Ok(());
    }
    let msg = c.failure.clone().unwrap_or_else(|| {
        format!(
            "error {:e} exceeds the tolerance {:e} at {} (largest error {:e})",
            c.worst_error, c.tolerance, c.at, c.max_error
        )
    });
    e.write_inner_content(|w| {
        w.create_element("failure")
            .with_attribute(("message", msg.as_str()))
            .write_empty()?;
        Ok(())
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn junit_has_one_testcase_per_check_and_escapes_text() {
        let check = |variable: &str, failure: Option<&str>| Check {
            case: "c".into(),
            variable: variable.into(),
            max_error: 0.5,
            worst_error: 0.25,
            tolerance: 0.125,
            at: 2.0,
            passed: failure.is_none(),
            failure: failure.map(str::to_string),
        };
        let j = junit(&[check("x", None), check("y", Some("a < b & \"c\""))]);
        assert_eq!(
            j,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <testsuites name=\"aem verify\" tests=\"2\" failures=\"1\">\n  \
             <testsuite name=\"aem verify\" tests=\"2\" failures=\"1\">\n    \
             <testcase classname=\"c\" name=\"x\"/>\n    \
             <testcase classname=\"c\" name=\"y\">\n      \
             <failure message=\"a &lt; b &amp; &quot;c&quot;\"/>\n    \
             </testcase>\n  \
             </testsuite>\n\
             </testsuites>\n"
        );
    }
}
