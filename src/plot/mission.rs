//! `aem mission`'s figures: the paper's Figures 3–16 and what the paper lacks (heat flux,
//! temperatures, voltage, energy).

use std::path::{Path, PathBuf};

use super::trajectory::{columns, trajectory_figures, until, Trajectory};
use super::{figure, zip, Panel, PlotError, Series, Style};
use crate::labels::axis_label;

/// The mission figures from mission.csv, written into `out`: altitude against time; speed and
/// Mach, C_D and Kn, load and γ against altitude; heat flux and temperatures; voltage and
/// stored energy (with the first seconds, where the brown-out happens, at their own scale).
/// Returns the files written, PNG and SVG of each figure.
pub fn plot_mission(csv: &Path, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let tr = Trajectory::from_mission_csv(csv)?;
    let mut written = trajectory_figures(&tr, out, false)?;
    let [q, tchip, tsurf, tgas, volt, energy, brownout] = columns(
        csv,
        [
            "thermal.heat_flux",
            "thermal.chip_temperature",
            "thermal.surface_temperature",
            "entry.temperature",
            "power.voltage",
            "power.stored_energy",
            "power.brownout",
        ],
    )?;
    let t = &tr.time_s;
    let hours: Vec<f64> = t.iter().map(|x| x / 3600.0).collect();
    let window = tr.entry_window_s();
    let q_cm2: Vec<f64> = q.iter().map(|x| x / 1e4).collect();
    let temperature = "temperature [K]";
    let temps = |x: &[f64], limit: Option<f64>, surface: bool| {
        let pick = |y: &[f64]| match limit {
            Some(l) => until(t, y, l)
                .into_iter()
                .map(|p| p.1)
                .collect::<Vec<f64>>(),
            None => y.to_vec(),
        };
        let mut s = vec![Series::new("chip", zip(x, &pick(&tchip)))];
        if surface {
            s.push(Series::new("surface", zip(x, &pick(&tsurf))));
        }
        s.push(Series::new("ambient gas", zip(x, &pick(&tgas))));
        s
    };
    let pulse_t: Vec<f64> = until(t, t, window).into_iter().map(|p| p.0).collect();
    written.extend(figure(
        &out.join("heat_flux_temperatures_vs_time.png"),
        &[
            Panel::new(
                &format!("Absorbed heat flux during the entry pulse (first {window:.0} s)"),
                "time [s]",
                &axis_label("heat_flux"),
                vec![Series::new("", until(t, &q_cm2, window)).quantity("heat_flux")],
            ),
            Panel::new(
                &format!("Temperatures during the entry pulse (first {window:.0} s)"),
                "time [s]",
                temperature,
                temps(&pulse_t, Some(window), true),
            ),
            Panel::new(
                "Temperatures over the whole descent",
                "time [h]",
                temperature,
                temps(&hours, None, false),
            ),
        ],
    )?);
    let energy_mj: Vec<f64> = energy.iter().map(|e| e * 1e3).collect();
    // The brown-out (seconds into a descent of hours) gets panels of its own.
    // Its time from summary.json when `aem mission` wrote one (the CSV has it to a step).
    let from_summary = std::fs::read_to_string(out.join("summary.json"))
        .ok()
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
        .and_then(|v| v.get("brownout_time_s")?.as_f64());
    let brownout_s = from_summary.or_else(|| {
        t.iter()
            .zip(&brownout)
            .find(|(_, b)| **b >= 0.5)
            .map(|(t, _)| *t)
    });
    let mut panels = vec![
        Panel::new(
            "Supercapacitor voltage over the whole descent",
            "time [h]",
            &axis_label("voltage"),
            vec![Series::new("", zip(&hours, &volt)).quantity("voltage")],
        ),
        Panel::new(
            "Stored energy over the whole descent",
            "time [h]",
            &axis_label("stored_energy"),
            vec![Series::new("", zip(&hours, &energy_mj)).quantity("stored_energy")],
        ),
    ];
    if let Some(tb) = brownout_s.filter(|tb| *tb < 0.05 * t.last().copied().unwrap_or(0.0)) {
        let zoom = (2.0 * tb / 10.0).ceil() * 10.0;
        let note = format!("brown-out at {} s", crate::labels::round(tb, 3));
        for (title, key, y) in [
            ("Supercapacitor voltage", "voltage", &volt),
            ("Stored energy", "stored_energy", &energy_mj),
        ] {
            panels.push(
                Panel::new(
                    &format!("{title}, first {zoom:.0} s"),
                    "time [s]",
                    &axis_label(key),
                    vec![Series::new("", until(t, y, zoom))
                        .quantity(key)
                        .style(Style::Line)],
                )
                .mark(tb, note.clone()),
            );
        }
        // Whole descent, then the zoom of each quantity beneath it.
        panels.swap(1, 2);
    }
    written.extend(figure(&out.join("voltage_energy_vs_time.png"), &panels)?);
    Ok(written)
}
