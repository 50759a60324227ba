//! Supercapacitor energy store and payload loads of a ChipSat. Pure physics, integrated with
//! the one-step Rosenbrock method of `aem_solver::rosenbrock` (no restart when the inputs
//! change); brown-out, restart and the charging limit are located inside a step as roots on
//! the step's interpolant.
//!
//! See `README.md` in this crate for the model, equations, parameters and choices.
#![forbid(unsafe_code)]
#![allow(non_snake_case)]

use aem_solver::budget::{all_or_nothing, StepBudget, StepBudgetExceeded};
use aem_solver::rosenbrock::rtol_rule;
pub use aem_solver::rosenbrock::MIN_RTOL;
use aem_solver::rosenbrock::{
    first_time, hermite, OneStepSystem, Ros3, Ros3Error, Ros3Options, Ros3Stats,
};
use serde::{Deserialize, Serialize};

/// The smallest store the model takes, F (1 aF, far below any real capacitor, so that every
/// positive areal capacitance and area of a sane size is accepted): below it, in the denormal
/// range, 1/C and the energies q^2/2C leave f64 (a denormal capacitance gave an infinite
/// derating energy).
pub const MIN_CAPACITANCE_F: f64 = 1e-18;

/// Parameters of the power model. Every field has a default (see [`Default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PowerConfig {
    /// Areal capacitance of the micro-supercapacitor, F/m^2. Default 0.805 (80.5 uF/cm^2).
    pub areal_capacitance_F_m2: f64,
    /// Electrode area, m^2. Default 1e-4 (1 cm^2).
    pub area_m2: f64,
    /// Initial capacitor voltage, V. Default 2.7 (organic electrolyte).
    pub initial_voltage_V: f64,
    /// Brown-out voltage at the terminals, V. Default 1.8 (CC430 minimum supply).
    pub min_voltage_V: f64,
    /// Charging limit of the harvester, V (>= initial_voltage_V). Default 2.7.
    pub max_voltage_V: f64,
    /// Equivalent series resistance at the reference temperature, ohm. Default 10.
    pub esr_ohm: f64,
    /// Leakage conductance (parallel resistance 1/G) at the reference temperature, S.
    /// Default 1e-7 (10 Mohm). 0 = no leakage.
    pub leakage_conductance_S: f64,
    /// MCU sleep power (payload disabled), W. Default 5e-6.
    pub mcu_sleep_power_W: f64,
    /// MCU active power (payload enabled), W. Default 3e-3.
    pub mcu_active_power_W: f64,
    /// Radio transmit power, W. Default 25e-3.
    pub radio_power_W: f64,
    /// Fraction of the payload-enabled time the radio transmits, -. Default 0.1.
    pub radio_duty_cycle: f64,
    /// Science payload power (payload enabled), W. Default 1e-3.
    pub payload_power_W: f64,
    /// Radio data rate while transmitting, bit/s. Default 84e3.
    pub data_rate_bit_s: f64,
    /// After a brown-out, restart when harvesting recharges the capacitor to restart_voltage_V.
    /// Default false (the chip stays dead).
    pub allow_restart: bool,
    /// Restart voltage (allow_restart), V (> min_voltage_V, <= max_voltage_V). Default 2.2.
    pub restart_voltage_V: f64,
    /// Temperature at which the derating is neutral, K. Default 298.15.
    pub reference_temperature_K: f64,
    /// Linear capacitance coefficient, 1/K: C = C0 (1 + a (T - T_ref)). Default 0.
    pub capacitance_temp_coeff_1_K: f64,
    /// Linear ESR coefficient, 1/K: ESR = ESR0 (1 + b (T - T_ref)), floored at 0. Default 0.
    pub esr_temp_coeff_1_K: f64,
    /// Leakage doubles every this many kelvin: G = G0 2^((T - T_ref)/dT). Default 10.
    pub leakage_doubling_K: f64,
    /// Integrator relative tolerance. Default 1e-10.
    pub rtol: f64,
    /// Integrator absolute tolerance on the charge, C. Default 1e-16.
    pub atol_charge_C: f64,
    /// Integrator absolute tolerance on the loss accumulators, J. Default 1e-16.
    pub atol_energy_J: f64,
}

impl Default for PowerConfig {
    fn default() -> Self {
        PowerConfig {
            areal_capacitance_F_m2: 0.805,
            area_m2: 1e-4,
            initial_voltage_V: 2.7,
            min_voltage_V: 1.8,
            max_voltage_V: 2.7,
            esr_ohm: 10.0,
            leakage_conductance_S: 1e-7,
            mcu_sleep_power_W: 5e-6,
            mcu_active_power_W: 3e-3,
            radio_power_W: 25e-3,
            radio_duty_cycle: 0.1,
            payload_power_W: 1e-3,
            data_rate_bit_s: 84e3,
            allow_restart: false,
            restart_voltage_V: 2.2,
            reference_temperature_K: 298.15,
            capacitance_temp_coeff_1_K: 0.0,
            esr_temp_coeff_1_K: 0.0,
            leakage_doubling_K: 10.0,
            rtol: 1e-10,
            atol_charge_C: 1e-16,
            atol_energy_J: 1e-16,
        }
    }
}

/// Errors of the power model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PowerError {
    /// A parameter is out of range; `parameter` is the config field name.
    #[error("parameter '{parameter}' {message}")]
    InvalidParameter {
        parameter: &'static str,
        message: String,
    },
    /// An input is out of range.
    #[error("input '{input}' {message}")]
    InvalidInput {
        input: &'static str,
        message: String,
    },
    /// advance_to was asked to go back in time.
    #[error("advance_to({requested_s}) is before the current time {current_s}")]
    TimeBackwards { requested_s: f64, current_s: f64 },
    /// Too many mode switches inside one step (chattering).
    #[error("more than {0} mode switches in one step (chattering between brown-out and restart?)")]
    TooManyEvents(usize),
    /// A snapshot does not fit this model.
    #[error("restore: {0}")]
    Restore(String),
    /// The integrator failed.
    #[error("power integrator: {0}")]
    Solver(#[from] Ros3Error),
    /// One [`PowerModel::advance_to`] needed more than [`MAX_STEPS_PER_CALL`] internal steps.
    #[error("power integrator: {0}")]
    Budget(#[from] StepBudgetExceeded),
    /// The right-hand side is not defined at the current state.
    #[error("power model: the state is outside the model's domain: {0}")]
    Domain(String),
}

fn require(name: &'static str, v: f64, ok: bool, what: &str) -> Result<(), PowerError> {
    if !v.is_finite() || !ok {
        return Err(PowerError::InvalidParameter {
            parameter: name,
            message: format!("must be {what}, got {v}"),
        });
    }
    Ok(())
}

impl PowerConfig {
    /// Checks every parameter; the error names the first offending one and why.
    pub fn validate(&self) -> Result<(), PowerError> {
        let c = self;
        require(
            "areal_capacitance_F_m2",
            c.areal_capacitance_F_m2,
            c.areal_capacitance_F_m2 > 0.0,
            "> 0",
        )?;
        require("area_m2", c.area_m2, c.area_m2 > 0.0, "> 0")?;
        require(
            "min_voltage_V",
            c.min_voltage_V,
            c.min_voltage_V > 0.0,
            "> 0",
        )?;
        require(
            "initial_voltage_V",
            c.initial_voltage_V,
            c.initial_voltage_V > c.min_voltage_V,
            "> min_voltage_V",
        )?;
        require(
            "max_voltage_V",
            c.max_voltage_V,
            c.max_voltage_V >= c.initial_voltage_V,
            ">= initial_voltage_V",
        )?;
        require("esr_ohm", c.esr_ohm, c.esr_ohm >= 0.0, ">= 0")?;
        require(
            "leakage_conductance_S",
            c.leakage_conductance_S,
            c.leakage_conductance_S >= 0.0,
            ">= 0",
        )?;
        require(
            "mcu_sleep_power_W",
            c.mcu_sleep_power_W,
            c.mcu_sleep_power_W >= 0.0,
            ">= 0",
        )?;
        require(
            "mcu_active_power_W",
            c.mcu_active_power_W,
            c.mcu_active_power_W >= 0.0,
            ">= 0",
        )?;
        require(
            "radio_power_W",
            c.radio_power_W,
            c.radio_power_W >= 0.0,
            ">= 0",
        )?;
        require(
            "radio_duty_cycle",
            c.radio_duty_cycle,
            (0.0..=1.0).contains(&c.radio_duty_cycle),
            "in [0, 1]",
        )?;
        require(
            "payload_power_W",
            c.payload_power_W,
            c.payload_power_W >= 0.0,
            ">= 0",
        )?;
        require(
            "data_rate_bit_s",
            c.data_rate_bit_s,
            c.data_rate_bit_s >= 0.0,
            ">= 0",
        )?;
        require(
            "restart_voltage_V",
            c.restart_voltage_V,
            c.restart_voltage_V > c.min_voltage_V && c.restart_voltage_V <= c.max_voltage_V,
            "> min_voltage_V and <= max_voltage_V",
        )?;
        require(
            "reference_temperature_K",
            c.reference_temperature_K,
            c.reference_temperature_K > 0.0,
            "> 0",
        )?;
        require(
            "capacitance_temp_coeff_1_K",
            c.capacitance_temp_coeff_1_K,
            true,
            "finite",
        )?;
        require("esr_temp_coeff_1_K", c.esr_temp_coeff_1_K, true, "finite")?;
        require(
            "leakage_doubling_K",
            c.leakage_doubling_K,
            c.leakage_doubling_K > 0.0,
            "> 0",
        )?;
        let (rtol_ok, rtol_rule) = rtol_rule(c.rtol);
        require("rtol", c.rtol, rtol_ok, rtol_rule)?;
        require(
            "atol_charge_C",
            c.atol_charge_C,
            c.atol_charge_C > 0.0 && c.atol_charge_C <= MAX_ATOL_CHARGE_C,
            "in (0, 1e-9] (a looser one lets the charge chatter across the charging limit)",
        )?;
        require(
            "atol_energy_J",
            c.atol_energy_J,
            c.atol_energy_J > 0.0,
            "> 0",
        )?;
        // Derived quantities: the capacitance and, through the charge at max_voltage_V, the
        // stored energy q^2 / 2C must be finite and > 0 (extreme but finite parameters must
        // not give an inf or NaN output).
        let cap = c.nominal_capacitance_F();
        let q_max = cap * c.max_voltage_V;
        if !(cap.is_finite() && cap >= MIN_CAPACITANCE_F && (q_max * q_max).is_finite()) {
            return Err(PowerError::InvalidParameter {
                parameter: "areal_capacitance_F_m2",
                message: format!(
                    "with area_m2 = {:e} and max_voltage_V = {} must give a finite capacitance >= {MIN_CAPACITANCE_F:e} F and stored energy, got {} F/m2 (capacitance {cap:e} F, charge at max_voltage_V {q_max:e} C)",
                    c.area_m2, c.max_voltage_V, c.areal_capacitance_F_m2
                ),
            });
        }
        require(
            "payload_power_W",
            c.payload_power_W,
            c.payload_mode_power_W().is_finite(),
            "such that the payload mode power (MCU + payload + duty-averaged radio) is finite",
        )?;
        Ok(())
    }

    /// Capacitance at the reference temperature, F.
    ///
    /// At least [`MIN_CAPACITANCE_F`] (checked by `validate`).
    pub fn nominal_capacitance_F(&self) -> f64 {
        self.areal_capacitance_F_m2 * self.area_m2
    }

    /// Total load with the payload enabled (radio duty-averaged), W.
    pub fn payload_mode_power_W(&self) -> f64 {
        self.mcu_active_power_W + self.payload_power_W + self.radio_duty_cycle * self.radio_power_W
    }

    /// Temperature-derated (capacitance F, ESR ohm, leakage conductance S).
    pub fn derated(&self, chip_temperature_K: f64) -> (f64, f64, f64) {
        let dt = chip_temperature_K - self.reference_temperature_K;
        let c =
            self.nominal_capacitance_F() * (1.0 + self.capacitance_temp_coeff_1_K * dt).max(0.01);
        let r = self.esr_ohm * (1.0 + self.esr_temp_coeff_1_K * dt).max(0.0);
        let g = self.leakage_conductance_S * (dt / self.leakage_doubling_K).exp2();
        (c, r, g)
    }
}

/// Inputs, held constant over a communication step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PowerInputs {
    /// Payload and radio on (the entry model's in_band).
    pub payload_enable: bool,
    /// Chip temperature for the derating, K.
    pub chip_temperature_K: f64,
    /// Harvested power delivered at the terminals, W (>= 0).
    pub harvest_power_W: f64,
}

impl Default for PowerInputs {
    fn default() -> Self {
        PowerInputs {
            payload_enable: false,
            chip_temperature_K: 298.15,
            harvest_power_W: 0.0,
        }
    }
}

impl PowerInputs {
    /// The inputs `dt` later, extrapolated with the first derivatives of the chip temperature
    /// and the harvested power (both non-negative: geometrically, bounded, see
    /// [`aem_solver::extrapolate::positive`]); `payload_enable` is held.
    #[allow(non_snake_case)]
    pub fn extrapolated(
        &self,
        chip_temperature_rate_K_s: f64,
        harvest_power_rate_W_s: f64,
        dt: f64,
    ) -> PowerInputs {
        use aem_solver::extrapolate::positive;
        PowerInputs {
            payload_enable: self.payload_enable,
            chip_temperature_K: positive(self.chip_temperature_K, chip_temperature_rate_K_s, dt),
            harvest_power_W: positive(self.harvest_power_W, harvest_power_rate_W_s, dt),
        }
    }

    fn validate(&self) -> Result<(), PowerError> {
        if !(self.chip_temperature_K.is_finite() && self.chip_temperature_K > 0.0) {
            return Err(PowerError::InvalidInput {
                input: "chip_temperature_K",
                message: format!("must be finite and > 0, got {}", self.chip_temperature_K),
            });
        }
        if !(self.harvest_power_W.is_finite() && self.harvest_power_W >= 0.0) {
            return Err(PowerError::InvalidInput {
                input: "harvest_power_W",
                message: format!("must be finite and >= 0, got {}", self.harvest_power_W),
            });
        }
        Ok(())
    }
}

/// Electrical operating point (per state), constant-power load through the ESR.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Capacitor (open-circuit) voltage, V.
    pub capacitor_voltage_V: f64,
    /// Current out of the capacitor through the ESR to the terminals, A (negative = charging).
    pub current_A: f64,
    /// Terminal voltage v - i ESR, V.
    pub terminal_voltage_V: f64,
    /// Discriminant v^2 - 4 ESR P_net, V^2 (< 0: the load cannot be supplied).
    pub discriminant_V2: f64,
    /// Leakage current, A.
    pub leakage_current_A: f64,
}

/// The ODE system: y = [charge C, ESR loss J, leakage loss J].
#[derive(Debug, Clone)]
struct PowerSystem {
    capacitance_F: f64,
    esr_ohm: f64,
    leak_S: f64,
    min_voltage_V: f64,
    max_voltage_V: f64,
    restart_voltage_V: f64,
    allow_restart: bool,
    /// Load at the terminals (0 when browned out), W.
    load_W: f64,
    /// Harvest input, W.
    harvest_W: f64,
    alive: bool,
    /// Held at max_voltage_V by the harvester.
    float: bool,
}

impl PowerSystem {
    fn operating_point(&self, q: f64) -> OperatingPoint {
        let v = q / self.capacitance_F;
        let leak = self.leak_S * v;
        if self.float {
            // The harvester holds the capacitor: the charging current just replaces the leakage.
            let i = -leak;
            return OperatingPoint {
                capacitor_voltage_V: v,
                current_A: i,
                terminal_voltage_V: v - i * self.esr_ohm,
                discriminant_V2: v * v,
                leakage_current_A: leak,
            };
        }
        let p = self.load_W - self.harvest_W;
        let disc = v * v - 4.0 * self.esr_ohm * p;
        // Stable (high-voltage) branch; the continuous extension past disc = 0 lets the integrator step
        // over the collapse point while the root finder locates it.
        let den = v + disc.max(0.0).sqrt();
        let i = if p == 0.0 { 0.0 } else { 2.0 * p / den };
        OperatingPoint {
            capacitor_voltage_V: v,
            current_A: i,
            terminal_voltage_V: v - i * self.esr_ohm,
            discriminant_V2: disc,
            leakage_current_A: leak,
        }
    }

    /// Harvested power actually used (in float mode: what holds the voltage), W.
    fn harvest_used_W(&self, q: f64) -> f64 {
        if self.float {
            let op = self.operating_point(q);
            // load + ESR loss + leakage: P_h = load - v_t i.
            self.load_W - op.terminal_voltage_V * op.current_A
        } else {
            self.harvest_W
        }
    }
}

impl PowerSystem {
    fn derivatives(&self, y: &[f64], ydot: &mut [f64]) -> bool {
        let op = self.operating_point(y[0]);
        if !op.current_A.is_finite()
            || op.capacitor_voltage_V <= 0.0 && self.load_W > self.harvest_W
        {
            return false;
        }
        ydot[0] = if self.float {
            0.0
        } else {
            -op.current_A - op.leakage_current_A
        };
        ydot[1] = op.current_A * op.current_A * self.esr_ohm;
        ydot[2] = op.leakage_current_A * op.capacitor_voltage_V;
        true
    }

    /// The mode-switch functions of the charge, with the direction of the crossing that
    /// counts: brown-out (terminal voltage at min_voltage; the load's collapse point), the
    /// charging limit, the restart voltage.
    fn roots(&self, q: f64) -> [f64; 4] {
        let op = self.operating_point(q);
        let drawing = self.alive && self.load_W > self.harvest_W && !self.float;
        [
            if drawing {
                op.terminal_voltage_V - self.min_voltage_V
            } else {
                1.0
            },
            if drawing { op.discriminant_V2 } else { 1.0 },
            if !self.float && self.harvest_W > 0.0 {
                op.capacitor_voltage_V - self.max_voltage_V
            } else {
                -1.0
            },
            if !self.alive && self.allow_restart {
                op.capacitor_voltage_V - self.restart_voltage_V
            } else {
                -1.0
            },
        ]
    }
}

/// Directions of the root crossings that switch a mode: falling for the two brown-out
/// conditions, rising for the charging limit and the restart.
const ROOT_DIRECTIONS: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];

fn crossed(dir: f64, g0: f64, g1: f64) -> bool {
    if dir < 0.0 {
        g0 > 0.0 && g1 <= 0.0
    } else {
        g0 < 0.0 && g1 >= 0.0
    }
}

impl OneStepSystem for PowerSystem {
    fn rhs(&mut self, y: &[f64], ydot: &mut [f64]) -> bool {
        self.derivatives(y, ydot)
    }

    /// The ESR and leakage losses are quadratures of the charge.
    fn coupled_states(&self) -> usize {
        1
    }
}

/// The outputs of the power model at one time ([`PowerModel::outputs`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerOutputs {
    /// [`PowerModel::voltage_V`].
    pub voltage_V: f64,
    /// [`PowerModel::terminal_voltage_V`].
    pub terminal_voltage_V: f64,
    /// [`PowerModel::stored_energy_J`].
    pub stored_energy_J: f64,
    /// [`PowerModel::state_of_charge`].
    pub state_of_charge: f64,
    /// [`PowerModel::brownout`].
    pub brownout: bool,
    /// [`PowerModel::brownout_count`].
    pub brownout_count: u32,
    /// [`PowerModel::energy_delivered_J`].
    pub energy_delivered_J: f64,
    /// [`PowerModel::energy_harvested_J`].
    pub energy_harvested_J: f64,
    /// [`PowerModel::esr_loss_J`].
    pub esr_loss_J: f64,
    /// [`PowerModel::leakage_loss_J`].
    pub leakage_loss_J: f64,
    /// [`PowerModel::derating_energy_J`].
    pub derating_energy_J: f64,
    /// [`PowerModel::bits_transmitted`].
    pub bits_transmitted: f64,
    /// [`PowerModel::payload_on_time_s`].
    pub payload_on_time_s: f64,
    /// [`PowerModel::load_power_W`].
    pub load_power_W: f64,
    /// [`PowerModel::capacitance_F`].
    pub capacitance_F: f64,
    /// [`PowerModel::charge_C`].
    pub charge_C: f64,
    /// [`PowerModel::at_charge_limit`].
    pub at_charge_limit: bool,
    /// [`PowerModel::energy_balance_residual_J`].
    pub energy_balance_residual_J: f64,
    /// [`OperatingPoint::current_A`] of [`PowerModel::operating_point`].
    pub current_A: f64,
}

/// What happened during one [`PowerModel::advance_to`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PowerOutcome {
    /// The time reached, s.
    pub time_s: f64,
    /// A brown-out happened inside this step.
    pub brownout_in_step: bool,
    /// A restart happened inside this step.
    pub restart_in_step: bool,
}

/// The full model state, for FMU get/set state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PowerSnapshot {
    pub time_s: f64,
    /// [charge C, ESR loss J, leakage loss J].
    pub states: Vec<f64>,
    pub inputs: PowerInputs,
    pub alive: bool,
    pub float: bool,
    pub brownout_time_s: f64,
    pub brownout_count: u32,
    pub energy_delivered_J: f64,
    pub energy_harvested_J: f64,
    pub derating_energy_J: f64,
    pub bits_transmitted: f64,
    pub payload_on_time_s: f64,
    /// A brown-out / restart caused by the last set_inputs, not yet reported by advance_to.
    pub pending_brownout: bool,
    pub pending_restart: bool,
    /// The integrator's next step size, s (0: estimate it).
    #[serde(default)]
    pub next_step_s: f64,
}

/// Supercapacitor + loads model. See the crate README.
pub struct PowerModel {
    /// The internal-step budget of one advance_to ([`MAX_STEPS_PER_CALL`]).
    max_steps_per_call: u64,
    config: PowerConfig,
    inputs: PowerInputs,
    sys: PowerSystem,
    solver: Ros3,
    time_s: f64,
    /// [charge C, ESR loss J, leakage loss J] and its rate with the current modes.
    y: [f64; 3],
    f: [f64; 3],
    brownout_time_s: f64,
    brownout_count: u32,
    energy_delivered_J: f64,
    energy_harvested_J: f64,
    derating_energy_J: f64,
    bits_transmitted: f64,
    payload_on_time_s: f64,
    initial_energy_J: f64,
    pending_brownout: bool,
    pending_restart: bool,
}

/// The most internal steps one [`PowerModel::advance_to`] takes: 60 times what the default
/// configuration needs for a whole 600 s mission in one call (about 1 700 steps; 1e15 s to the
/// empty capacitor takes 6 400). Past it the call fails with [`PowerError::Budget`] and changes
/// nothing: every call returns after bounded work (a step of the 3-state system is cheap).
pub const MAX_STEPS_PER_CALL: u64 = 100_000;

/// The loosest absolute tolerance on the charge, C: 1e-9 is 5 ppm of the default capacitor's
/// charge; looser ones let the integrated charge chatter across the charging limit (each
/// crossing a mode switch and a restart at a tiny step), so that a 1 ms step needed more than
/// 20 000 internal steps at 1e-6 C and never ended at 1e12 C.
pub const MAX_ATOL_CHARGE_C: f64 = 1e-9;

/// Model Exchange: the number of continuous states ([`PowerModel::me_states`]).
pub const ME_STATES: usize = 6;
/// Model Exchange: the number of event indicators ([`PowerModel::me_event_indicators`]).
pub const ME_INDICATORS: usize = 5;

/// Maximum number of mode switches (brown-out, float, restart) inside one advance_to.
pub const MAX_EVENTS_PER_STEP: usize = 1000;

impl PowerModel {
    /// Builds the model at t = 0, charged to `initial_voltage_V`, payload off, at the reference
    /// temperature, no harvesting.
    pub fn new(config: PowerConfig) -> Result<Self, PowerError> {
        config.validate()?;
        let inputs = PowerInputs {
            chip_temperature_K: config.reference_temperature_K,
            ..PowerInputs::default()
        };
        let (c, r, g) = config.derated(inputs.chip_temperature_K);
        let sys = PowerSystem {
            capacitance_F: c,
            esr_ohm: r,
            leak_S: g,
            min_voltage_V: config.min_voltage_V,
            max_voltage_V: config.max_voltage_V,
            restart_voltage_V: config.restart_voltage_V,
            allow_restart: config.allow_restart,
            load_W: 0.0,
            harvest_W: 0.0,
            alive: true,
            float: false,
        };
        let q0 = c * config.initial_voltage_V;
        let mut opts = Ros3Options::new(3, config.rtol, config.atol_energy_J);
        opts.atol[0] = config.atol_charge_C;
        let solver = Ros3::new(3, opts).map_err(|e| PowerError::Domain(e.to_string()))?;
        let mut m = PowerModel {
            initial_energy_J: 0.5 * q0 * q0 / c,
            config,
            inputs,
            sys,
            solver,
            time_s: 0.0,
            y: [q0, 0.0, 0.0],
            f: [0.0; 3],
            brownout_time_s: 0.0,
            brownout_count: 0,
            energy_delivered_J: 0.0,
            energy_harvested_J: 0.0,
            derating_energy_J: 0.0,
            bits_transmitted: 0.0,
            payload_on_time_s: 0.0,
            pending_brownout: false,
            pending_restart: false,
            max_steps_per_call: MAX_STEPS_PER_CALL,
        };
        let (b, _) = m.apply_modes(0.0);
        m.pending_brownout = b;
        m.update_rate()?;
        Ok(m)
    }

    /// f(y) for the current modes and inputs.
    fn update_rate(&mut self) -> Result<(), PowerError> {
        if self.sys.derivatives(&self.y, &mut self.f) {
            Ok(())
        } else {
            Err(PowerError::Domain(format!(
                "charge {} C, voltage {} V",
                self.y[0],
                self.y[0] / self.sys.capacitance_F
            )))
        }
    }

    fn load_power_for(&self, alive: bool) -> f64 {
        if !alive {
            0.0
        } else if self.inputs.payload_enable {
            self.config.payload_mode_power_W()
        } else {
            self.config.mcu_sleep_power_W
        }
    }

    /// Re-derives the system's loads and modes from the inputs and the current state; switches
    /// to brown-out / restart / float mode where the current state demands it. Returns whether a
    /// brown-out (first element) or restart (second) happened.
    fn apply_modes(&mut self, t: f64) -> (bool, bool) {
        let q = self.y[0];
        let mut browned = false;
        let mut restarted = false;
        let alive = self.sys.alive;
        let harvest = self.inputs.harvest_power_W;
        {
            let load = self.load_power_for(alive);
            let s = &mut self.sys;
            s.load_W = load;
            s.harvest_W = harvest;
        }
        // Restart if allowed and charged enough.
        if !alive && self.config.allow_restart {
            let v = q / self.sys.capacitance_F;
            if v >= self.config.restart_voltage_V * (1.0 - 1e-9) {
                let load = self.load_power_for(true);
                let s = &mut self.sys;
                s.alive = true;
                s.load_W = load;
                restarted = true;
            }
        }
        // Float at the charging limit if the harvester can hold it.
        {
            let s = &mut self.sys;
            let v = q / s.capacitance_F;
            s.float = false;
            if harvest > 0.0 && v >= s.max_voltage_V * (1.0 - 1e-9) {
                s.float = true;
                if s.harvest_used_W(q) > harvest {
                    s.float = false;
                }
            }
        }
        // Brown-out if the load cannot be supplied from here.
        let s = &self.sys;
        if s.alive && !s.float && s.load_W > s.harvest_W {
            let op = s.operating_point(q);
            if op.discriminant_V2 < 0.0 || op.terminal_voltage_V < s.min_voltage_V {
                self.brown_out(t);
                browned = true;
            }
        }
        (browned, restarted)
    }

    fn brown_out(&mut self, t: f64) {
        let s = &mut self.sys;
        s.alive = false;
        s.load_W = 0.0;
        if self.brownout_count == 0 {
            self.brownout_time_s = t;
        }
        self.brownout_count += 1;
    }

    /// Sets the inputs for the next step (held until the next call; the one-step integrator
    /// carries its step size across the change). A capacitance change (derating)
    /// conserves the charge; the resulting change of stored energy is booked in
    /// [`PowerModel::derating_energy_J`].
    pub fn set_inputs(&mut self, inputs: PowerInputs) -> Result<(), PowerError> {
        inputs.validate()?;
        if inputs == self.inputs {
            return Ok(());
        }
        let q = self.y[0];
        let (c, r, g) = self.config.derated(inputs.chip_temperature_K);
        let c_old = self.sys.capacitance_F;
        self.derating_energy_J += 0.5 * q * q * (1.0 / c - 1.0 / c_old);
        {
            let s = &mut self.sys;
            s.capacitance_F = c;
            s.esr_ohm = r;
            s.leak_S = g;
        }
        self.inputs = inputs;
        let (b, r) = self.apply_modes(self.time_s);
        self.pending_brownout |= b;
        self.pending_restart |= r;
        self.update_rate()
    }

    fn accumulate(&mut self, dt: f64, q_start: f64) {
        let s = &self.sys;
        self.energy_delivered_J += s.load_W * dt;
        // Harvest used is constant over a segment: in float mode the state is constant.
        self.energy_harvested_J += s.harvest_used_W(q_start) * dt;
        if s.alive && self.inputs.payload_enable {
            self.payload_on_time_s += dt;
            self.bits_transmitted +=
                self.config.data_rate_bit_s * self.config.radio_duty_cycle * dt;
        }
    }

    /// Sets the internal-step budget of each advance_to (default [`MAX_STEPS_PER_CALL`]; at
    /// least 1).
    pub fn set_max_steps_per_call(&mut self, steps: u64) {
        self.max_steps_per_call = steps.max(1);
    }

    /// Integrates to `t_s` with the inputs held, locating brown-out, restart and the charging
    /// limit inside the internal steps (bisection on the step's cubic Hermite interpolant; the
    /// state there is interpolated and the integration goes on from it in the new mode).
    /// At most [`MAX_STEPS_PER_CALL`] internal steps ([`PowerError::Budget`] past them). On an
    /// error the model is as it was before the call.
    pub fn advance_to(&mut self, t_s: f64) -> Result<PowerOutcome, PowerError> {
        all_or_nothing(self, Self::snapshot, Self::restore, |m| m.integrate_to(t_s))
    }

    fn integrate_to(&mut self, t_s: f64) -> Result<PowerOutcome, PowerError> {
        let t_now = self.time_s;
        if !t_s.is_finite() || t_s < t_now {
            return Err(PowerError::TimeBackwards {
                requested_s: t_s,
                current_s: t_now,
            });
        }
        let mut out = PowerOutcome {
            time_s: t_now,
            brownout_in_step: false,
            restart_in_step: false,
        };
        if t_s == t_now {
            return Ok(out);
        }
        out.brownout_in_step = std::mem::take(&mut self.pending_brownout);
        out.restart_in_step = std::mem::take(&mut self.pending_restart);
        let mut events = 0;
        let mut budget = StepBudget::new(t_now, t_s, self.max_steps_per_call);
        while self.time_s < t_s {
            budget.charge(self.time_s, self.solver.next_step())?;
            let (t0, y0, f0) = (self.time_s, self.y, self.f);
            let g0 = self.sys.roots(y0[0]);
            self.solver.step(
                &mut self.sys,
                &mut self.time_s,
                &mut self.y,
                &mut self.f,
                t_s,
            )?;
            let t1 = self.time_s;
            let g1 = self.sys.roots(self.y[0]);
            let hit: Vec<usize> = (0..4)
                .filter(|&i| crossed(ROOT_DIRECTIONS[i], g0[i], g1[i]))
                .collect();
            if hit.is_empty() {
                self.accumulate(t1 - t0, y0[0]);
                continue;
            }
            // The earliest crossing: bisection on the interpolated charge.
            let (y1, f1) = (self.y, self.f);
            let at = |t: f64, k: usize| hermite(t0, t1, y0[k], y1[k], f0[k], f1[k], t).0;
            let mut t_event = t1;
            let mut first = Vec::new();
            for &i in &hit {
                let b = first_time(t0, t1, |t| {
                    crossed(ROOT_DIRECTIONS[i], g0[i], self.sys.roots(at(t, 0))[i])
                });
                if b < t_event {
                    t_event = b;
                    first.clear();
                }
                if b == t_event {
                    first.push(i);
                }
            }
            events += 1;
            if events > MAX_EVENTS_PER_STEP {
                return Err(PowerError::TooManyEvents(MAX_EVENTS_PER_STEP));
            }
            if t_event < t1 {
                self.time_s = t_event;
                for k in 0..3 {
                    self.y[k] = at(t_event, k);
                }
            }
            self.accumulate(self.time_s - t0, y0[0]);
            if first.iter().any(|&i| i <= 1) {
                self.brown_out(self.time_s);
                out.brownout_in_step = true;
            }
            let (b, r) = self.apply_modes(self.time_s);
            out.brownout_in_step |= b;
            out.restart_in_step |= r;
            self.update_rate()?;
        }
        out.time_s = self.time_s;
        Ok(out)
    }

    // ----- Model Exchange -----
    //
    // The master integrates the continuous states with its own solver: the charge and the two
    // loss quadratures of the ODE system (the same right-hand side, `PowerSystem::derivatives`,
    // that Ros3 integrates in `advance_to`), and the three integrals `advance_to` books per
    // step (energy delivered, energy harvested, payload-on time). The modes (alive, float)
    // switch only in `me_event`, at the events the master finds from `me_event_indicators`.

    /// Model Exchange: the continuous states, [`ME_STATES`] of them: charge C, ESR loss J,
    /// leakage loss J, energy delivered J, energy harvested J, payload-on time s.
    pub fn me_states(&self) -> [f64; ME_STATES] {
        [
            self.y[0],
            self.y[1],
            self.y[2],
            self.energy_delivered_J,
            self.energy_harvested_J,
            self.payload_on_time_s,
        ]
    }

    /// Model Exchange: time and inputs from the master, applied without a mode switch (the
    /// capacitance, ESR and leakage follow the chip temperature, the load the payload switch;
    /// brown-out, restart and the charging limit wait for [`PowerModel::me_event`]). A change
    /// of the capacitance books its derating energy at the present charge, as
    /// [`PowerModel::set_inputs`] does at a communication point; the master evaluates at trial
    /// points too, so with a chip temperature that changes the booking follows the master's
    /// evaluations (constant temperature: none, exactly as in Co-Simulation).
    pub fn me_set_time_and_inputs(
        &mut self,
        t_s: f64,
        inputs: PowerInputs,
    ) -> Result<(), PowerError> {
        inputs.validate()?;
        if !t_s.is_finite() {
            return Err(PowerError::Domain(format!("time {t_s} s is not finite")));
        }
        self.time_s = t_s;
        if inputs != self.inputs {
            let (c, r, g) = self.config.derated(inputs.chip_temperature_K);
            // the derating at constant charge, booked as `set_inputs` books it
            let q = self.y[0];
            self.derating_energy_J += 0.5 * q * q * (1.0 / c - 1.0 / self.sys.capacitance_F);
            self.inputs = inputs;
            let load = self.load_power_for(self.sys.alive);
            let s = &mut self.sys;
            s.capacitance_F = c;
            s.esr_ohm = r;
            s.leak_S = g;
            s.harvest_W = inputs.harvest_power_W;
            s.load_W = load;
        }
        Ok(())
    }

    /// Model Exchange: the states from the master (see [`PowerModel::me_states`]). Refused,
    /// with the model unchanged, when one is not finite, an integral is negative, or the
    /// right-hand side is not defined there (a discharged capacitor under load).
    pub fn me_set_states(&mut self, x: &[f64]) -> Result<(), PowerError> {
        if x.len() != ME_STATES {
            return Err(PowerError::Domain(format!(
                "{} states given, the model has {ME_STATES}",
                x.len()
            )));
        }
        const NAMES: [&str; ME_STATES] = [
            "charge_C",
            "esr_loss_J",
            "leakage_loss_J",
            "energy_delivered_J",
            "energy_harvested_J",
            "payload_on_time_s",
        ];
        for (i, (v, name)) in x.iter().zip(NAMES).enumerate() {
            if !v.is_finite() || (i > 0 && *v < 0.0) {
                return Err(PowerError::Domain(format!(
                    "state {name} = {v} must be finite{}",
                    if i > 0 { " and >= 0" } else { "" }
                )));
            }
        }
        let mut f = [0.0; 3];
        if !self.sys.derivatives(&x[..3], &mut f) {
            return Err(PowerError::Domain(format!(
                "state charge_C = {} C (voltage {} V) cannot supply the load of {} W",
                x[0],
                x[0] / self.sys.capacitance_F,
                self.sys.load_W
            )));
        }
        self.y.copy_from_slice(&x[..3]);
        self.f = f;
        self.energy_delivered_J = x[3];
        self.energy_harvested_J = x[4];
        self.payload_on_time_s = x[5];
        self.bits_transmitted =
            self.config.data_rate_bit_s * self.config.radio_duty_cycle * self.payload_on_time_s;
        Ok(())
    }

    /// Model Exchange: d/dt of [`PowerModel::me_states`] at the current time, states, inputs
    /// and modes: the ODE system's right-hand side (the one `advance_to` integrates), then the
    /// load, the harvest used and the payload-on indicator (the rates `advance_to` books).
    pub fn me_derivatives(&self) -> Result<[f64; ME_STATES], PowerError> {
        let mut f = [0.0; 3];
        if !self.sys.derivatives(&self.y, &mut f) {
            return Err(PowerError::Domain(format!(
                "charge {} C, voltage {} V",
                self.y[0],
                self.y[0] / self.sys.capacitance_F
            )));
        }
        let s = &self.sys;
        let payload_on = s.alive && self.inputs.payload_enable;
        Ok([
            f[0],
            f[1],
            f[2],
            s.load_W,
            s.harvest_used_W(self.y[0]),
            if payload_on { 1.0 } else { 0.0 },
        ])
    }

    /// Model Exchange: the event indicators, [`ME_INDICATORS`] of them, each switching a mode
    /// when it changes sign: the brown-out (terminal voltage - min_voltage, V), the load's
    /// collapse (the discriminant, V^2), the charging limit (voltage - max_voltage, V), the
    /// restart (voltage - restart_voltage, V), and the end of float (harvest - the power
    /// that holds max_voltage, W). An indicator that cannot act in the present mode is a
    /// constant on its quiet side (+1 or -1).
    pub fn me_event_indicators(&self) -> [f64; ME_INDICATORS] {
        let q = self.y[0];
        let g = self.sys.roots(q);
        let s = &self.sys;
        let holds = if s.float {
            s.harvest_W - s.harvest_used_W(q)
        } else {
            1.0
        };
        [g[0], g[1], g[2], g[3], holds]
    }

    /// Model Exchange, Event Mode: the mode switches the current state and inputs demand
    /// (brown-out at or past an indicator's zero, restart, float), as `advance_to` applies
    /// them at a located root. Returns (brown-out, restart) happened.
    pub fn me_event(&mut self) -> Result<(bool, bool), PowerError> {
        let t = self.time_s;
        let g = self.sys.roots(self.y[0]);
        let s = &self.sys;
        let drawing = s.alive && s.load_W > s.harvest_W && !s.float;
        let mut browned = false;
        if drawing && (g[0] <= 0.0 || g[1] <= 0.0) {
            self.brown_out(t);
            browned = true;
        }
        let (b, r) = self.apply_modes(t);
        self.update_rate()?;
        Ok((browned || b, r))
    }

    /// The full model state: with the one-step integrator (time, states, next step size),
    /// continuing and restoring follow the same path.
    pub fn snapshot(&self) -> PowerSnapshot {
        let s = &self.sys;
        PowerSnapshot {
            time_s: self.time_s,
            states: self.y.to_vec(),
            inputs: self.inputs,
            alive: s.alive,
            float: s.float,
            brownout_time_s: self.brownout_time_s,
            brownout_count: self.brownout_count,
            energy_delivered_J: self.energy_delivered_J,
            energy_harvested_J: self.energy_harvested_J,
            derating_energy_J: self.derating_energy_J,
            bits_transmitted: self.bits_transmitted,
            payload_on_time_s: self.payload_on_time_s,
            pending_brownout: self.pending_brownout,
            pending_restart: self.pending_restart,
            next_step_s: self.solver.next_step(),
        }
    }

    /// Restores a state taken with [`PowerModel::snapshot`] (of a model with the same config).
    pub fn restore(&mut self, snap: &PowerSnapshot) -> Result<(), PowerError> {
        if snap.states.len() != 3 {
            return Err(PowerError::Restore(format!(
                "snapshot has {} states, expected 3",
                snap.states.len()
            )));
        }
        if !snap.time_s.is_finite()
            || snap.states.iter().any(|v| !v.is_finite())
            || !(snap.next_step_s.is_finite() && snap.next_step_s >= 0.0)
        {
            return Err(PowerError::Restore(
                "snapshot time, state or step size is not finite".into(),
            ));
        }
        snap.inputs.validate()?;
        let (c, r, g) = self.config.derated(snap.inputs.chip_temperature_K);
        let mut sys = self.sys.clone();
        let mut f = [0.0; 3];
        {
            let s = &mut sys;
            s.capacitance_F = c;
            s.esr_ohm = r;
            s.leak_S = g;
            s.alive = snap.alive;
            s.float = snap.float;
            s.load_W = 0.0;
            s.harvest_W = snap.inputs.harvest_power_W;
        }
        // The load follows the restored inputs (payload_enable) and aliveness.
        let inputs_before = std::mem::replace(&mut self.inputs, snap.inputs);
        sys.load_W = self.load_power_for(snap.alive);
        if !sys.derivatives(&snap.states, &mut f) {
            self.inputs = inputs_before;
            return Err(PowerError::Restore(format!(
                "snapshot charge {} C is outside the model's domain",
                snap.states[0]
            )));
        }
        self.sys = sys;
        self.time_s = snap.time_s;
        self.y.copy_from_slice(&snap.states);
        self.f = f;
        self.solver.set_next_step(snap.next_step_s);
        self.brownout_time_s = snap.brownout_time_s;
        self.brownout_count = snap.brownout_count;
        self.energy_delivered_J = snap.energy_delivered_J;
        self.energy_harvested_J = snap.energy_harvested_J;
        self.derating_energy_J = snap.derating_energy_J;
        self.bits_transmitted = snap.bits_transmitted;
        self.payload_on_time_s = snap.payload_on_time_s;
        self.pending_brownout = snap.pending_brownout;
        self.pending_restart = snap.pending_restart;
        Ok(())
    }

    // ----- outputs -----

    pub fn config(&self) -> &PowerConfig {
        &self.config
    }
    pub fn inputs(&self) -> &PowerInputs {
        &self.inputs
    }
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// Electrical operating point of the current state.
    pub fn operating_point(&self) -> OperatingPoint {
        self.sys.operating_point(self.y[0])
    }
    /// Capacitor (open-circuit) voltage, V.
    pub fn voltage_V(&self) -> f64 {
        self.y[0] / self.sys.capacitance_F
    }
    /// Terminal voltage seen by the electronics, V.
    pub fn terminal_voltage_V(&self) -> f64 {
        self.operating_point().terminal_voltage_V
    }
    /// Charge, C.
    pub fn charge_C(&self) -> f64 {
        self.y[0]
    }
    /// Derated capacitance in use, F.
    pub fn capacitance_F(&self) -> f64 {
        self.sys.capacitance_F
    }
    /// Stored energy 1/2 C v^2, J.
    pub fn stored_energy_J(&self) -> f64 {
        let q = self.y[0];
        0.5 * q * q / self.sys.capacitance_F
    }
    /// Usable-energy fraction (v^2 - Vmin^2) / (V0^2 - Vmin^2), clamped to [0, 1].
    pub fn state_of_charge(&self) -> f64 {
        let v = self.voltage_V();
        let (v0, vmin) = (self.config.initial_voltage_V, self.config.min_voltage_V);
        ((v * v - vmin * vmin) / (v0 * v0 - vmin * vmin)).clamp(0.0, 1.0)
    }
    /// The chip is browned out now (loads off).
    pub fn brownout(&self) -> bool {
        !self.sys.alive
    }
    /// Time of the first brown-out, s; 0 if none yet (see [`PowerModel::brownout_count`]).
    pub fn brownout_time_s(&self) -> f64 {
        self.brownout_time_s
    }
    /// Number of brown-outs so far.
    pub fn brownout_count(&self) -> u32 {
        self.brownout_count
    }
    /// The harvester holds the capacitor at max_voltage_V.
    pub fn at_charge_limit(&self) -> bool {
        self.sys.float
    }
    /// Present load power at the terminals, W.
    pub fn load_power_W(&self) -> f64 {
        self.sys.load_W
    }
    /// Energy delivered to the loads, J.
    pub fn energy_delivered_J(&self) -> f64 {
        self.energy_delivered_J
    }
    /// Harvested energy taken in at the terminals, J.
    pub fn energy_harvested_J(&self) -> f64 {
        self.energy_harvested_J
    }
    /// Energy dissipated in the ESR, J.
    pub fn esr_loss_J(&self) -> f64 {
        self.y[1]
    }
    /// Energy lost to leakage, J.
    pub fn leakage_loss_J(&self) -> f64 {
        self.y[2]
    }
    /// Change of stored energy caused by capacitance derating at constant charge, J.
    pub fn derating_energy_J(&self) -> f64 {
        self.derating_energy_J
    }
    /// Bits sent: data rate x duty cycle x payload-on time while alive.
    pub fn bits_transmitted(&self) -> f64 {
        self.bits_transmitted
    }
    /// Time with the payload enabled and the chip alive, s.
    pub fn payload_on_time_s(&self) -> f64 {
        self.payload_on_time_s
    }
    /// (initial stored + harvested + derating) - (stored + delivered + ESR + leakage), J.
    pub fn energy_balance_residual_J(&self) -> f64 {
        self.initial_energy_J + self.energy_harvested_J + self.derating_energy_J
            - self.stored_energy_J()
            - self.energy_delivered_J
            - self.esr_loss_J()
            - self.leakage_loss_J()
    }
    /// Every output at the current time.
    pub fn outputs(&self) -> PowerOutputs {
        let op = self.operating_point();
        PowerOutputs {
            voltage_V: self.voltage_V(),
            terminal_voltage_V: op.terminal_voltage_V,
            stored_energy_J: self.stored_energy_J(),
            state_of_charge: self.state_of_charge(),
            brownout: self.brownout(),
            brownout_count: self.brownout_count(),
            energy_delivered_J: self.energy_delivered_J(),
            energy_harvested_J: self.energy_harvested_J(),
            esr_loss_J: self.esr_loss_J(),
            leakage_loss_J: self.leakage_loss_J(),
            derating_energy_J: self.derating_energy_J(),
            bits_transmitted: self.bits_transmitted(),
            payload_on_time_s: self.payload_on_time_s(),
            load_power_W: self.load_power_W(),
            capacitance_F: self.capacitance_F(),
            charge_C: self.charge_C(),
            at_charge_limit: self.at_charge_limit(),
            energy_balance_residual_J: self.energy_balance_residual_J(),
            current_A: op.current_A,
        }
    }
    /// Cumulative integrator statistics.
    pub fn solver_stats(&self) -> Ros3Stats {
        self.solver.stats()
    }
}

#[cfg(test)]
mod tests;
