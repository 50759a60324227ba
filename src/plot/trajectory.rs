//! The trajectory figures of `aem simulate` (from trajectory.csv) and `aem mission` (from the
//! entry FMU's columns of mission.csv): altitude, speed and Mach, C_D and Kn, acceleration
//! load and flight-path angle, against time and against altitude.

use std::path::{Path, PathBuf};

use super::{figure, zip, Panel, PlotError, Series};
use crate::labels::axis_label;
use crate::table::Table;

/// The columns the trajectory figures draw, SI.
pub struct Trajectory {
    pub time_s: Vec<f64>,
    pub altitude_m: Vec<f64>,
    pub velocity_m_s: Vec<f64>,
    pub mach: Vec<f64>,
    pub drag_coefficient: Vec<f64>,
    pub knudsen: Vec<f64>,
    pub acceleration_load: Vec<f64>,
    pub flight_path_angle_rad: Vec<f64>,
}

pub(super) fn table_error(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Reads named columns of a CSV (trajectory.csv or mission.csv).
pub(super) fn columns<const N: usize>(
    csv: &Path,
    names: [&str; N],
) -> Result<[Vec<f64>; N], PlotError> {
    let table = Table::read(csv).map_err(|e| table_error(csv, e))?;
    let mut out: [Vec<f64>; N] = std::array::from_fn(|_| Vec::new());
    for (o, n) in out.iter_mut().zip(names) {
        *o = table.column(n).map_err(|e| table_error(csv, e))?.to_vec();
    }
    Ok(out)
}

impl Trajectory {
    /// The columns of trajectory.csv ([`crate::output::TRAJECTORY_COLUMNS`]).
    pub fn from_trajectory_csv(csv: &Path) -> Result<Trajectory, PlotError> {
        Trajectory::read(
            csv,
            [
                "time_s",
                "altitude_m",
                "velocity_m_s",
                "mach",
                "drag_coefficient",
                "knudsen",
                "acceleration_load",
                "flight_path_angle_rad",
            ],
        )
    }

    /// The entry FMU's columns of mission.csv (instance `entry`).
    pub fn from_mission_csv(csv: &Path) -> Result<Trajectory, PlotError> {
        Trajectory::read(
            csv,
            [
                "time",
                "entry.altitude",
                "entry.velocity",
                "entry.mach",
                "entry.drag_coefficient",
                "entry.knudsen",
                "entry.acceleration_load",
                "entry.flight_path_angle",
            ],
        )
    }

    fn read(csv: &Path, names: [&str; 8]) -> Result<Trajectory, PlotError> {
        let [time_s, altitude_m, velocity_m_s, mach, drag_coefficient, knudsen, acceleration_load, flight_path_angle_rad] =
            columns(csv, names)?;
        Ok(Trajectory {
            time_s,
            altitude_m,
            velocity_m_s,
            mach,
            drag_coefficient,
            knudsen,
            acceleration_load,
            flight_path_angle_rad,
        })
    }

    /// The end of the entry pulse [s]: 1.5 × the time the load, after its peak, has come down
    /// to within 5 % of the way from 1 g₀ (falling at terminal speed) to the peak, rounded up to
    /// 100 s (the whole run if that is shorter).
    pub fn entry_window_s(&self) -> f64 {
        let n = &self.acceleration_load;
        let end = self.time_s.last().copied().unwrap_or(0.0);
        let Some((i_peak, peak)) = n
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
        else {
            return end;
        };
        let settled = 1.0 + 0.05 * (peak - 1.0);
        let t_settled = (i_peak..n.len())
            .find(|&i| n[i] <= settled)
            .map_or(end, |i| self.time_s[i]);
        ((1.5 * t_settled / 100.0).ceil() * 100.0).clamp(100.0, end.max(100.0))
    }
}

/// Values of `y` for rows with t ≤ `until` (the rows are in time order).
pub(super) fn until(t: &[f64], y: &[f64], limit: f64) -> Vec<(f64, f64)> {
    t.iter()
        .zip(y)
        .take_while(|(t, _)| **t <= limit)
        .map(|(t, y)| (*t, *y))
        .collect()
}

fn scaled(x: &[f64], f: f64) -> Vec<f64> {
    x.iter().map(|v| v / f).collect()
}

/// One series of a quantity (its colour fixed by the quantity).
fn one(q: &str, points: Vec<(f64, f64)>) -> Vec<Series> {
    vec![Series::new("", points).quantity(q)]
}

/// Writes the trajectory figures into `out`; `against_time` adds speed and Mach, C_D and Kn,
/// load and γ against time. A run of more than 2 h is shown in hours and, when the entry pulse
/// is under a quarter of it, each time panel gets a second one of the pulse in seconds.
/// Returns the files written (PNG and SVG of each figure).
pub fn trajectory_figures(
    tr: &Trajectory,
    out: &Path,
    against_time: bool,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    let mut save = |name: &str, panels: Vec<Panel>| -> Result<(), PlotError> {
        written.extend(figure(&out.join(name), &panels)?);
        Ok(())
    };
    let t = &tr.time_s;
    let end_s = t.last().copied().unwrap_or(0.0);
    let (whole_t, whole_label) = if end_s > 7200.0 {
        (scaled(t, 3600.0), "time [h]")
    } else {
        (t.clone(), "time [s]")
    };
    let km = scaled(&tr.altitude_m, 1e3);
    let gamma_deg: Vec<f64> = tr
        .flight_path_angle_rad
        .iter()
        .map(|g| g.to_degrees())
        .collect();
    let window = tr.entry_window_s();
    let with_pulse = window < 0.25 * end_s;
    let h_label = axis_label("altitude");
    let mut altitude = vec![Panel::new(
        "Altitude against time (paper Fig. 9)",
        whole_label,
        &h_label,
        one("altitude", zip(&whole_t, &km)),
    )];
    if with_pulse {
        altitude.push(Panel::new(
            &format!("Altitude during the entry pulse (first {window:.0} s)"),
            "time [s]",
            &h_label,
            one("altitude", until(t, &km, window)),
        ));
    }
    save("altitude_vs_time.png", altitude)?;
    // (file, [(quantity, column, name, the paper's figure, log y)]).
    type Quantity<'a> = (&'a str, &'a [f64], &'a str, &'a str, bool);
    let pairs: [(&str, [Quantity; 2]); 3] = [
        (
            "speed_mach",
            [
                ("speed", &tr.velocity_m_s, "Speed", "Fig. 10", true),
                ("mach", &tr.mach, "Mach number", "Fig. 12", true),
            ],
        ),
        (
            "cd_knudsen",
            [
                (
                    "drag_coefficient",
                    &tr.drag_coefficient,
                    "Drag coefficient",
                    "Fig. 5",
                    false,
                ),
                ("knudsen", &tr.knudsen, "Knudsen number", "Fig. 3", true),
            ],
        ),
        (
            "acceleration",
            [
                (
                    "acceleration_load",
                    &tr.acceleration_load,
                    "Acceleration load",
                    "Fig. 14",
                    false,
                ),
                (
                    "flight_path_angle",
                    &gamma_deg,
                    "Flight-path angle",
                    "Fig. 13",
                    false,
                ),
            ],
        ),
    ];
    let pulse_t: Vec<f64> = until(t, t, window).into_iter().map(|p| p.0).collect();
    for (file, quantities) in pairs {
        let panel = |(q, y, _, _, log): &Quantity, x: &[f64], x_label: &str, title: String| {
            let key = if *q == "speed" { "velocity" } else { q };
            let p = Panel::new(&title, x_label, &axis_label(key), one(q, zip(x, y)));
            if *log {
                p.log_y()
            } else {
                p
            }
        };
        save(
            &format!("{file}_vs_altitude.png"),
            quantities
                .iter()
                .map(|q| {
                    let title = format!("{} against altitude (paper {})", q.2, q.3);
                    panel(q, &km, &h_label, title)
                })
                .collect(),
        )?;
        if against_time {
            // Each quantity over the whole descent, then over the entry pulse at its own
            // scale [s].
            save(
                &format!("{file}_vs_time.png"),
                quantities
                    .iter()
                    .flat_map(|q| {
                        let whole = format!("{} against time (paper {})", q.2, q.3);
                        let pulse = format!("{} during the entry pulse (first {window:.0} s)", q.2);
                        let pulse_q = (q.0, &q.1[..pulse_t.len()], q.2, q.3, q.4);
                        let mut panels = vec![panel(q, &whole_t, whole_label, whole)];
                        if with_pulse {
                            panels.push(panel(&pulse_q, &pulse_t, "time [s]", pulse));
                        }
                        panels
                    })
                    .collect(),
            )?;
        }
    }
    Ok(written)
}

/// `aem simulate`'s figures from its trajectory.csv, written next to it: altitude against
/// time; speed and Mach, C_D and Kn, acceleration load and γ against altitude and against
/// time. Returns the files written (PNG and SVG of each figure).
pub fn plot_trajectory(csv: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let tr = Trajectory::from_trajectory_csv(csv)?;
    trajectory_figures(&tr, csv.parent().unwrap_or(Path::new(".")), true)
}
