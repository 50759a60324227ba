//! The figures of `aem simulate`, `aem mission`, `aem sweep` and `aem montecarlo`, read back
//! from their SVG copies: every axis has a label with its unit in brackets (or is a documented
//! unitless quantity), every tick label is a number or a power of ten without a `.0` ending or
//! a cut-off mantissa, legends use human names and rounded values, nothing sticks out of the
//! figure.

use std::path::{Path, PathBuf};
use std::process::Command;

use aem::plot::font;
use aem::plot::ticks::parse_label;
use aem::system::fmu_dir;

fn aem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aem"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-plots-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn require_fmus() {
    for id in ["ChipSatEntry", "ChipSatThermal", "ChipSatPower"] {
        assert!(
            fmu_dir().join(format!("{id}.fmu")).is_file(),
            "run `cargo xtask fmu` first (run-tests.sh does)"
        );
    }
}

fn run(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

/// One `<text>` of an SVG written by plotters.
#[derive(Debug)]
struct Text {
    x: f64,
    y: f64,
    size: f64,
    anchor: String,
    rotated: bool,
    text: String,
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    let end = tag[start..].find('"')? + start;
    Some(tag[start..end].to_string())
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

fn texts(svg: &str) -> Vec<Text> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text ") {
        rest = &rest[i..];
        let close = rest.find('>').unwrap();
        let tag = &rest[..close];
        let end = rest.find("</text>").unwrap();
        let num = |n: &str| attr(tag, n).unwrap().parse::<f64>().unwrap();
        out.push(Text {
            x: num("x"),
            y: num("y"),
            size: num("font-size"),
            anchor: attr(tag, "text-anchor").unwrap(),
            rotated: attr(tag, "transform").is_some(),
            text: unescape(rest[close + 1..end].trim()),
        });
        rest = &rest[end..];
    }
    out
}

/// The font-size attribute plotters writes for a font of `px` pixels.
fn svg_size(px: u32) -> f64 {
    px as f64 / 1.24
}

fn with_size(all: &[Text], px: u32) -> Vec<&Text> {
    all.iter()
        .filter(|t| (t.size - svg_size(px)).abs() < 1e-6)
        .collect()
}

/// The texts of an SVG drawn at a font size.
fn strings(svg: &Path, px: u32) -> Vec<String> {
    let all = texts(&std::fs::read_to_string(svg).unwrap());
    with_size(&all, px).iter().map(|t| t.text.clone()).collect()
}

/// Significant digits of a tick label's mantissa ("0.00125" → 3, "2×10⁻⁴" → 1, "10⁵" → 1).
fn significant_digits(label: &str) -> usize {
    let power_only = !label.contains('×') && !label.is_ascii();
    if power_only {
        return 1;
    }
    let mantissa = label.split('×').next().unwrap();
    let digits: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
    let digits = digits.trim_start_matches('0');
    let digits = if mantissa.contains('.') {
        digits
    } else {
        digits.trim_end_matches('0')
    };
    digits.len().max(1)
}

/// Whether an axis label gives its unit or names a documented unitless quantity.
fn has_unit(label: &str) -> bool {
    if let Some(open) = label.rfind(" [") {
        return label.ends_with(']') && label.len() > open + 3;
    }
    aem::labels::all().any(|l| l.unit.is_empty() && l.axis() == label)
}

/// Checks one SVG and returns its legend labels.
fn check_svg(path: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path).unwrap();
    let width: f64 = attr(&svg[..svg.find('>').unwrap()], "width")
        .unwrap()
        .parse()
        .unwrap();
    let height: f64 = attr(&svg[..svg.find('>').unwrap()], "height")
        .unwrap()
        .parse()
        .unwrap();
    let all = texts(&svg);
    let name = path.display();
    let titles = with_size(&all, font::TITLE);
    let axes = with_size(&all, font::AXIS);
    let ticks = with_size(&all, font::TICK);
    assert!(!titles.is_empty(), "{name}: no panel title");
    assert_eq!(
        axes.len(),
        2 * titles.len(),
        "{name}: an x and a y label per panel: {axes:?}"
    );
    for a in &axes {
        assert!(
            has_unit(&a.text),
            "{name}: axis label without a unit: {:?}",
            a.text
        );
        assert!(
            !a.text.contains('_'),
            "{name}: raw key as axis label: {:?}",
            a.text
        );
    }
    for t in &titles {
        assert!(
            !t.text.contains('_'),
            "{name}: raw key in a title: {:?}",
            t.text
        );
    }
    assert!(ticks.len() >= 4 * titles.len(), "{name}: too few ticks");
    for t in &ticks {
        let l = &t.text;
        assert!(
            parse_label(l).is_some(),
            "{name}: tick {l:?} is not a number"
        );
        assert!(!l.ends_with(".0"), "{name}: tick {l:?} ends in .0");
        assert!(!l.contains('e'), "{name}: tick {l:?} in e-notation");
        assert!(
            significant_digits(l) <= 6,
            "{name}: tick {l:?} is a cut-off mantissa"
        );
    }
    // Nothing sticks out of the figure (DejaVu Sans: digits 0.64 em wide, other characters
    // about 0.5 em on average).
    for t in &all {
        let em: f64 = t
            .text
            .chars()
            .map(|c| if c.is_ascii_digit() { 0.64 } else { 0.5 })
            .sum();
        let w = em * t.size * 1.24;
        let (lo, hi) = match t.anchor.as_str() {
            "start" => (t.x, t.x + w),
            "end" => (t.x - w, t.x),
            _ => (t.x - w / 2.0, t.x + w / 2.0),
        };
        if t.rotated {
            assert!(t.x >= 0.0 && t.x <= width, "{name}: {:?} outside", t.text);
        } else {
            assert!(
                lo >= -1.0 && hi <= width + 1.0 && t.y >= 0.0 && t.y <= height,
                "{name}: {:?} at x {lo:.0}..{hi:.0}, y {} outside {width}×{height}",
                t.text,
                t.y
            );
        }
    }
    let legend: Vec<String> = with_size(&all, font::LEGEND)
        .iter()
        .map(|t| t.text.clone())
        .collect();
    for l in &legend {
        assert!(!l.contains('_'), "{name}: raw key in the legend: {l:?}");
        for (i, _) in l.match_indices('=') {
            assert!(
                l[..i].ends_with(' ') && l[i + 1..].starts_with(' '),
                "{name}: raw key=value in the legend: {l:?}"
            );
        }
    }
    legend
}

/// The SVGs a command said it wrote ("plot: …" lines), each next to its PNG.
fn plots(stdout: &str) -> Vec<PathBuf> {
    let written: Vec<PathBuf> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("plot: "))
        .map(PathBuf::from)
        .collect();
    for p in &written {
        assert!(p.is_file(), "{} written", p.display());
    }
    let svgs: Vec<PathBuf> = written
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .cloned()
        .collect();
    for s in &svgs {
        assert!(
            written.contains(&s.with_extension("png")),
            "{}: a PNG too",
            s.display()
        );
    }
    assert_eq!(svgs.len() * 2, written.len(), "a PNG and an SVG per figure");
    svgs
}

fn file_names(paths: &[PathBuf]) -> Vec<String> {
    paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
        .collect()
}

#[test]
fn simulate_writes_the_trajectory_figures() {
    let out = tmp("simulate");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/chipsat_venus.toml");
    let stdout = run(aem().arg("simulate").arg(&scenario).arg("--out").arg(&out));
    let svgs = plots(&stdout);
    assert_eq!(
        file_names(&svgs),
        [
            "altitude_vs_time.svg",
            "speed_mach_vs_altitude.svg",
            "speed_mach_vs_time.svg",
            "cd_knudsen_vs_altitude.svg",
            "cd_knudsen_vs_time.svg",
            "acceleration_vs_altitude.svg",
            "acceleration_vs_time.svg",
        ]
    );
    for s in &svgs {
        assert_eq!(s.parent().unwrap(), out, "next to trajectory.csv");
        check_svg(s);
    }
    let svg = out.join("speed_mach_vs_time.svg");
    let axes = strings(&svg, font::AXIS);
    assert_eq!(
        axes,
        [
            "speed [m/s]",
            "time [h]",
            "speed [m/s]",
            "time [s]",
            "Mach number",
            "time [h]",
            "Mach number",
            "time [s]"
        ]
    );
    // Speed on a log axis: powers of ten, 10⁻¹ to 10⁴ m/s over the descent.
    let ticks = strings(&svg, font::TICK);
    for decade in ["10⁻¹", "10⁰", "10¹", "10²", "10³", "10⁴"] {
        assert!(ticks.iter().any(|t| t == decade), "{decade} in {ticks:?}");
    }
}

#[test]
fn mission_figures_have_units_and_a_legend_for_the_coinciding_temperatures() {
    require_fmus();
    let out = tmp("mission");
    let stdout = run(aem().args(["mission", "--quiet", "--out"]).arg(&out));
    let svgs = plots(&stdout);
    assert_eq!(
        file_names(&svgs),
        [
            "altitude_vs_time.svg",
            "speed_mach_vs_altitude.svg",
            "cd_knudsen_vs_altitude.svg",
            "acceleration_vs_altitude.svg",
            "heat_flux_temperatures_vs_time.svg",
            "voltage_energy_vs_time.svg",
        ]
    );
    let mut legends = Vec::new();
    for s in &svgs {
        legends.push(check_svg(s));
    }
    // The bare chip's surface is the chip: dashed over it and said so.
    assert_eq!(
        legends[4],
        [
            "chip",
            "surface (same as chip)",
            "ambient gas",
            "chip",
            "ambient gas (dashed over chip where they meet)"
        ]
    );
    // The brown-out at 31 s of a 69 h descent gets panels in seconds, with its time.
    let svg = out.join("voltage_energy_vs_time.svg");
    let titles = strings(&svg, font::TITLE);
    assert_eq!(
        titles,
        [
            "Supercapacitor voltage over the whole descent",
            "Supercapacitor voltage, first 70 s",
            "Stored energy over the whole descent",
            "Stored energy, first 70 s",
        ]
    );
    let notes = strings(&svg, font::NOTE);
    assert_eq!(notes, ["brown-out at 31.4 s", "brown-out at 31.4 s"]);
}

#[test]
fn sweep_figures_name_their_axes_and_overlay_table_8() {
    require_fmus();
    let out = tmp("sweep");
    run(aem()
        .args([
            "sweep",
            "--param",
            "thickness=25e-6,250e-6,2.5e-3",
            "--param",
            "angle_of_attack=0.8,1.5707963267948966",
            "--out",
        ])
        .arg(&out));
    let svg = out.join("sweep_useful_time_s.svg");
    assert!(out.join("sweep_useful_time_s.png").is_file());
    let legend = check_svg(&svg);
    // The angle of attack does not change the useful time: the second curve is dashed over
    // the first, and its label says so.
    assert_eq!(
        legend,
        ["α = 45.8°", "α = 90° (same as α = 45.8°)", "paper, Table 8"]
    );
    let all = texts(&std::fs::read_to_string(&svg).unwrap());
    let axes = strings(&svg, font::AXIS);
    assert_eq!(
        axes,
        [
            "useful time in the 47–51 km band [h]",
            "chip thickness [µm]"
        ]
    );
    let title = &strings(&svg, font::TITLE)[0];
    assert_eq!(
        title,
        "Useful time in the 47–51 km band against chip thickness"
    );
    // 25 µm to 2.5 mm: a log x axis in µm, its 1-2-5 ticks labelled (three decades), and a
    // log y axis for the power law.
    let x_ticks: Vec<&str> = with_size(&all, font::TICK)
        .iter()
        .filter(|t| t.anchor == "middle")
        .map(|t| t.text.as_str())
        .collect();
    assert_eq!(
        x_ticks,
        ["20", "50", "100", "200", "500", "1000", "2000", "5000"]
    );

    // The coupled mission: the example of a raw key turned into a name.
    let out = tmp("sweep-mission");
    let system = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/venus_mission.toml");
    run(aem()
        .arg("sweep")
        .arg("--system")
        .arg(&system)
        .args([
            "--param",
            "entry.thickness+thermal.chip_thickness=25e-6,100e-6,250e-6",
            "--metric",
            "peak_entry_chip_temperature_K",
            "--out",
        ])
        .arg(&out));
    let svg = out.join("sweep_peak_entry_chip_temperature_K.svg");
    assert!(check_svg(&svg).is_empty(), "one curve, no legend");
    let axes = strings(&svg, font::AXIS);
    assert_eq!(
        axes,
        [
            "peak chip temperature during entry [K]",
            "chip thickness [µm]"
        ]
    );
}

#[test]
fn montecarlo_histogram_counts_members() {
    require_fmus();
    let out = tmp("montecarlo");
    let system = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/entry_venus.toml");
    run(aem()
        .arg("montecarlo")
        .arg("--system")
        .arg(&system)
        .args([
            "--members",
            "6",
            "--dist",
            "density_scale=lognormal:0:0.1",
            "--out",
        ])
        .arg(&out));
    let svg = out.join("histogram_useful_time_s.svg");
    assert!(out.join("histogram_useful_time_s.png").is_file());
    check_svg(&svg);
    let all = texts(&std::fs::read_to_string(&svg).unwrap());
    let axes = strings(&svg, font::AXIS);
    assert_eq!(
        axes,
        ["number of members", "useful time in the 47–51 km band [h]"]
    );
    // Counts: whole numbers only.
    let y_ticks: Vec<f64> = with_size(&all, font::TICK)
        .iter()
        .filter(|t| t.anchor == "end")
        .map(|t| parse_label(&t.text).unwrap())
        .collect();
    assert!(
        !y_ticks.is_empty() && y_ticks.iter().all(|v| v.fract() == 0.0),
        "{y_ticks:?}"
    );
}

#[test]
fn the_svg_reader_sees_what_the_writer_wrote() {
    // The checks above read texts by font size; a figure of known content proves the reader.
    let dir = tmp("reader");
    let pts: Vec<(f64, f64)> = (0..=10)
        .map(|i| (i as f64 * 1e3, 35.0 + i as f64 / 10.0))
        .collect();
    let written = aem::plot::figure(
        &dir.join("f.png"),
        &[aem::plot::Panel::new(
            "title",
            "x [m]",
            "y [K]",
            vec![aem::plot::Series::new("one", pts)],
        )],
    )
    .unwrap();
    let all = texts(&std::fs::read_to_string(&written[1]).unwrap());
    let of = |px| -> Vec<String> { with_size(&all, px).iter().map(|t| t.text.clone()).collect() };
    assert_eq!(of(font::TITLE), ["title"]);
    assert_eq!(of(font::AXIS), ["y [K]", "x [m]"]);
    assert_eq!(of(font::LEGEND), ["one"]);
    assert_eq!(
        of(font::TICK),
        [
            "35", "35.2", "35.4", "35.6", "35.8", "36", "0", "2000", "4000", "6000", "8000",
            "10000"
        ]
    );
    assert_eq!(significant_digits("0.00125"), 3);
    assert_eq!(significant_digits("9999999999"), 10);
    assert_eq!(significant_digits("10000"), 1);
    assert_eq!(significant_digits("2×10⁻⁴"), 1);
    assert!(has_unit("chip thickness [µm]") && has_unit("Mach number"));
    assert!(!has_unit("thickness") && !has_unit("x []"));
}
