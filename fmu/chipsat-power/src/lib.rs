//! `ChipSatPower`: FMI 2.0 Co-Simulation FMU of the ChipSat energy store
//! (micro-supercapacitor with ESR and leakage) and its loads, a thin wrapper
//! of [`aem_power`] on the `aem-fmu` layer.
//!
//! Brown-out is located inside a step by the physics (a root on the step's
//! interpolant),
//! logged in category `logEvents`; the simulation continues with every load
//! off (`fmi2OK`). See `README.md` in this crate.
//!
//! It is a Model Exchange FMU too ([`aem_fmu::ModelExchange`] on [`Sim`]): six continuous
//! states (the charge, the ESR and leakage losses, the energy delivered and harvested, the
//! payload-on time) with the right-hand side the Co-Simulation integrator uses, five event
//! indicators (brown-out, load collapse, charging limit, restart, end of float) and the mode
//! switches in Event Mode.

use std::sync::LazyLock;

use aem_fmu::{
    BaseUnit, DefaultExperiment, Logger, ModelError, ModelInfo, OneStep, OneStepPhysics, Setup,
    StepOutcome, UnitDef, Values,
};
use aem_power::{PowerConfig, PowerError, PowerInputs, PowerModel, PowerOutputs, PowerSnapshot};
use serde::{Deserialize, Serialize};

const ONE: BaseUnit = BaseUnit::ONE;

static UNITS: &[UnitDef] = &[
    UnitDef::new("1", ONE),
    UnitDef::new("s", BaseUnit { s: 1, ..ONE }),
    UnitDef::new("K", BaseUnit { k: 1, ..ONE }).display(&[aem_fmu::DEG_C]),
    UnitDef::new("1/K", BaseUnit { k: -1, ..ONE }),
    UnitDef::new("m2", BaseUnit { m: 2, ..ONE }),
    UnitDef::new(
        "F",
        BaseUnit {
            kg: -1,
            m: -2,
            s: 4,
            a: 2,
            ..ONE
        },
    ),
    UnitDef::new(
        "F/m2",
        BaseUnit {
            kg: -1,
            m: -4,
            s: 4,
            a: 2,
            ..ONE
        },
    ),
    UnitDef::new(
        "V",
        BaseUnit {
            kg: 1,
            m: 2,
            s: -3,
            a: -1,
            ..ONE
        },
    ),
    UnitDef::new("A", BaseUnit { a: 1, ..ONE }),
    UnitDef::new("C", BaseUnit { s: 1, a: 1, ..ONE }),
    UnitDef::new(
        "Ohm",
        BaseUnit {
            kg: 1,
            m: 2,
            s: -3,
            a: -2,
            ..ONE
        },
    ),
    UnitDef::new(
        "S",
        BaseUnit {
            kg: -1,
            m: -2,
            s: 3,
            a: 2,
            ..ONE
        },
    ),
    UnitDef::new(
        "W",
        BaseUnit {
            kg: 1,
            m: 2,
            s: -3,
            ..ONE
        },
    ),
    UnitDef::new(
        "J",
        BaseUnit {
            kg: 1,
            m: 2,
            s: -2,
            ..ONE
        },
    ),
    UnitDef::new(
        "V2",
        BaseUnit {
            kg: 2,
            m: 4,
            s: -6,
            a: -2,
            ..ONE
        },
    ),
    UnitDef::new("bit", ONE),
    UnitDef::new("bit/s", BaseUnit { s: -1, ..ONE }),
];

/// `ModelStructure` dependencies (checked by perturbing every known in `tests/interop.rs`).
mod deps {
    use super::vr::*;
    /// The store: capacitance (derated by the chip temperature) and its initial voltage.
    pub const STORE: &[u32] = &[
        CHIP_TEMPERATURE,
        AREAL_CAPACITANCE,
        AREA,
        INITIAL_VOLTAGE,
        MIN_VOLTAGE,
        REFERENCE_TEMPERATURE,
        CAPACITANCE_TEMP_COEFF,
    ];
    /// Everything that sets the initial operating point: the store, the loads and the ESR.
    pub const OPERATING_POINT: &[u32] = &[
        PAYLOAD_ENABLE,
        CHIP_TEMPERATURE,
        HARVEST_POWER,
        AREAL_CAPACITANCE,
        AREA,
        INITIAL_VOLTAGE,
        MIN_VOLTAGE,
        MAX_VOLTAGE,
        ESR,
        LEAKAGE_CONDUCTANCE,
        MCU_SLEEP_POWER,
        MCU_ACTIVE_POWER,
        RADIO_POWER,
        RADIO_DUTY_CYCLE,
        PAYLOAD_POWER,
        ALLOW_RESTART,
        RESTART_VOLTAGE,
        REFERENCE_TEMPERATURE,
        CAPACITANCE_TEMP_COEFF,
        ESR_TEMP_COEFF,
        LEAKAGE_DOUBLING,
    ];
    pub const NONE: &[u32] = &[];
    /// Model Exchange: what an output that follows the charge depends on at once (the inputs
    /// and the charge state).
    pub const INPUTS_AND_CHARGE: &[u32] =
        &[PAYLOAD_ENABLE, CHIP_TEMPERATURE, HARVEST_POWER, CHARGE];
    /// The store's voltage and energy: the charge and the derated capacitance (and so the
    /// leakage, with the temperature's doubling).
    pub const CHARGE_AT_TEMPERATURE: &[u32] = &[CHIP_TEMPERATURE, CHARGE];
    /// The derated capacitance.
    pub const DERATING: &[u32] = &[CHIP_TEMPERATURE];
    /// The load switched by the payload input.
    pub const LOAD: &[u32] = &[PAYLOAD_ENABLE];
    /// The energy balance: every continuous state and the derating of the stored energy (the
    /// loads and the harvest enter through the energy accumulators only).
    pub const BALANCE: &[u32] = &[
        CHIP_TEMPERATURE,
        ENERGY_DELIVERED,
        ENERGY_HARVESTED,
        ESR_LOSS,
        LEAKAGE_LOSS,
        PAYLOAD_ON_TIME,
        CHARGE,
    ];
}

/// Model Exchange: the time derivatives of the continuous states (the derivative variables).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    pub charge_A: f64,
    pub esr_loss_W: f64,
    pub leakage_loss_W: f64,
    pub energy_delivered_W: f64,
    pub energy_harvested_W: f64,
    pub payload_on_time: f64,
}

/// Model Exchange: the event indicators (see `PowerModel::me_event_indicators`).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indicators {
    pub brownout_margin_V: f64,
    pub collapse_margin_V2: f64,
    pub charge_limit_margin_V: f64,
    pub restart_margin_V: f64,
    pub float_margin_W: f64,
}

/// What the FMU records besides the physics outputs.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// FMU time of the first brown-out, 0 while there was none, s.
    pub brownout_time_s: f64,
}

// The binding: each physics field and its FMU variable, once. Start values are
// `PowerInputs::default()` and `PowerConfig::default()`.
aem_fmu::bind! {
    inputs inputs: PowerInputs = { PowerInputs::default() } {
        payload_enable => payload_enable = 1:
            .describe("Payload and radio on (ChipSatEntry.in_band)"),
        chip_temperature_K => chip_temperature = 2: .unit("K").min(0.0).declared_type("Temperature")
            .describe("Chip temperature for the derating (> 0; ChipSatThermal.chip_temperature)"),
        harvest_power_W => harvest_power = 3: .unit("W").min(0.0)
            .describe("Harvested power delivered at the terminals"),
    }
    parameters config: PowerConfig = { PowerConfig::default() } {
        areal_capacitance_F_m2 => areal_capacitance = 10: .unit("F/m2").min(0.0)
            .describe("Areal capacitance of the micro-supercapacitor (> 0; 80.5 uF/cm2)"),
        area_m2 => area = 11: .unit("m2").min(0.0)
            .describe("Electrode area (> 0)"),
        initial_voltage_V => initial_voltage = 12: .unit("V").min(0.0)
            .describe("Initial capacitor voltage (> min_voltage, <= max_voltage)"),
        min_voltage_V => min_voltage = 13: .unit("V").min(0.0)
            .describe("Brown-out voltage at the terminals (> 0)"),
        max_voltage_V => max_voltage = 14: .unit("V").min(0.0)
            .describe("Charging limit of the harvester (>= initial_voltage)"),
        esr_ohm => esr = 15: .unit("Ohm").min(0.0)
            .describe("Equivalent series resistance at reference_temperature"),
        leakage_conductance_S => leakage_conductance = 16: .unit("S").min(0.0)
            .describe("Parallel leakage conductance at reference_temperature (0 = none)"),
        mcu_sleep_power_W => mcu_sleep_power = 17: .unit("W").min(0.0)
            .describe("MCU power with the payload disabled"),
        mcu_active_power_W => mcu_active_power = 18: .unit("W").min(0.0)
            .describe("MCU power with the payload enabled"),
        radio_power_W => radio_power = 19: .unit("W").min(0.0)
            .describe("Radio transmit power"),
        radio_duty_cycle => radio_duty_cycle = 20: .unit("1").range(0.0, 1.0)
            .describe("Fraction of the payload-enabled time the radio transmits (averaged)"),
        payload_power_W => payload_power = 21: .unit("W").min(0.0)
            .describe("Science payload power (payload enabled)"),
        data_rate_bit_s => data_rate = 22: .unit("bit/s").min(0.0)
            .describe("Radio data rate while transmitting"),
        allow_restart => allow_restart = 23:
            .describe("After a brown-out, restart when harvesting recharges to restart_voltage"),
        restart_voltage_V => restart_voltage = 24: .unit("V").min(0.0)
            .describe("Restart voltage (> min_voltage, <= max_voltage)"),
        reference_temperature_K => reference_temperature = 25: .unit("K").min(0.0).declared_type("Temperature")
            .describe("Temperature at which the derating is neutral (> 0)"),
        capacitance_temp_coeff_1_K => capacitance_temp_coeff = 26: .unit("1/K")
            .describe("C = C0 (1 + a (T - T_ref)), floored at 1 % of C0"),
        esr_temp_coeff_1_K => esr_temp_coeff = 27: .unit("1/K")
            .describe("ESR = ESR0 (1 + b (T - T_ref)), floored at 0"),
        leakage_doubling_K => leakage_doubling = 28: .unit("K").min(0.0)
            .describe("Leakage doubles every this many kelvin (> 0)"),
        rtol => rtol = 29: .unit("1").range(1e-12, 0.1)
            .describe("Integrator relative tolerance, in [1e-12, 0.1)"),
        atol_charge_C => atol_charge = 30: .unit("C").range(0.0, 1e-9)
            .describe("Integrator absolute tolerance on the charge, in (0, 1e-9]"),
        atol_energy_J => atol_energy = 31: .unit("J").min(0.0)
            .describe("Integrator absolute tolerance on the loss accumulators (> 0)"),
    }
    outputs outputs: PowerOutputs {
        voltage_V => voltage = 40: .unit("V").initial_deps(deps::OPERATING_POINT).output_deps(deps::CHARGE_AT_TEMPERATURE)
            .describe("Capacitor (open-circuit) voltage"),
        terminal_voltage_V => terminal_voltage = 41: .unit("V").initial_deps(deps::OPERATING_POINT).output_deps(deps::INPUTS_AND_CHARGE)
            .describe("Terminal voltage seen by the electronics"),
        stored_energy_J => stored_energy = 42: .unit("J").initial_deps(deps::OPERATING_POINT).output_deps(deps::CHARGE_AT_TEMPERATURE)
            .describe("Stored energy 1/2 C v^2"),
        state_of_charge => state_of_charge = 43: .unit("1").initial_deps(deps::OPERATING_POINT).output_deps(deps::CHARGE_AT_TEMPERATURE)
            .describe("(v^2 - min_voltage^2) / (initial_voltage^2 - min_voltage^2), clamped to [0, 1]"),
        brownout => brownout = 44: .initial_deps(deps::OPERATING_POINT).output_deps(deps::INPUTS_AND_CHARGE)
            .describe("Browned out now: every load is off"),
        brownout_count => brownout_count = 46: .initial_deps(deps::OPERATING_POINT).output_deps(deps::INPUTS_AND_CHARGE)
            .describe("Number of brown-outs so far"),
        energy_delivered_J => energy_delivered = 47: .unit("J").initial_deps(deps::NONE).output_deps(&[vr::ENERGY_DELIVERED]).nominal(1e-4)
            .describe("Energy delivered to the loads"),
        energy_harvested_J => energy_harvested = 48: .unit("J").initial_deps(deps::NONE).output_deps(&[vr::ENERGY_HARVESTED]).nominal(1e-4)
            .describe("Harvested energy taken in at the terminals"),
        esr_loss_J => esr_loss = 49: .unit("J").initial_deps(deps::NONE).output_deps(&[vr::ESR_LOSS]).nominal(1e-9)
            .describe("Energy dissipated in the ESR"),
        leakage_loss_J => leakage_loss = 50: .unit("J").initial_deps(deps::NONE).output_deps(&[vr::LEAKAGE_LOSS]).nominal(1e-4)
            .describe("Energy lost to leakage"),
        derating_energy_J => derating_energy = 51: .unit("J").initial_deps(deps::OPERATING_POINT).output_deps(deps::CHARGE_AT_TEMPERATURE)
            .describe("Change of stored energy caused by capacitance derating at constant charge"),
        bits_transmitted => bits_transmitted = 52: .unit("bit").initial_deps(deps::NONE).output_deps(&[vr::PAYLOAD_ON_TIME])
            .describe("data_rate x radio_duty_cycle x payload_on_time"),
        payload_on_time_s => payload_on_time = 53: .unit("s").initial_deps(deps::NONE).output_deps(&[vr::PAYLOAD_ON_TIME])
            .describe("Time with the payload enabled and the chip alive"),
        load_power_W => load_power = 54: .unit("W").initial_deps(deps::OPERATING_POINT).output_deps(deps::LOAD)
            .describe("Present load power at the terminals"),
        capacitance_F => capacitance = 55: .unit("F").initial_deps(deps::STORE).output_deps(deps::DERATING)
            .describe("Derated capacitance in use"),
        charge_C => charge = 56: .unit("C").initial_deps(deps::OPERATING_POINT).output_deps(&[vr::CHARGE]).nominal(2e-4)
            .describe("Capacitor charge"),
        at_charge_limit => at_charge_limit = 57: .initial_deps(deps::OPERATING_POINT).output_deps(deps::INPUTS_AND_CHARGE)
            .describe("The harvester holds the capacitor at max_voltage"),
        energy_balance_residual_J => energy_balance_residual = 58: .unit("J").initial_deps(deps::OPERATING_POINT).output_deps(deps::BALANCE)
            .describe("E0 + harvested + derating - stored - delivered - ESR - leakage (0 up to integration error)"),
        current_A => current = 59: .unit("A").initial_deps(deps::OPERATING_POINT).output_deps(deps::INPUTS_AND_CHARGE)
            .describe("Current from the capacitor to the terminals (negative = charging)"),
    }
    outputs record: Record {
        brownout_time_s => brownout_time = 45: .unit("s").initial_deps(deps::OPERATING_POINT).output_deps(deps::NONE)
            .describe("Time of the first brown-out (exact); 0 while brownout_count = 0"),
    }
    // Model Exchange: the derivatives of the continuous states (the outputs charge, esr_loss,
    // leakage_loss, energy_delivered, energy_harvested and payload_on_time) and the event
    // indicators; in Co-Simulation they hold their values at the communication point.
    locals rates: Rates {
        charge_A => der_charge = 60: .unit("A").derivative_of(vr::CHARGE).output_deps(deps::INPUTS_AND_CHARGE)
            .describe("d charge/dt = -(current + leakage current) (0 at the charging limit)"),
        esr_loss_W => der_esr_loss = 61: .unit("W").derivative_of(vr::ESR_LOSS).output_deps(deps::INPUTS_AND_CHARGE)
            .describe("d esr_loss/dt = current^2 ESR"),
        leakage_loss_W => der_leakage_loss = 62: .unit("W").derivative_of(vr::LEAKAGE_LOSS).output_deps(deps::CHARGE_AT_TEMPERATURE)
            .describe("d leakage_loss/dt = leakage current x voltage"),
        energy_delivered_W => der_energy_delivered = 63: .unit("W").derivative_of(vr::ENERGY_DELIVERED).output_deps(deps::LOAD)
            .describe("d energy_delivered/dt = load_power"),
        energy_harvested_W => der_energy_harvested = 64: .unit("W").derivative_of(vr::ENERGY_HARVESTED).output_deps(deps::INPUTS_AND_CHARGE)
            .describe("d energy_harvested/dt = the harvested power used (at the charging limit: what holds the voltage there)"),
        payload_on_time => der_payload_on_time = 65: .unit("1").derivative_of(vr::PAYLOAD_ON_TIME).output_deps(deps::LOAD)
            .describe("d payload_on_time/dt: 1 with the payload enabled and the chip alive, else 0"),
    }
    locals indicators: Indicators {
        brownout_margin_V => brownout_margin = 70: .unit("V").event_indicator()
            .describe("Event indicator: terminal_voltage - min_voltage while the load draws (else 1); brown-out at 0"),
        collapse_margin_V2 => collapse_margin = 71: .unit("V2").event_indicator()
            .describe("Event indicator: v^2 - 4 ESR (load - harvest) while the load draws (else 1); the load collapses at 0"),
        charge_limit_margin_V => charge_limit_margin = 72: .unit("V").event_indicator()
            .describe("Event indicator: voltage - max_voltage while harvesting below the limit (else -1)"),
        restart_margin_V => restart_margin = 73: .unit("V").event_indicator()
            .describe("Event indicator: voltage - restart_voltage while browned out with allow_restart (else -1)"),
        float_margin_W => float_margin = 74: .unit("W").event_indicator()
            .describe("Event indicator: harvest_power - the power that holds max_voltage at the limit (else 1)"),
    }
}

/// The model description, built once from the binding.
pub static INFO: LazyLock<ModelInfo> = LazyLock::new(|| ModelInfo {
    model_name: "ChipSatPower",
    model_identifier: "ChipSatPower",
    description: "ChipSat micro-supercapacitor (ESR, leakage, temperature derating) with \
                  constant-power MCU, payload and radio loads; exact brown-out",
    author: "AEM",
    version: env!("CARGO_PKG_VERSION"),
    copyright: aem_fmu::COPYRIGHT,
    license: aem_fmu::LICENSE,
    units: UNITS,
    types: &[aem_fmu::types::TEMPERATURE],
    capabilities: aem_fmu::Capabilities {
        can_interpolate_inputs: true,
        max_output_derivative_order: 0,
    },
    variables: variables().leak(),
    // The MCU's 5 uW sleep drains the default store below min_voltage at t = 31.4 s: a
    // stand-alone run shows the discharge and the brown-out.
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(60.0),
        tolerance: None,
        step_size: Some(0.1),
    }),
});

/// A physics error as an FMU error naming the FMU variables.
pub fn model_error(e: PowerError) -> ModelError {
    let mut m = aem_fmu::binding::named_error(&e.to_string(), &NAMES);
    // A step that ran out of its internal-step budget changed nothing: fmi2Discard (the
    // master may restore a state and retry with shorter steps).
    if matches!(e, PowerError::Budget(_)) {
        m.severity = aem_fmu::Severity::Discard;
    }
    m
}

/// The inputs `dt` after the communication point, extrapolated with the derivatives the master
/// gave (`fmi2SetRealInputDerivatives`, see `PowerInputs::extrapolated`). Without derivatives
/// these are the values in the store.
fn inputs_at(s: &Values, dt: f64) -> Result<PowerInputs, ModelError> {
    let rates = inputs::rates(s);
    Ok(inputs::read(s)?.extrapolated(rates.chip_temperature_K, rates.harvest_power_W, dt))
}

/// The running simulation (exists from fmi2ExitInitializationMode on).
pub struct Sim {
    phys: PowerModel,
    /// FMU time of physics time 0.
    start_time: f64,
}

impl Sim {
    /// The physics model from the parameters in the store.
    fn physics(s: &Values) -> Result<PowerModel, ModelError> {
        PowerModel::new(config::read(s)?).map_err(model_error)
    }

    fn brownout_time(&self) -> f64 {
        if self.phys.brownout_count() > 0 {
            self.start_time + self.phys.brownout_time_s()
        } else {
            0.0
        }
    }

    /// Logs the brown-outs and restarts since `count_before` (category logEvents).
    fn log_events(&self, log: &mut Logger, count_before: u32, restarted: bool, span: &str) {
        let p = &self.phys;
        let n = p.brownout_count();
        if n > count_before {
            let c = p.config();
            let what = if count_before == 0 {
                format!("brown-out at t = {} s", self.brownout_time())
            } else {
                format!("brown-out #{n} {span}")
            };
            log.event(&format!(
                "ChipSatPower: {what}: the terminal voltage reached min_voltage = {} V or the load \
                 ({} W) could no longer be supplied; all loads are off, bits_transmitted = {}. {}",
                c.min_voltage_V,
                if p.inputs().payload_enable {
                    c.payload_mode_power_W()
                } else {
                    c.mcu_sleep_power_W
                },
                p.bits_transmitted(),
                if c.allow_restart {
                    "The chip restarts when harvesting recharges it to restart_voltage."
                } else {
                    "The chip stays dead (allow_restart = false); the simulation continues."
                }
            ));
        }
        if restarted {
            log.event(&format!(
                "ChipSatPower: restart {span}: the capacitor recharged to restart_voltage = {} V",
                p.config().restart_voltage_V
            ));
        }
    }
}

impl From<[f64; aem_power::ME_STATES]> for Rates {
    fn from(d: [f64; aem_power::ME_STATES]) -> Self {
        Rates {
            charge_A: d[0],
            esr_loss_W: d[1],
            leakage_loss_W: d[2],
            energy_delivered_W: d[3],
            energy_harvested_W: d[4],
            payload_on_time: d[5],
        }
    }
}

impl From<[f64; aem_power::ME_INDICATORS]> for Indicators {
    fn from(z: [f64; aem_power::ME_INDICATORS]) -> Self {
        Indicators {
            brownout_margin_V: z[0],
            collapse_margin_V2: z[1],
            charge_limit_margin_V: z[2],
            restart_margin_V: z[3],
            float_margin_W: z[4],
        }
    }
}

impl Sim {
    /// The outputs and the record (not the Model Exchange rates and indicators: in Model
    /// Exchange the layer writes those when a master asks for them).
    fn write_outputs_and_record(&self, s: &mut Values) {
        outputs::write(&self.phys.outputs(), s);
        record::write(
            &Record {
                brownout_time_s: self.brownout_time(),
            },
            s,
        );
    }

    /// Model Exchange: the master's time and the inputs in the store, into the physics.
    fn me_sync(&mut self, t: f64, s: &Values) -> Result<(), ModelError> {
        self.phys
            .me_set_time_and_inputs(t - self.start_time, inputs::read(s)?)
            .map_err(model_error)
    }
}

/// Model Exchange: the master integrates the states of `PowerModel::me_states` with the
/// right-hand side `PowerModel::me_derivatives` (the ODE system the Co-Simulation Ros3
/// integrator steps); the modes switch in Event Mode (`PowerModel::me_event`).
impl aem_fmu::ModelExchange for Sim {
    fn get_states(&self, x: &mut [f64]) -> Result<(), ModelError> {
        x.copy_from_slice(&self.phys.me_states());
        Ok(())
    }

    fn set_states(&mut self, x: &[f64], _s: &Values) -> Result<(), ModelError> {
        self.phys.me_set_states(x).map_err(model_error)
    }

    fn derivatives(&mut self, t: f64, s: &Values, dx: &mut [f64]) -> Result<(), ModelError> {
        self.me_sync(t, s)?;
        dx.copy_from_slice(&self.phys.me_derivatives().map_err(model_error)?);
        Ok(())
    }

    fn event_indicators(&mut self, t: f64, s: &Values, z: &mut [f64]) -> Result<(), ModelError> {
        self.me_sync(t, s)?;
        z.copy_from_slice(&self.phys.me_event_indicators());
        Ok(())
    }

    fn write_outputs(&mut self, t: f64, s: &mut Values) -> Result<(), ModelError> {
        self.me_sync(t, s)?;
        self.write_outputs_and_record(s);
        Ok(())
    }

    fn event_update(
        &mut self,
        t: f64,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<aem_fmu::EventUpdate, ModelError> {
        self.me_sync(t, s)?;
        let before = self.phys.brownout_count();
        let (_, restarted) = self.phys.me_event().map_err(model_error)?;
        self.log_events(log, before, restarted, &format!("at t = {t}"));
        Ok(aem_fmu::EventUpdate::default())
    }
}

/// What a saved state holds.
#[derive(Serialize, Deserialize)]
pub struct Saved {
    start_time: f64,
    snapshot: PowerSnapshot,
}

impl OneStepPhysics for Sim {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    type Saved = Saved;
    const STATE_VERSION: u32 = 1;

    fn build(setup: &Setup, s: &Values, log: &mut Logger) -> Result<Self, ModelError> {
        let mut sim = Sim {
            phys: Self::physics(s)?,
            start_time: setup.start_time,
        };
        let before = sim.phys.brownout_count();
        sim.phys.set_inputs(inputs::read(s)?).map_err(model_error)?;
        let c = sim.phys.config();
        log.event(&format!(
            "ChipSatPower: C = {} F, V0 = {} V, usable energy {} J, payload mode {} W, at t = {}",
            sim.phys.capacitance_F(),
            sim.phys.voltage_V(),
            0.5 * c.nominal_capacitance_F()
                * (c.initial_voltage_V.powi(2) - c.min_voltage_V.powi(2)),
            c.payload_mode_power_W(),
            setup.start_time
        ));
        sim.log_events(log, before, false, &format!("at t = {}", setup.start_time));
        Ok(sim)
    }

    fn set_inputs(&mut self, s: &Values, log: &mut Logger) -> Result<(), ModelError> {
        // Inputs apply from the current communication point; the outputs depending on them
        // (load_power, terminal_voltage...) follow at once. Switching on a load that cannot
        // be supplied browns out right here.
        let before = self.phys.brownout_count();
        self.phys
            .set_inputs(inputs::read(s)?)
            .map_err(model_error)?;
        let t = self.start_time + self.phys.time_s();
        self.log_events(log, before, false, &format!("at t = {t}"));
        Ok(())
    }

    fn step(
        &mut self,
        t: f64,
        h: f64,
        s: &Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError> {
        let before = self.phys.brownout_count();
        // Held over the step: the inputs at its midpoint on the master's extrapolation when it
        // gives input derivatives, else at the communication point.
        self.phys
            .set_inputs(inputs_at(s, 0.5 * h)?)
            .map_err(model_error)?;
        let target = (t + h - self.start_time).max(self.phys.time_s());
        let out = self.phys.advance_to(target).map_err(model_error)?;
        self.log_events(
            log,
            before,
            out.restart_in_step,
            &format!("in the step [{t}, {}]", t + h),
        );
        // A brown-out is an event of the chip, not of the simulation: the step is complete
        // (fmi2OK) and the outputs are the dead chip's.
        Ok(StepOutcome::Complete)
    }

    fn write_outputs(&self, s: &mut Values) {
        self.write_outputs_and_record(s);
        // the Model Exchange variables at the communication point
        if let Ok(d) = self.phys.me_derivatives() {
            rates::write(&Rates::from(d), s);
        }
        indicators::write(&Indicators::from(self.phys.me_event_indicators()), s);
    }

    fn model_exchange(&mut self) -> Option<&mut dyn aem_fmu::ModelExchange> {
        Some(self)
    }

    fn save(&self) -> Saved {
        Saved {
            start_time: self.start_time,
            snapshot: self.phys.snapshot(),
        }
    }

    fn restore(s: &Values, saved: Saved) -> Result<Self, ModelError> {
        // A fresh physics model from the state's parameters, then the snapshot.
        let mut phys = Self::physics(s)?;
        phys.restore(&saved.snapshot).map_err(model_error)?;
        Ok(Sim {
            phys,
            start_time: saved.start_time,
        })
    }
}

/// The ChipSatPower model: the simulation exists from fmi2ExitInitializationMode on. Its
/// integrator is one-step, so a snapshot (`fmi2GetFMUstate`) is a plain copy and continuing
/// and restoring follow the same path (bit-identical).
pub type ChipSatPower = OneStep<Sim>;

aem_fmu::export_fmu!(ChipSatPower);
