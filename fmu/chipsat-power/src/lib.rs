//! `ChipSatPower`: FMI 2.0 Co-Simulation FMU of the ChipSat energy store
//! (micro-supercapacitor with ESR and leakage) and its loads, a thin wrapper
//! of [`aem_power`] on the `aem-fmu` layer.
//!
//! Brown-out is located inside a step by the physics (a root on the step's
//! interpolant),
//! logged in category `logEvents`; the simulation continues with every load
//! off (`fmi2OK`). See `README.md` in this crate.

use aem_fmu::{
    BaseUnit, DefaultExperiment, Logger, Model, ModelError, ModelInfo, Setup, StepOutcome, UnitDef,
    Values, Variable,
};
use aem_power::{PowerConfig, PowerError, PowerInputs, PowerModel, PowerSnapshot};
use serde::{Deserialize, Serialize};

/// Pinned value references. Never renumber or reuse one.
pub mod vr {
    pub const TIME: u32 = 0;
    // inputs
    pub const PAYLOAD_ENABLE: u32 = 1;
    pub const CHIP_TEMPERATURE: u32 = 2;
    pub const HARVEST_POWER: u32 = 3;
    // parameters (fixed)
    pub const AREAL_CAPACITANCE: u32 = 10;
    pub const AREA: u32 = 11;
    pub const INITIAL_VOLTAGE: u32 = 12;
    pub const MIN_VOLTAGE: u32 = 13;
    pub const MAX_VOLTAGE: u32 = 14;
    pub const ESR: u32 = 15;
    pub const LEAKAGE_CONDUCTANCE: u32 = 16;
    pub const MCU_SLEEP_POWER: u32 = 17;
    pub const MCU_ACTIVE_POWER: u32 = 18;
    pub const RADIO_POWER: u32 = 19;
    pub const RADIO_DUTY_CYCLE: u32 = 20;
    pub const PAYLOAD_POWER: u32 = 21;
    pub const DATA_RATE: u32 = 22;
    pub const ALLOW_RESTART: u32 = 23;
    pub const RESTART_VOLTAGE: u32 = 24;
    pub const REFERENCE_TEMPERATURE: u32 = 25;
    pub const CAPACITANCE_TEMP_COEFF: u32 = 26;
    pub const ESR_TEMP_COEFF: u32 = 27;
    pub const LEAKAGE_DOUBLING: u32 = 28;
    pub const RTOL: u32 = 29;
    pub const ATOL_CHARGE: u32 = 30;
    pub const ATOL_ENERGY: u32 = 31;
    // outputs
    pub const VOLTAGE: u32 = 40;
    pub const TERMINAL_VOLTAGE: u32 = 41;
    pub const STORED_ENERGY: u32 = 42;
    pub const STATE_OF_CHARGE: u32 = 43;
    pub const BROWNOUT: u32 = 44;
    pub const BROWNOUT_TIME: u32 = 45;
    pub const BROWNOUT_COUNT: u32 = 46;
    pub const ENERGY_DELIVERED: u32 = 47;
    pub const ENERGY_HARVESTED: u32 = 48;
    pub const ESR_LOSS: u32 = 49;
    pub const LEAKAGE_LOSS: u32 = 50;
    pub const DERATING_ENERGY: u32 = 51;
    pub const BITS_TRANSMITTED: u32 = 52;
    pub const PAYLOAD_ON_TIME: u32 = 53;
    pub const LOAD_POWER: u32 = 54;
    pub const CAPACITANCE: u32 = 55;
    pub const CHARGE: u32 = 56;
    pub const AT_CHARGE_LIMIT: u32 = 57;
    pub const ENERGY_BALANCE_RESIDUAL: u32 = 58;
    pub const CURRENT: u32 = 59;
}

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
    UnitDef::new("bit", ONE),
    UnitDef::new("bit/s", BaseUnit { s: -1, ..ONE }),
];

/// `ModelStructure` dependencies (checked by perturbing every known in `tests/interop.rs`).
mod deps {
    use super::vr::*;
    /// The inputs: the loads they switch and the derating act at once (fmi2SetReal in step
    /// mode).
    pub const INPUTS: &[u32] = &[PAYLOAD_ENABLE, CHIP_TEMPERATURE, HARVEST_POWER];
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
}

/// The variable table: the single source of the XML, the store, the GUID.
/// Start values equal `PowerConfig::default()` (tested).
static VARIABLES: &[Variable] = &[
    Variable::real("time", vr::TIME)
        .independent()
        .unit("s")
        .describe("Simulation time"),
    // ----- inputs -----
    Variable::boolean("payload_enable", vr::PAYLOAD_ENABLE)
        .input()
        .discrete()
        .start_boolean(false)
        .describe("Payload and radio on (ChipSatEntry.in_band)"),
    Variable::real_input("chip_temperature", vr::CHIP_TEMPERATURE, "K", 298.15)
        .min(0.0)
        .declared_type("Temperature")
        .describe("Chip temperature for the derating (> 0; ChipSatThermal.chip_temperature)"),
    Variable::real_input("harvest_power", vr::HARVEST_POWER, "W", 0.0)
        .min(0.0)
        .describe("Harvested power delivered at the terminals"),
    // ----- parameters -----
    Variable::fixed_real("areal_capacitance", vr::AREAL_CAPACITANCE, "F/m2", 0.805)
        .min(0.0)
        .describe("Areal capacitance of the micro-supercapacitor (> 0; 80.5 uF/cm2)"),
    Variable::fixed_real("area", vr::AREA, "m2", 1e-4)
        .min(0.0)
        .describe("Electrode area (> 0)"),
    Variable::fixed_real("initial_voltage", vr::INITIAL_VOLTAGE, "V", 2.7)
        .min(0.0)
        .describe("Initial capacitor voltage (> min_voltage, <= max_voltage)"),
    Variable::fixed_real("min_voltage", vr::MIN_VOLTAGE, "V", 1.8)
        .min(0.0)
        .describe("Brown-out voltage at the terminals (> 0)"),
    Variable::fixed_real("max_voltage", vr::MAX_VOLTAGE, "V", 2.7)
        .min(0.0)
        .describe("Charging limit of the harvester (>= initial_voltage)"),
    Variable::fixed_real("esr", vr::ESR, "Ohm", 10.0)
        .min(0.0)
        .describe("Equivalent series resistance at reference_temperature"),
    Variable::fixed_real("leakage_conductance", vr::LEAKAGE_CONDUCTANCE, "S", 1e-7)
        .min(0.0)
        .describe("Parallel leakage conductance at reference_temperature (0 = none)"),
    Variable::fixed_real("mcu_sleep_power", vr::MCU_SLEEP_POWER, "W", 5e-6)
        .min(0.0)
        .describe("MCU power with the payload disabled"),
    Variable::fixed_real("mcu_active_power", vr::MCU_ACTIVE_POWER, "W", 3e-3)
        .min(0.0)
        .describe("MCU power with the payload enabled"),
    Variable::fixed_real("radio_power", vr::RADIO_POWER, "W", 25e-3)
        .min(0.0)
        .describe("Radio transmit power"),
    Variable::fixed_real("radio_duty_cycle", vr::RADIO_DUTY_CYCLE, "1", 0.1)
        .min(0.0)
        .max(1.0)
        .describe("Fraction of the payload-enabled time the radio transmits (averaged)"),
    Variable::fixed_real("payload_power", vr::PAYLOAD_POWER, "W", 1e-3)
        .min(0.0)
        .describe("Science payload power (payload enabled)"),
    Variable::fixed_real("data_rate", vr::DATA_RATE, "bit/s", 84e3)
        .min(0.0)
        .describe("Radio data rate while transmitting"),
    Variable::boolean("allow_restart", vr::ALLOW_RESTART)
        .parameter()
        .fixed()
        .start_boolean(false)
        .describe("After a brown-out, restart when harvesting recharges to restart_voltage"),
    Variable::fixed_real("restart_voltage", vr::RESTART_VOLTAGE, "V", 2.2)
        .min(0.0)
        .describe("Restart voltage (> min_voltage, <= max_voltage)"),
    Variable::fixed_real("reference_temperature", vr::REFERENCE_TEMPERATURE, "K", 298.15)
        .min(0.0)
        .declared_type("Temperature")
        .describe("Temperature at which the derating is neutral (> 0)"),
    Variable::fixed_real("capacitance_temp_coeff", vr::CAPACITANCE_TEMP_COEFF, "1/K", 0.0)
        .describe("C = C0 (1 + a (T - T_ref)), floored at 1 % of C0"),
    Variable::fixed_real("esr_temp_coeff", vr::ESR_TEMP_COEFF, "1/K", 0.0)
        .describe("ESR = ESR0 (1 + b (T - T_ref)), floored at 0"),
    Variable::fixed_real("leakage_doubling", vr::LEAKAGE_DOUBLING, "K", 10.0)
        .min(0.0)
        .describe("Leakage doubles every this many kelvin (> 0)"),
    Variable::fixed_real("rtol", vr::RTOL, "1", 1e-10)
        .range(0.0, 0.1)
        .describe("Integrator relative tolerance, in (0, 0.1)"),
    Variable::fixed_real("atol_charge", vr::ATOL_CHARGE, "C", 1e-16)
        .min(0.0)
        .describe("Integrator absolute tolerance on the charge (> 0)"),
    Variable::fixed_real("atol_energy", vr::ATOL_ENERGY, "J", 1e-16)
        .min(0.0)
        .describe("Integrator absolute tolerance on the loss accumulators (> 0)"),
    // ----- outputs -----
    Variable::real_output("voltage", vr::VOLTAGE, "V").initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Capacitor (open-circuit) voltage"),
    Variable::real_output("terminal_voltage", vr::TERMINAL_VOLTAGE, "V")
        .initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Terminal voltage seen by the electronics"),
    Variable::real_output("stored_energy", vr::STORED_ENERGY, "J").initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Stored energy 1/2 C v^2"),
    Variable::real_output("state_of_charge", vr::STATE_OF_CHARGE, "1")
        .initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("(v^2 - min_voltage^2) / (initial_voltage^2 - min_voltage^2), clamped to [0, 1]"),
    Variable::boolean("brownout", vr::BROWNOUT)
        .output()
        .discrete()
        .initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Browned out now: every load is off"),
    Variable::real_output("brownout_time", vr::BROWNOUT_TIME, "s")
        .initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Time of the first brown-out (exact); 0 while brownout_count = 0"),
    Variable::integer("brownout_count", vr::BROWNOUT_COUNT)
        .output()
        .discrete()
        .initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Number of brown-outs so far"),
    Variable::real_output("energy_delivered", vr::ENERGY_DELIVERED, "J").initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Energy delivered to the loads"),
    Variable::real_output("energy_harvested", vr::ENERGY_HARVESTED, "J")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Harvested energy taken in at the terminals"),
    Variable::real_output("esr_loss", vr::ESR_LOSS, "J").initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Energy dissipated in the ESR"),
    Variable::real_output("leakage_loss", vr::LEAKAGE_LOSS, "J").initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Energy lost to leakage"),
    Variable::real_output("derating_energy", vr::DERATING_ENERGY, "J")
        .initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Change of stored energy caused by capacitance derating at constant charge"),
    Variable::real_output("bits_transmitted", vr::BITS_TRANSMITTED, "bit")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("data_rate x radio_duty_cycle x payload_on_time"),
    Variable::real_output("payload_on_time", vr::PAYLOAD_ON_TIME, "s")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Time with the payload enabled and the chip alive"),
    Variable::real_output("load_power", vr::LOAD_POWER, "W").initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Present load power at the terminals"),
    Variable::real_output("capacitance", vr::CAPACITANCE, "F").initial_deps(deps::STORE)
        .output_deps(deps::INPUTS)
        .describe("Derated capacitance in use"),
    Variable::real_output("charge", vr::CHARGE, "C").initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Capacitor charge"),
    Variable::boolean("at_charge_limit", vr::AT_CHARGE_LIMIT)
        .output()
        .discrete()
        .initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("The harvester holds the capacitor at max_voltage"),
    Variable::real_output("energy_balance_residual", vr::ENERGY_BALANCE_RESIDUAL, "J").initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe(
        "E0 + harvested + derating - stored - delivered - ESR - leakage (0 up to integration error)",
    ),
    Variable::real_output("current", vr::CURRENT, "A")
        .initial_deps(deps::OPERATING_POINT)
        .output_deps(deps::INPUTS)
        .describe("Current from the capacitor to the terminals (negative = charging)"),
];

pub static INFO: ModelInfo = ModelInfo {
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
    variables: VARIABLES,
    // The MCU's 5 uW sleep drains the default store below min_voltage at t = 31.4 s: a
    // stand-alone run shows the discharge and the brown-out.
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(60.0),
        tolerance: None,
        step_size: Some(0.1),
    }),
};

/// (aem-power field or input name, FMU variable name).
pub const NAMES: &[(&str, &str)] = &[
    ("areal_capacitance_F_m2", "areal_capacitance"),
    ("area_m2", "area"),
    ("initial_voltage_V", "initial_voltage"),
    ("min_voltage_V", "min_voltage"),
    ("max_voltage_V", "max_voltage"),
    ("esr_ohm", "esr"),
    ("leakage_conductance_S", "leakage_conductance"),
    ("mcu_sleep_power_W", "mcu_sleep_power"),
    ("mcu_active_power_W", "mcu_active_power"),
    ("radio_power_W", "radio_power"),
    ("radio_duty_cycle", "radio_duty_cycle"),
    ("payload_power_W", "payload_power"),
    ("data_rate_bit_s", "data_rate"),
    ("allow_restart", "allow_restart"),
    ("restart_voltage_V", "restart_voltage"),
    ("reference_temperature_K", "reference_temperature"),
    ("capacitance_temp_coeff_1_K", "capacitance_temp_coeff"),
    ("esr_temp_coeff_1_K", "esr_temp_coeff"),
    ("leakage_doubling_K", "leakage_doubling"),
    ("rtol", "rtol"),
    ("atol_charge_C", "atol_charge"),
    ("atol_energy_J", "atol_energy"),
    ("payload_enable", "payload_enable"),
    ("chip_temperature_K", "chip_temperature"),
    ("harvest_power_W", "harvest_power"),
];

/// A physics error as an FMU error naming the FMU variables.
pub fn model_error(e: PowerError) -> ModelError {
    let msg = match &e {
        PowerError::InvalidParameter { parameter, message } => {
            aem_fmu::names::named_message("parameter", parameter, message, NAMES)
        }
        PowerError::InvalidInput { input, message } => {
            aem_fmu::names::named_message("input", input, message, NAMES)
        }
        other => aem_fmu::names::rename_fields(&other.to_string(), NAMES),
    };
    ModelError::error(msg)
}

/// The physics configuration from the parameters in the store.
pub fn config_from_store(s: &Values) -> PowerConfig {
    PowerConfig {
        areal_capacitance_F_m2: s.real(vr::AREAL_CAPACITANCE),
        area_m2: s.real(vr::AREA),
        initial_voltage_V: s.real(vr::INITIAL_VOLTAGE),
        min_voltage_V: s.real(vr::MIN_VOLTAGE),
        max_voltage_V: s.real(vr::MAX_VOLTAGE),
        esr_ohm: s.real(vr::ESR),
        leakage_conductance_S: s.real(vr::LEAKAGE_CONDUCTANCE),
        mcu_sleep_power_W: s.real(vr::MCU_SLEEP_POWER),
        mcu_active_power_W: s.real(vr::MCU_ACTIVE_POWER),
        radio_power_W: s.real(vr::RADIO_POWER),
        radio_duty_cycle: s.real(vr::RADIO_DUTY_CYCLE),
        payload_power_W: s.real(vr::PAYLOAD_POWER),
        data_rate_bit_s: s.real(vr::DATA_RATE),
        allow_restart: s.boolean(vr::ALLOW_RESTART),
        restart_voltage_V: s.real(vr::RESTART_VOLTAGE),
        reference_temperature_K: s.real(vr::REFERENCE_TEMPERATURE),
        capacitance_temp_coeff_1_K: s.real(vr::CAPACITANCE_TEMP_COEFF),
        esr_temp_coeff_1_K: s.real(vr::ESR_TEMP_COEFF),
        leakage_doubling_K: s.real(vr::LEAKAGE_DOUBLING),
        rtol: s.real(vr::RTOL),
        atol_charge_C: s.real(vr::ATOL_CHARGE),
        atol_energy_J: s.real(vr::ATOL_ENERGY),
    }
}

/// The physics inputs from the input variables in the store.
pub fn inputs_from_store(s: &Values) -> PowerInputs {
    PowerInputs {
        payload_enable: s.boolean(vr::PAYLOAD_ENABLE),
        chip_temperature_K: s.real(vr::CHIP_TEMPERATURE),
        harvest_power_W: s.real(vr::HARVEST_POWER),
    }
}

/// The inputs `dt` after the communication point, extrapolated with the derivatives the master
/// gave (`fmi2SetRealInputDerivatives`, see `PowerInputs::extrapolated`). Without derivatives
/// these are the values in the store.
fn inputs_at(s: &Values, dt: f64) -> PowerInputs {
    inputs_from_store(s).extrapolated(
        s.real_derivative(vr::CHIP_TEMPERATURE),
        s.real_derivative(vr::HARVEST_POWER),
        dt,
    )
}

/// The running simulation (exists from fmi2ExitInitializationMode on).
struct Sim {
    phys: PowerModel,
    /// FMU time of physics time 0.
    start_time: f64,
}

impl Sim {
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

    fn write_outputs(&self, s: &mut Values) {
        let p = &self.phys;
        let op = p.operating_point();
        s.set_real(vr::VOLTAGE, p.voltage_V());
        s.set_real(vr::TERMINAL_VOLTAGE, op.terminal_voltage_V);
        s.set_real(vr::STORED_ENERGY, p.stored_energy_J());
        s.set_real(vr::STATE_OF_CHARGE, p.state_of_charge());
        s.set_boolean(vr::BROWNOUT, p.brownout());
        s.set_real(vr::BROWNOUT_TIME, self.brownout_time());
        s.set_integer(
            vr::BROWNOUT_COUNT,
            p.brownout_count().min(i32::MAX as u32) as i32,
        );
        s.set_real(vr::ENERGY_DELIVERED, p.energy_delivered_J());
        s.set_real(vr::ENERGY_HARVESTED, p.energy_harvested_J());
        s.set_real(vr::ESR_LOSS, p.esr_loss_J());
        s.set_real(vr::LEAKAGE_LOSS, p.leakage_loss_J());
        s.set_real(vr::DERATING_ENERGY, p.derating_energy_J());
        s.set_real(vr::BITS_TRANSMITTED, p.bits_transmitted());
        s.set_real(vr::PAYLOAD_ON_TIME, p.payload_on_time_s());
        s.set_real(vr::LOAD_POWER, p.load_power_W());
        s.set_real(vr::CAPACITANCE, p.capacitance_F());
        s.set_real(vr::CHARGE, p.charge_C());
        s.set_boolean(vr::AT_CHARGE_LIMIT, p.at_charge_limit());
        s.set_real(vr::ENERGY_BALANCE_RESIDUAL, p.energy_balance_residual_J());
        s.set_real(vr::CURRENT, op.current_A);
    }
}

/// What `save_state` writes (serde_json, float-exact).
#[derive(Serialize, Deserialize)]
struct Saved {
    start_time: f64,
    snapshot: PowerSnapshot,
}

/// The ChipSatPower model: the simulation exists from
/// fmi2ExitInitializationMode on. Its integrator is one-step, so a snapshot
/// (`fmi2GetFMUstate`) is a plain copy and continuing and restoring follow the
/// same path (bit-identical).
#[derive(Default)]
pub struct ChipSatPower {
    sim: Option<Sim>,
}

impl Model for ChipSatPower {
    const INFO: &'static ModelInfo = &INFO;

    fn new() -> Self {
        Self::default()
    }

    fn exit_initialization(
        &mut self,
        setup: &Setup,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<(), ModelError> {
        let phys = PowerModel::new(config_from_store(s)).map_err(model_error)?;
        let mut sim = Sim {
            phys,
            start_time: setup.start_time,
        };
        let before = sim.phys.brownout_count();
        sim.phys
            .set_inputs(inputs_from_store(s))
            .map_err(model_error)?;
        sim.write_outputs(s);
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
        self.sim = Some(sim);
        Ok(())
    }

    fn do_step(
        &mut self,
        t: f64,
        h: f64,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError> {
        let sim = self
            .sim
            .as_mut()
            .ok_or_else(|| ModelError::error("ChipSatPower: not initialized"))?;
        let before = sim.phys.brownout_count();
        // Held over the step: the inputs at its midpoint on the master's extrapolation when it
        // gives input derivatives, else at the communication point.
        sim.phys
            .set_inputs(inputs_at(s, 0.5 * h))
            .map_err(model_error)?;
        let target = (t + h - sim.start_time).max(sim.phys.time_s());
        let out = sim.phys.advance_to(target).map_err(model_error)?;
        sim.log_events(
            log,
            before,
            out.restart_in_step,
            &format!("in the step [{t}, {}]", t + h),
        );
        sim.write_outputs(s);
        // A brown-out is an event of the chip, not of the simulation: the
        // step is complete (fmi2OK) and the outputs are the dead chip's.
        Ok(StepOutcome::Complete)
    }

    fn on_set(&mut self, _vrs: &[u32], s: &mut Values, log: &mut Logger) -> Result<(), ModelError> {
        // Inputs apply from the current communication point; the outputs
        // depending on them (load_power, terminal_voltage...) follow at once.
        // Switching on a load that cannot be supplied browns out right here.
        if let Some(sim) = self.sim.as_mut() {
            let before = sim.phys.brownout_count();
            sim.phys
                .set_inputs(inputs_from_store(s))
                .map_err(model_error)?;
            let t = sim.start_time + sim.phys.time_s();
            sim.log_events(log, before, false, &format!("at t = {t}"));
            sim.write_outputs(s);
        }
        Ok(())
    }

    fn save_state(&self) -> Vec<u8> {
        let saved = self.sim.as_ref().map(|sim| Saved {
            start_time: sim.start_time,
            snapshot: sim.phys.snapshot(),
        });
        serde_json::to_vec(&saved).expect("serialize PowerSnapshot")
    }

    fn restore_state(&mut self, bytes: &[u8], s: &Values) -> Result<(), ModelError> {
        let saved: Option<Saved> = serde_json::from_slice(bytes)
            .map_err(|e| ModelError::error(format!("ChipSatPower: corrupt model state: {e}")))?;
        let sim = match saved {
            None => None,
            Some(sv) => {
                // A fresh physics model from the state's parameters, then the
                // snapshot: `self` is only changed when everything worked.
                let mut phys = PowerModel::new(config_from_store(s)).map_err(model_error)?;
                phys.restore(&sv.snapshot).map_err(model_error)?;
                Some(Sim {
                    phys,
                    start_time: sv.start_time,
                })
            }
        };
        self.sim = sim;
        Ok(())
    }
}

aem_fmu::export_fmu!(ChipSatPower);
