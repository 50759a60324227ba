//! `AemDahlquist`: the test FMU proving the `aem-fmu` layer.
//!
//! `x' = -k x + u`, `x(t0) = x0`, integrated exactly over each step (u is
//! constant over a step), so with `u = 0` the output is `x0 * exp(-k t)`.
//! Test hooks: `fault` (1 = panic, 2 = error, 3 = discard in the next step)
//! and `x_min` (the model terminates the simulation when x drops below it).
//!
//! It is a Model Exchange FMU too: the state `x` with its derivative `der_x` (the same
//! right-hand side, [`Dahlquist::rhs`], that the exact step integrates), and one event
//! indicator, `x_margin = x - x_min`, whose sign change terminates the simulation.

use aem_fmu::{
    BaseUnit, DefaultExperiment, Logger, Model, ModelError, ModelInfo, Setup, StepOutcome, UnitDef,
    Values, Variable,
};

pub mod vr {
    pub const TIME: u32 = 0;
    pub const K: u32 = 1;
    pub const X0: u32 = 2;
    pub const U: u32 = 3;
    pub const X: u32 = 4;
    pub const STEPS: u32 = 5;
    pub const FROZEN: u32 = 6;
    pub const LABEL: u32 = 7;
    pub const X_MIN: u32 = 8;
    pub const FAULT: u32 = 9;
    pub const DXDT: u32 = 10;
    pub const X_MARGIN: u32 = 11;
}

static UNITS: &[UnitDef] = &[
    UnitDef::new("1", BaseUnit::ONE),
    UnitDef::new(
        "s",
        BaseUnit {
            s: 1,
            ..BaseUnit::ONE
        },
    ),
    UnitDef::new(
        "1/s",
        BaseUnit {
            s: -1,
            ..BaseUnit::ONE
        },
    ),
];

static VARIABLES: &[Variable] = &[
    Variable::real("time", vr::TIME)
        .independent()
        .unit("s")
        .describe("Simulation time"),
    Variable::real("k", vr::K)
        .parameter()
        .tunable()
        .start_real(1.0)
        .unit("1/s")
        .min(0.0)
        .max(1e6)
        .describe("Decay rate"),
    Variable::real("x0", vr::X0)
        .parameter()
        .fixed()
        .start_real(1.0)
        .unit("1")
        .min(-1e12)
        .max(1e12)
        .describe("Initial value of x"),
    Variable::real("u", vr::U)
        .input()
        .continuous()
        .start_real(0.0)
        .unit("1/s")
        .describe("Additive input"),
    Variable::real("x", vr::X)
        .output()
        .continuous()
        .unit("1")
        .range(-1e15, 1e15)
        .describe("State x (the model's domain: |x| <= 1e15)"),
    Variable::integer("steps", vr::STEPS)
        .output()
        .discrete()
        .describe("Number of completed steps"),
    Variable::boolean("frozen", vr::FROZEN)
        .parameter()
        .fixed()
        .start_boolean(false)
        .describe("If true, x stays at x0"),
    Variable::string("label", vr::LABEL)
        .parameter()
        .fixed()
        .start_string("dahlquist")
        .describe("Free text label"),
    Variable::real("x_min", vr::X_MIN)
        .parameter()
        .tunable()
        .start_real(-1e300)
        .unit("1")
        .describe("The model terminates the simulation when x < x_min"),
    Variable::integer("fault", vr::FAULT)
        .parameter()
        .tunable()
        .start_integer(0)
        .min(0.0)
        .max(3.0)
        .describe("Test hook: 1 panic, 2 error, 3 discard in the next doStep"),
    Variable::real("der_x", vr::DXDT)
        .local()
        .continuous()
        .unit("1/s")
        .derivative_of(vr::X)
        .output_deps(&[vr::X, vr::U])
        .describe("Derivative of x (Model Exchange: of the state x)"),
    Variable::real("x_margin", vr::X_MARGIN)
        .local()
        .continuous()
        .unit("1")
        .event_indicator()
        .describe("x - x_min: the event indicator of the termination (x < x_min)"),
];

pub static INFO: ModelInfo = ModelInfo {
    model_name: "AemDahlquist",
    model_identifier: "AemDahlquist",
    description: "Dahlquist test equation x' = -k x + u (test FMU of aem-fmu)",
    author: "AEM",
    version: env!("CARGO_PKG_VERSION"),
    copyright: aem_fmu::COPYRIGHT,
    license: aem_fmu::LICENSE,
    units: UNITS,
    types: &[],
    capabilities: aem_fmu::Capabilities::NONE,
    variables: VARIABLES,
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(3.0),
        tolerance: None,
        step_size: Some(0.1),
    }),
};

/// The model: everything not in the store (here: just x and the step count).
#[derive(Debug, Default)]
pub struct Dahlquist {
    x: f64,
    steps: i32,
}

impl Dahlquist {
    /// The right-hand side `x' = -k x + u` (0 when frozen): what the exact step of
    /// `do_step` integrates and what Model Exchange hands to the master.
    pub fn rhs(x: f64, s: &Values) -> f64 {
        if s.boolean(vr::FROZEN) {
            0.0
        } else {
            -s.real(vr::K) * x + s.real(vr::U)
        }
    }

    fn write_outputs(&self, s: &mut Values) {
        s.set_real(vr::X, self.x);
        s.set_integer(vr::STEPS, self.steps);
        s.set_real(vr::DXDT, Self::rhs(self.x, s));
        s.set_real(vr::X_MARGIN, self.x - s.real(vr::X_MIN));
    }

    /// The fault hooks in Model Exchange (1 panic, 2 and 3 an error).
    fn me_fault(t: f64, s: &Values) -> Result<(), ModelError> {
        match s.integer(vr::FAULT) {
            1 => panic!("fault injection: panic at t={t}"),
            2 | 3 => Err(ModelError::error(format!(
                "fault injection: error at t={t}"
            ))),
            _ => Ok(()),
        }
    }
}

impl aem_fmu::ModelExchange for Dahlquist {
    fn get_states(&self, x: &mut [f64]) -> Result<(), ModelError> {
        x[0] = self.x;
        Ok(())
    }

    fn set_states(&mut self, x: &[f64], _s: &Values) -> Result<(), ModelError> {
        self.x = x[0];
        Ok(())
    }

    fn derivatives(&mut self, t: f64, s: &Values, dx: &mut [f64]) -> Result<(), ModelError> {
        Self::me_fault(t, s)?;
        dx[0] = Self::rhs(self.x, s);
        Ok(())
    }

    fn event_indicators(&mut self, _t: f64, s: &Values, z: &mut [f64]) -> Result<(), ModelError> {
        z[0] = self.x - s.real(vr::X_MIN);
        Ok(())
    }

    fn write_outputs(&mut self, _t: f64, s: &mut Values) -> Result<(), ModelError> {
        Dahlquist::write_outputs(self, s);
        Ok(())
    }

    fn event_update(
        &mut self,
        t: f64,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<aem_fmu::EventUpdate, ModelError> {
        let terminate = self.x < s.real(vr::X_MIN);
        if terminate {
            log.event(&format!(
                "x = {} dropped below x_min = {} at t={t}",
                self.x,
                s.real(vr::X_MIN)
            ));
        }
        Ok(aem_fmu::EventUpdate {
            terminate_simulation: terminate,
            ..Default::default()
        })
    }
}

impl Model for Dahlquist {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        Self::default()
    }

    fn exit_initialization(
        &mut self,
        setup: &Setup,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<(), ModelError> {
        if s.real(vr::K) > 1e5 && s.real(vr::X0) != 0.0 {
            return Err(ModelError::error(format!(
                "k = {} is too stiff for this model",
                s.real(vr::K)
            )));
        }
        self.x = s.real(vr::X0);
        self.steps = 0;
        self.write_outputs(s);
        log.event(&format!(
            "'{}' starts at t={} with x0={}",
            s.string(vr::LABEL),
            setup.start_time,
            self.x
        ));
        Ok(())
    }

    fn do_step(
        &mut self,
        t: f64,
        h: f64,
        s: &mut Values,
        _log: &mut Logger,
    ) -> Result<StepOutcome, ModelError> {
        match s.integer(vr::FAULT) {
            1 => panic!("fault injection: panic at t={t}"),
            2 => {
                return Err(ModelError::error(format!(
                    "fault injection: error at t={t}"
                )))
            }
            3 => {
                return Err(ModelError::discard(format!(
                    "fault injection: discard at t={t}"
                )))
            }
            _ => {}
        }
        if !s.boolean(vr::FROZEN) {
            let (k, u) = (s.real(vr::K), s.real(vr::U));
            self.x = if k == 0.0 {
                self.x + u * h
            } else {
                let e = (-k * h).exp();
                self.x * e + u / k * (1.0 - e)
            };
        }
        self.steps += 1;
        self.write_outputs(s);
        if self.x < s.real(vr::X_MIN) {
            return Ok(StepOutcome::Terminated {
                last_successful_time: t + h,
            });
        }
        Ok(StepOutcome::Complete)
    }

    fn model_exchange(&mut self) -> Option<&mut dyn aem_fmu::ModelExchange> {
        Some(self)
    }

    fn save_state(&mut self) -> Vec<u8> {
        aem_fmu::saved::encode(STATE_VERSION, &(self.x, self.steps))
    }

    fn restore_state(&mut self, bytes: &[u8], _s: &Values) -> Result<(), ModelError> {
        (self.x, self.steps) = aem_fmu::saved::decode("AemDahlquist", STATE_VERSION, bytes)?;
        Ok(())
    }
}

/// Format version of the saved model state (x, steps).
const STATE_VERSION: u32 = 1;

aem_fmu::export_fmu!(Dahlquist);
