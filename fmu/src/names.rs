//! Mapping between a physics crate's Rust field names (with unit suffixes, e.g.
//! `chip_thickness_m`) and the FMU's variable names (`chip_thickness`), so that error messages
//! of the physics name the FMU variables a user sets.

/// The FMU name of a physics field (the field itself if it has no entry in `names`).
fn fmu_name<'a>(field: &'a str, names: &'a [(&'a str, &'a str)]) -> &'a str {
    names
        .iter()
        .find(|(rust, _)| *rust == field)
        .map_or(field, |(_, fmu)| fmu)
}

/// Replaces every identifier of the physics crate in `msg` by its FMU name.
pub fn rename_fields(msg: &str, names: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        if !word.is_empty() {
            out.push_str(fmu_name(word.as_str(), names));
            word.clear();
        }
    };
    for ch in msg.chars() {
        if ch.is_ascii_alphanumeric() || ch == '_' {
            word.push(ch);
        } else {
            flush(&mut word, &mut out);
            out.push(ch);
        }
    }
    flush(&mut word, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_identifiers_are_renamed() {
        let names = [
            ("chip_thickness_m", "chip_thickness"),
            ("emissivity", "emissivity"),
        ];
        assert_eq!(
            rename_fields("chip_thickness_m must be > 0, got -1", &names),
            "chip_thickness must be > 0, got -1"
        );
        assert_eq!(
            rename_fields("xchip_thickness_m stays", &names),
            "xchip_thickness_m stays"
        );
        assert_eq!(fmu_name("other", &names), "other");
    }
}
