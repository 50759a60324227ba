//! A one-step stiff integrator for small dense autonomous systems: the three-stage,
//! third-order, L-stable Rosenbrock method "Ros3" of Sandu, Verwer, Blom, Spee, Carmichael and
//! Potra (Atmospheric Environment 31, 1997), with its embedded second-order error estimate,
//! as tabulated in KPP's `rosenbrock.f90`; the Jacobian by forward differences.
//!
//! Why beside CVODE: a co-simulation FMU whose inputs change at every communication point must
//! restart a multistep method there (its history belongs to the old right-hand side), and BDF
//! restarts at order 1 with small steps. A one-step method has no history: it takes the full
//! step size across the input change, and its state (t, y, the next step size) is small, exact
//! and serializable, so FMU state get/set continues bit-identically without restarting.
//!
//! Pure safe Rust. Dense output for event location is [`hermite`]: the cubic Hermite
//! interpolant of the step's end values and derivatives (O(h^4), one order above the method).

use std::fmt;

/// The right-hand side of an ODE y' = f(y), or y' = f(t, y) for a system that is not
/// autonomous.
pub trait OneStepSystem {
    /// Writes f(y) into `ydot`. Returns false if `y` is outside the model's domain (say, a
    /// temperature <= 0): the step is retried with a quarter of the size.
    fn rhs(&mut self, y: &[f64], ydot: &mut [f64]) -> bool;

    /// f(t, y) of a system that is not autonomous ([`OneStepSystem::is_autonomous`] false);
    /// the default is the autonomous [`OneStepSystem::rhs`].
    fn rhs_at(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> bool {
        self.rhs(y, ydot)
    }

    /// Whether f depends on t only through y. When false, the integrator evaluates
    /// [`OneStepSystem::rhs_at`] at the stage times and adds the stages' h gamma_i df/dt
    /// terms (df/dt by a forward difference in t); an autonomous system takes exactly the
    /// autonomous path.
    fn is_autonomous(&self) -> bool {
        true
    }

    /// How many leading states the right-hand side depends on; the rest are quadratures
    /// (integrals of the others, such as accumulated energies), whose Jacobian columns are zero
    /// and are not differenced. Default: all.
    fn coupled_states(&self) -> usize {
        usize::MAX
    }
}

/// The smallest relative tolerance a model built on [`Ros3`] accepts: a third-order method
/// needs about rtol^(-1/3) steps per time constant, and below 1e-12 the error test falls into
/// the rounding of the states.
pub const MIN_RTOL: f64 = 1e-12;

/// Whether `rtol` is a relative tolerance the models accept, [`MIN_RTOL`] <= rtol < 0.1, and
/// the rule for their message.
pub fn rtol_rule(rtol: f64) -> (bool, &'static str) {
    (
        (MIN_RTOL..0.1).contains(&rtol),
        "in [1e-12, 0.1) (a smaller one is below what f64 steps resolve)",
    )
}

/// Tolerances and step limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros3Options {
    pub rtol: f64,
    /// One per state component.
    pub atol: Vec<f64>,
    /// Largest step, s (0: none).
    pub max_step: f64,
    /// Rejected attempts allowed in one accepted step before giving up.
    pub max_rejections: u32,
}

impl Ros3Options {
    pub fn new(n: usize, rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol: vec![atol; n],
            max_step: 0.0,
            max_rejections: 60,
        }
    }
}

/// Work counters, cumulative.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Ros3Stats {
    pub steps: u64,
    pub rejected: u64,
    pub rhs_evals: u64,
    pub jacobians: u64,
}

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros3Error {
    pub t: f64,
    pub h: f64,
    pub message: String,
}

impl fmt::Display for Ros3Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Rosenbrock step at t = {} (h = {:e}): {}",
            self.t, self.h, self.message
        )
    }
}

impl std::error::Error for Ros3Error {}

/// Options [`Ros3::new`] refuses.
#[derive(Debug, Clone, PartialEq)]
pub enum Ros3OptionsError {
    NoStates,
    AtolCount { given: usize, states: usize },
    Rtol(f64),
    Atol(f64),
    MaxStep(f64),
}

impl fmt::Display for Ros3OptionsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Ros3OptionsError::NoStates => write!(f, "the system has no states"),
            Ros3OptionsError::AtolCount { given, states } => {
                write!(f, "{given} absolute tolerances for {states} states")
            }
            Ros3OptionsError::Rtol(r) => write!(f, "rtol must be in (0, 1), got {r}"),
            Ros3OptionsError::Atol(a) => write!(f, "atol must be finite and > 0, got {a}"),
            Ros3OptionsError::MaxStep(m) => {
                write!(f, "max_step must be finite and >= 0, got {m}")
            }
        }
    }
}

impl std::error::Error for Ros3OptionsError {}

// Ros3 (KPP rosenbrock.f90, SUBROUTINE Ros3; the digits as published): stage i solves
//   (1/(gamma h) I - J) K_i = f(t + alpha_i h, y + sum_j A_ij K_j) + sum_j (C_ij / h) K_j
//                             + gamma_i h df/dt,
// y_new = y + sum M_i K_i, error = sum E_i K_i. alpha_i and gamma_i are the row sums of the
// method's alpha_ij and gamma_ij (Sandu et al. 1997): alpha_2 = alpha_3 = gamma,
// gamma_2 = gamma_21 + gamma, gamma_3 = gamma_32 + gamma.
#[allow(clippy::excessive_precision)]
const GAMMA: f64 = 0.435_866_521_508_458_999_416_019_451_193_56;
const A21: f64 = 1.0;
const A31: f64 = 1.0;
const A32: f64 = 0.0;
#[allow(clippy::excessive_precision)]
const C21: f64 = -1.015_617_108_387_770_209_197_560_011_554_5;
#[allow(clippy::excessive_precision)]
const C31: f64 = 4.075_995_645_253_769_982_480_583_535_806_7;
#[allow(clippy::excessive_precision)]
const C32: f64 = 9.207_679_429_833_079_124_215_681_847_400_3;
const M1: f64 = 1.0;
#[allow(clippy::excessive_precision)]
const M2: f64 = 6.169_794_704_382_824_559_255_361_568_973_0;
#[allow(clippy::excessive_precision)]
const M3: f64 = -0.427_722_565_432_185_733_262_383_738_065_14;
/// Stage times of stages 2 and 3 (both gamma).
const ALPHA23: f64 = GAMMA;
#[allow(clippy::excessive_precision)]
const GAMMA2: f64 = -0.192_946_556_960_290_955_750_096_954_360_41 + GAMMA;
#[allow(clippy::excessive_precision)]
const GAMMA3: f64 = 1.749_271_481_257_946_851_735_297_497_389_60 + GAMMA;
const E1: f64 = 0.5;
#[allow(clippy::excessive_precision)]
const E2: f64 = -2.907_955_871_680_546_982_171_823_620_801_7;
#[allow(clippy::excessive_precision)]
const E3: f64 = 0.223_540_698_978_115_696_273_609_092_761_99;
/// The error estimate's leading term is O(h^3): step factors go with err^(-1/3).
fn root_elo(err: f64) -> f64 {
    err.cbrt()
}
// Stage 3 reuses stage 2's function value: its argument is the same.
const _: () = assert!(A31 == A21 && A32 == 0.0);
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 6.0;
const FAC_SAFE: f64 = 0.9;
const FAC_REJECT: f64 = 0.1;

/// The integrator: options, the next step size and work buffers (no state of the ODE itself,
/// which the caller owns).
#[derive(Debug, Clone)]
pub struct Ros3 {
    opts: Ros3Options,
    n: usize,
    /// The step size the next step will try (0: estimate it).
    h: f64,
    /// The leading states the right-hand side depends on (from the system, at each step).
    coupled: usize,
    stats: Ros3Stats,
    jac: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    ys: Vec<f64>,
    fs: Vec<f64>,
    ynew: Vec<f64>,
    /// df/dt at the step's start (non-autonomous systems; zero otherwise).
    dfdt: Vec<f64>,
}

impl Ros3 {
    pub fn new(n: usize, opts: Ros3Options) -> Result<Self, Ros3OptionsError> {
        use Ros3OptionsError as E;
        if n == 0 {
            return Err(E::NoStates);
        }
        if opts.atol.len() != n {
            return Err(E::AtolCount {
                given: opts.atol.len(),
                states: n,
            });
        }
        if !(opts.rtol > 0.0 && opts.rtol < 1.0) {
            return Err(E::Rtol(opts.rtol));
        }
        if let Some(&a) = opts.atol.iter().find(|a| !(**a > 0.0 && a.is_finite())) {
            return Err(E::Atol(a));
        }
        if !(opts.max_step >= 0.0 && opts.max_step.is_finite()) {
            return Err(E::MaxStep(opts.max_step));
        }
        Ok(Self {
            n,
            h: 0.0,
            coupled: n,
            stats: Ros3Stats::default(),
            jac: vec![0.0; n * n],
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            ys: vec![0.0; n],
            fs: vec![0.0; n],
            ynew: vec![0.0; n],
            dfdt: vec![0.0; n],
            opts,
        })
    }

    /// The step size the next step tries (0: it is estimated).
    pub fn next_step(&self) -> f64 {
        self.h
    }

    /// Sets the step size the next step tries (0: estimate it), e.g. from a saved state.
    pub fn set_next_step(&mut self, h: f64) {
        self.h = if h.is_finite() && h > 0.0 { h } else { 0.0 };
    }

    pub fn stats(&self) -> Ros3Stats {
        self.stats
    }

    fn wrms(&self, y: &[f64], ynew: &[f64], e: &[f64]) -> f64 {
        let mut s = 0.0;
        for i in 0..self.n {
            let scale = self.opts.atol[i] + self.opts.rtol * y[i].abs().max(ynew[i].abs());
            let r = e[i] / scale;
            s += r * r;
        }
        (s / self.n as f64).sqrt()
    }

    /// An initial step from the size of y and f (Hairer, Norsett and Wanner's first guess),
    /// limited to `span`.
    fn initial_step(&self, y: &[f64], f: &[f64], span: f64) -> f64 {
        let zero = vec![0.0; self.n];
        let d0 = self.wrms(&zero, y, y).max(1e-5);
        let d1 = self.wrms(&zero, y, f);
        let h = if d1 <= 1e-5 {
            1e-6 * span.max(1.0)
        } else {
            0.01 * d0 / d1
        };
        h.min(span)
    }

    /// Takes one accepted step from (t, y), with f = f(y) on entry, no further than `t_end`.
    /// On return (t, y) is the new point and f = f(y) there. Rejected attempts retry smaller,
    /// at most `max_rejections` times and not below 4 eps |t| (the step t + h still resolves).
    /// The number of accepted steps per call of a driver is the driver's
    /// [`crate::budget::StepBudget`].
    pub fn step<S: OneStepSystem>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        y: &mut [f64],
        f: &mut [f64],
        t_end: f64,
    ) -> Result<(), Ros3Error> {
        let span = t_end - *t;
        if span.is_nan() || span <= 0.0 {
            return Err(Ros3Error {
                t: *t,
                h: 0.0,
                message: format!("the end time {t_end} is not after the current time"),
            });
        }
        let mut h = if self.h > 0.0 {
            self.h
        } else {
            self.initial_step(y, f, span)
        };
        if self.opts.max_step > 0.0 {
            h = h.min(self.opts.max_step);
        }
        // The smallest step is the one t + h still resolves: 4 eps |t| (the same for every
        // t_end, so a long interval is no harder than a short one); near t = 0, the attempts
        // per step (max_rejections) bound the shrinking.
        let h_min = (4.0 * f64::EPSILON * t.abs()).max(f64::MIN_POSITIVE);
        self.jacobian(sys, *t, y, f)?;
        let autonomous = sys.is_autonomous();
        if !autonomous {
            self.time_derivative(sys, *t, y, f)?;
        }
        let mut rejected_last = false;
        let mut rejections = 0;
        loop {
            // The last step of an interval lands exactly on t_end; the size it proposes for
            // the next interval is not shortened by that.
            let to_end = h >= span * (1.0 - 1e-12);
            let h_try = if to_end { span } else { h };
            let outcome = self.attempt(sys, *t, y, f, h_try, autonomous);
            let (err, ok) = match outcome {
                Some(err) => (err, true),
                None => (f64::INFINITY, false),
            };
            if ok && err <= 1.0 {
                let fac = (FAC_SAFE / root_elo(err.max(1e-10))).clamp(FAC_MIN, FAC_MAX);
                // A step shortened to land on t_end predicts from its own size; the size it
                // was shortened from stays available (it was predicted by the step before).
                let mut h_next = if to_end {
                    (h_try * fac).max(h.min(h_try * FAC_MAX))
                } else {
                    h * fac
                };
                if rejected_last {
                    h_next = h_next.min(h);
                }
                if self.opts.max_step > 0.0 {
                    h_next = h_next.min(self.opts.max_step);
                }
                *t = if to_end { t_end } else { *t + h_try };
                y.copy_from_slice(&self.ynew);
                self.stats.rhs_evals += 1;
                if !sys.rhs_at(*t, y, f) {
                    return Err(Ros3Error {
                        t: *t,
                        h: h_try,
                        message: "the right-hand side failed at an accepted point".into(),
                    });
                }
                // A huge step times the growth factor can overflow: the proposal stays finite,
                // so a saved state (which refuses a non-finite step size) can always be restored.
                self.h = h_next.min(f64::MAX);
                self.stats.steps += 1;
                return Ok(());
            }
            self.stats.rejected += 1;
            rejections += 1;
            h = if !ok {
                h_try * 0.25
            } else if rejected_last {
                h_try * FAC_REJECT
            } else {
                h_try * (FAC_SAFE / root_elo(err)).clamp(FAC_MIN, 1.0)
            };
            rejected_last = true;
            if rejections > self.opts.max_rejections || h < h_min || !h.is_finite() {
                return Err(Ros3Error {
                    t: *t,
                    h: h_try,
                    message: if ok {
                        format!("error test failed {rejections} times (error norm {err:.3e})")
                    } else {
                        format!(
                            "the right-hand side failed {rejections} times (a state left the model's domain)"
                        )
                    },
                });
            }
        }
    }

    /// Forward-difference Jacobian of f at y (f = f(y)).
    fn jacobian<S: OneStepSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f: &[f64],
    ) -> Result<(), Ros3Error> {
        let n = self.n;
        let coupled = sys.coupled_states().clamp(1, n);
        self.coupled = coupled;
        let sqrt_eps = f64::EPSILON.sqrt();
        self.ys.copy_from_slice(y);
        for j in coupled..n {
            for i in 0..n {
                self.jac[i * n + j] = 0.0;
            }
        }
        for (j, &yj) in y[..coupled].iter().enumerate() {
            let mut d = sqrt_eps * yj.abs().max(self.opts.atol[j] / self.opts.rtol);
            // Keep the perturbed state in the domain: try the other direction if needed.
            for _ in 0..2 {
                self.ys[j] = yj + d;
                let dj = self.ys[j] - yj;
                self.stats.rhs_evals += 1;
                if sys.rhs_at(t, &self.ys, &mut self.fs) {
                    for (i, &fi) in f[..n].iter().enumerate() {
                        self.jac[i * n + j] = (self.fs[i] - fi) / dj;
                    }
                    d = 0.0;
                    break;
                }
                d = -d;
            }
            self.ys[j] = yj;
            if d != 0.0 {
                return Err(Ros3Error {
                    t,
                    h: self.h,
                    message: format!(
                        "the right-hand side failed next to state {j} = {yj} (Jacobian)"
                    ),
                });
            }
        }
        self.stats.jacobians += 1;
        Ok(())
    }

    /// Forward difference of f in t at (t, y) (f = f(t, y)) into `dfdt`.
    fn time_derivative<S: OneStepSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f: &[f64],
    ) -> Result<(), Ros3Error> {
        let dt = f64::EPSILON.sqrt() * t.abs().max(1e-3);
        let t1 = t + dt;
        let dt = t1 - t;
        self.stats.rhs_evals += 1;
        if !sys.rhs_at(t1, y, &mut self.fs) {
            return Err(Ros3Error {
                t,
                h: self.h,
                message: "the right-hand side failed next to the current time (df/dt)".into(),
            });
        }
        for (i, &fi) in f[..self.n].iter().enumerate() {
            self.dfdt[i] = (self.fs[i] - fi) / dt;
        }
        Ok(())
    }

    /// One attempt of size h from (t, y): Some(error norm) with the candidate in `ynew`, or
    /// None if the right-hand side or the linear solve failed.
    fn attempt<S: OneStepSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f: &[f64],
        h: f64,
        autonomous: bool,
    ) -> Option<f64> {
        let n = self.n;
        let k = self.coupled;
        let ghinv = 1.0 / (GAMMA * h);
        // M = I/(gamma h) - J. Its columns k.. are those of I/(gamma h) (quadratures): M is
        // block lower triangular, and only the leading k x k block is factorized.
        for i in 0..n {
            for j in 0..k {
                self.lu[i * n + j] = -self.jac[i * n + j];
            }
        }
        for i in 0..k {
            self.lu[i * n + i] += ghinv;
        }
        if !lu_factor(&mut self.lu, &mut self.piv, n, k) {
            return None;
        }
        let gh = GAMMA * h;
        // Stage 1.
        self.k1.copy_from_slice(f);
        if !autonomous {
            for i in 0..n {
                self.k1[i] += GAMMA * h * self.dfdt[i];
            }
        }
        lu_solve(&self.lu, &self.piv, n, k, gh, &mut self.k1);
        // Stage 2.
        for (i, &yi) in y[..n].iter().enumerate() {
            self.ys[i] = yi + A21 * self.k1[i];
        }
        self.stats.rhs_evals += 1;
        if !sys.rhs_at(t + ALPHA23 * h, &self.ys, &mut self.fs) {
            return None;
        }
        for i in 0..n {
            self.k2[i] = self.fs[i] + (C21 / h) * self.k1[i];
        }
        if !autonomous {
            for i in 0..n {
                self.k2[i] += GAMMA2 * h * self.dfdt[i];
            }
        }
        lu_solve(&self.lu, &self.piv, n, k, gh, &mut self.k2);
        // Stage 3 (A31 = A21, A32 = 0, alpha_3 = alpha_2: the stage-2 function value is
        // reused).
        for i in 0..n {
            self.k3[i] = self.fs[i] + (C31 / h) * self.k1[i] + (C32 / h) * self.k2[i];
        }
        if !autonomous {
            for i in 0..n {
                self.k3[i] += GAMMA3 * h * self.dfdt[i];
            }
        }
        lu_solve(&self.lu, &self.piv, n, k, gh, &mut self.k3);
        let mut bad = false;
        for (i, &yi) in y[..n].iter().enumerate() {
            self.ynew[i] = yi + M1 * self.k1[i] + M2 * self.k2[i] + M3 * self.k3[i];
            // The error estimate goes into ys (free now).
            self.ys[i] = E1 * self.k1[i] + E2 * self.k2[i] + E3 * self.k3[i];
            bad |= !self.ynew[i].is_finite();
        }
        if bad {
            return None;
        }
        Some(self.wrms(y, &self.ynew, &self.ys))
    }
}

/// LU factorization with partial pivoting of the leading k x k block of the row-major n x n
/// matrix `a`, in place. Returns false if it is singular.
fn lu_factor(a: &mut [f64], piv: &mut [usize], n: usize, k: usize) -> bool {
    for c in 0..k {
        let mut p = c;
        let mut best = a[c * n + c].abs();
        for i in c + 1..k {
            let v = a[i * n + c].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        piv[c] = p;
        if p != c {
            for j in 0..k {
                a.swap(c * n + j, p * n + j);
            }
        }
        let inv = 1.0 / a[c * n + c];
        for i in c + 1..k {
            let l = a[i * n + c] * inv;
            a[i * n + c] = l;
            if l != 0.0 {
                for j in c + 1..k {
                    a[i * n + j] -= l * a[c * n + j];
                }
            }
        }
    }
    true
}

/// Solves M x = b in place (b becomes x) for M = [[B, 0], [C, I/(gamma h)]] with B = the
/// leading k x k block factorized by [`lu_factor`] and C the rows below it (columns 0..k of
/// `a`, untouched by the factorization); `gh` = gamma h.
fn lu_solve(a: &[f64], piv: &[usize], n: usize, k: usize, gh: f64, b: &mut [f64]) {
    for (c, &p) in piv[..k].iter().enumerate() {
        b.swap(c, p);
    }
    for i in 0..k {
        let mut s = b[i];
        for j in 0..i {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..k).rev() {
        let mut s = b[i];
        for j in i + 1..k {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
    // Quadrature rows: (C x_B)_i + x_i / (gamma h) = b_i.
    for i in k..n {
        let mut s = b[i];
        for j in 0..k {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s * gh;
    }
}

/// The cubic Hermite interpolant on [t0, t1] of a component with values y0, y1 and
/// derivatives f0, f1 at the ends: (value, derivative) at t.
pub fn hermite(t0: f64, t1: f64, y0: f64, y1: f64, f0: f64, f1: f64, t: f64) -> (f64, f64) {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    let value = h00 * y0 + h10 * h * f0 + h01 * y1 + h11 * h * f1;
    let d00 = (6.0 * s2 - 6.0 * s) / h;
    let d10 = 3.0 * s2 - 4.0 * s + 1.0;
    let d01 = (-6.0 * s2 + 6.0 * s) / h;
    let d11 = 3.0 * s2 - 2.0 * s;
    (value, d00 * y0 + d10 * f0 + d01 * y1 + d11 * f1)
}

/// The first time in [t0, t1] at which `reached` holds, by bisection to the resolution of f64,
/// for a condition false at t0 and true at t1 (an event located on a step's interpolant).
pub fn first_time(t0: f64, t1: f64, reached: impl Fn(f64) -> bool) -> f64 {
    let (mut a, mut b) = (t0, t1);
    for _ in 0..200 {
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        if reached(mid) {
            b = mid;
        } else {
            a = mid;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Linear {
        a: Vec<f64>,
        n: usize,
        evals: u64,
    }

    impl OneStepSystem for Linear {
        fn rhs(&mut self, y: &[f64], ydot: &mut [f64]) -> bool {
            self.evals += 1;
            for (i, yd) in ydot[..self.n].iter_mut().enumerate() {
                *yd = (0..self.n).map(|j| self.a[i * self.n + j] * y[j]).sum();
            }
            true
        }
    }

    /// Radiative cooling dT/dt = -c T^4: T(t) = (T0^-3 + 3 c t)^(-1/3).
    struct Cooling {
        c: f64,
    }

    impl OneStepSystem for Cooling {
        fn rhs(&mut self, y: &[f64], ydot: &mut [f64]) -> bool {
            if y[0].is_nan() || y[0] <= 0.0 {
                return false;
            }
            ydot[0] = -self.c * y[0].powi(4);
            true
        }
    }

    fn integrate<S: OneStepSystem>(
        sys: &mut S,
        y0: &[f64],
        t_end: f64,
        rtol: f64,
        atol: f64,
    ) -> (Vec<f64>, Ros3Stats) {
        let n = y0.len();
        let mut r = Ros3::new(n, Ros3Options::new(n, rtol, atol)).unwrap();
        let (mut t, mut y, mut f) = (0.0, y0.to_vec(), vec![0.0; n]);
        assert!(sys.rhs(&y, &mut f));
        while t < t_end {
            r.step(sys, &mut t, &mut y, &mut f, t_end).unwrap();
        }
        assert_eq!(t, t_end);
        (y, r.stats())
    }

    /// Fixed steps (a huge tolerance accepts every step) on y' = -y: the global error falls
    /// as h^3.
    #[test]
    fn third_order_convergence_on_the_exponential() {
        let mut errs = Vec::new();
        for steps in [10usize, 20, 40, 80] {
            let mut sys = Linear {
                a: vec![-1.0],
                n: 1,
                evals: 0,
            };
            let mut r = Ros3::new(1, Ros3Options::new(1, 0.5, 1e6)).unwrap();
            let h = 1.0 / steps as f64;
            let (mut t, mut y, mut f) = (0.0, vec![1.0], vec![-1.0]);
            for k in 0..steps {
                r.set_next_step(h);
                r.step(&mut sys, &mut t, &mut y, &mut f, (k + 1) as f64 * h)
                    .unwrap();
            }
            errs.push((y[0] - (-1.0f64).exp()).abs());
        }
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 3.0).abs() < 0.15, "order {order}, errors {errs:?}");
        }
    }

    /// The Prothero-Robinson problem y' = -L (y - g(t)) + g'(t), g = sin: the exact solution
    /// from y(0) = g(0) is g for every L.
    struct ProtheroRobinson {
        l: f64,
    }

    impl OneStepSystem for ProtheroRobinson {
        fn rhs(&mut self, _y: &[f64], _ydot: &mut [f64]) -> bool {
            unreachable!("not autonomous: rhs_at is used")
        }
        fn rhs_at(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> bool {
            ydot[0] = -self.l * (y[0] - t.sin()) + t.cos();
            true
        }
        fn is_autonomous(&self) -> bool {
            false
        }
    }

    fn prothero_robinson_error(l: f64, steps: usize) -> f64 {
        let mut sys = ProtheroRobinson { l };
        let mut r = Ros3::new(1, Ros3Options::new(1, 0.5, 1e6)).unwrap();
        let h = 1.0 / steps as f64;
        let (mut t, mut y, mut f) = (0.0, vec![0.0], vec![0.0]);
        assert!(sys.rhs_at(0.0, &y, &mut f));
        for k in 0..steps {
            r.set_next_step(h);
            r.step(&mut sys, &mut t, &mut y, &mut f, (k + 1) as f64 * h)
                .unwrap();
        }
        (y[0] - 1.0f64.sin()).abs()
    }

    /// Non-autonomous systems: fixed steps on the non-stiff Prothero-Robinson problem
    /// converge at third order (the stage times and the gamma_i h df/dt terms are right; without
    /// them the method drops to first order), and on the stiff one (L = 1e6) the error is
    /// O(h^2) (Rosenbrock methods' order reduction on stiff forcing), far below h.
    #[test]
    fn non_autonomous_systems_keep_the_order() {
        let errs: Vec<f64> = [10usize, 20, 40, 80]
            .iter()
            .map(|&n| prothero_robinson_error(1.0, n))
            .collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 3.0).abs() < 0.25, "order {order}, errors {errs:?}");
        }
        let stiff: Vec<f64> = [10usize, 20, 40]
            .iter()
            .map(|&n| prothero_robinson_error(1e6, n))
            .collect();
        for (e, n) in stiff.iter().zip([10.0, 20.0, 40.0]) {
            assert!(*e < 0.1 / (n * n), "stiff: error {e} with h = 1/{n}");
        }
        let order = (stiff[0] / stiff[2]).log2() / 2.0;
        assert!(order > 1.8, "stiff: order {order}, errors {stiff:?}");
    }

    /// A stiff linear system (eigenvalues -1 and -1e6) with its exact solution: the tolerance
    /// is met, and the fast mode does not force tiny steps (L-stability).
    #[test]
    fn stiff_linear_system_meets_the_tolerance_with_large_steps() {
        // y1' = -y1, y2' = (L - 1) y1 - L y2 with L = 1e6, y(0) = (1, 0):
        // y1 = e^-t, y2 = e^-t - e^(-L t).
        let l = 1e6;
        let mut sys = Linear {
            a: vec![-1.0, 0.0, l - 1.0, -l],
            n: 2,
            evals: 0,
        };
        let (y, stats) = integrate(&mut sys, &[1.0, 0.0], 5.0, 1e-8, 1e-12);
        let e = (-5.0f64).exp();
        assert!((y[0] - e).abs() < 2e-7 * e, "y1 {} vs {e}", y[0]);
        assert!((y[1] - e).abs() < 2e-7 * e, "y2 {} vs {e}", y[1]);
        assert!(stats.steps < 2000, "{stats:?}");
        assert!(stats.rejected < stats.steps / 5 + 5, "{stats:?}");
    }

    /// Radiative cooling against its closed form, at two tolerances: the error follows the
    /// tolerance.
    #[test]
    fn radiative_cooling_matches_the_closed_form() {
        let c = 0.8 * 5.670374419e-8 * 2.0 / 41.0;
        let exact = |t: f64| (1000f64.powi(-3) + 3.0 * c * t).powf(-1.0 / 3.0);
        for (rtol, bound) in [(1e-6, 2e-5), (1e-9, 2e-8)] {
            let mut sys = Cooling { c };
            let (y, stats) = integrate(&mut sys, &[1000.0], 600.0, rtol, 1e-9);
            let rel = (y[0] - exact(600.0)).abs() / exact(600.0);
            assert!(
                rel < bound,
                "rtol {rtol}: relative error {rel:e}, {stats:?}"
            );
        }
    }

    /// The work on the radiative-cooling problem, pinned: a change of the step control or
    /// the coefficients shows here first (update the numbers only for an intended change).
    #[test]
    fn solver_statistics_snapshot() {
        let c = 0.8 * 5.670374419e-8 * 2.0 / 41.0;
        let (_, st) = integrate(&mut Cooling { c }, &[1000.0], 600.0, 1e-9, 1e-9);
        let got = (st.steps, st.rejected, st.rhs_evals, st.jacobians);
        // steps, rejected attempts, RHS evaluations (Jacobian 1 + stage 1 + end point 1 per
        // step, + 1 per rejection), Jacobians (one per step).
        assert_eq!(got, (1878, 2, 5636, 1878));
    }

    /// A step that leaves the domain (T < 0 from a too-large first step) is retried smaller;
    /// an impossible one is an error naming the cause, not a panic.
    #[test]
    fn domain_failures_retry_then_report() {
        let mut sys = Cooling { c: 1.0 };
        let mut r = Ros3::new(1, Ros3Options::new(1, 1e-6, 1e-9)).unwrap();
        let (mut t, mut y, mut f) = (0.0, vec![10.0], vec![-1e4]);
        r.set_next_step(10.0);
        r.step(&mut sys, &mut t, &mut y, &mut f, 10.0).unwrap();
        assert!(y[0] > 0.0 && t > 0.0);
        struct Never;
        impl OneStepSystem for Never {
            fn rhs(&mut self, y: &[f64], ydot: &mut [f64]) -> bool {
                ydot[0] = -1.0;
                y[0] == 1.0
            }
        }
        let mut r = Ros3::new(1, Ros3Options::new(1, 1e-6, 1e-9)).unwrap();
        let (mut t, mut y, mut f) = (0.0, vec![1.0], vec![-1.0]);
        let e = r.step(&mut Never, &mut t, &mut y, &mut f, 1.0).unwrap_err();
        assert!(e.message.contains("right-hand side failed"), "{e}");
        assert_eq!(
            (t, y[0]),
            (0.0, 1.0),
            "a failed step leaves the state alone"
        );
    }

    /// A decay with a quadrature of it: y' = -y, q' = y^2,
    /// q(t) = (1 - e^(-2t)) / 2. Declaring q a quadrature (no Jacobian column, block solve)
    /// gives the same answer as differencing it.
    struct WithQuadrature {
        declare: bool,
    }

    impl OneStepSystem for WithQuadrature {
        fn rhs(&mut self, y: &[f64], ydot: &mut [f64]) -> bool {
            ydot[0] = -y[0];
            ydot[1] = y[0] * y[0];
            true
        }
        fn coupled_states(&self) -> usize {
            if self.declare {
                1
            } else {
                usize::MAX
            }
        }
    }

    #[test]
    fn quadrature_states_are_solved_by_blocks() {
        let exact = (1.0 - (-6.0f64).exp()) / 2.0;
        let (a, sa) = integrate(
            &mut WithQuadrature { declare: true },
            &[1.0, 0.0],
            3.0,
            1e-9,
            1e-12,
        );
        let (b, sb) = integrate(
            &mut WithQuadrature { declare: false },
            &[1.0, 0.0],
            3.0,
            1e-9,
            1e-12,
        );
        assert!((a[1] - exact).abs() < 1e-8, "q = {}, exact {exact}", a[1]);
        assert!((a[0] - (-3.0f64).exp()).abs() < 1e-8 * (-3.0f64).exp() * 10.0);
        assert!(
            (a[1] - b[1]).abs() < 1e-12 && (a[0] - b[0]).abs() < 1e-12,
            "{a:?} {b:?}"
        );
        assert_eq!(sa.steps, sb.steps);
        assert!(sa.rhs_evals < sb.rhs_evals, "one column less to difference");
    }

    #[test]
    fn bad_options_are_refused() {
        assert!(Ros3::new(0, Ros3Options::new(0, 1e-6, 1e-9)).is_err());
        assert!(Ros3::new(1, Ros3Options::new(2, 1e-6, 1e-9)).is_err());
        assert!(Ros3::new(1, Ros3Options::new(1, 0.0, 1e-9)).is_err());
        assert!(Ros3::new(1, Ros3Options::new(1, 1e-6, f64::NAN)).is_err());
    }

    #[test]
    fn first_time_bisects_to_the_crossing() {
        let t = first_time(0.0, 2.0, |t| t * t >= 2.0);
        assert!((t - 2f64.sqrt()).abs() < 1e-15 && t * t >= 2.0, "{t}");
        // True from t0 on: the bisection closes in on t0; true only at t1: t1.
        assert!(first_time(0.0, 1.0, |_| true) < 1e-50);
        assert_eq!(first_time(0.0, 1.0, |t| t >= 1.0), 1.0);
    }

    #[test]
    fn hermite_reproduces_cubics() {
        let p = |t: f64| 2.0 * t * t * t - t * t + 3.0 * t - 1.0;
        let dp = |t: f64| 6.0 * t * t - 2.0 * t + 3.0;
        let (t0, t1) = (0.5, 2.0);
        for t in [0.5, 0.7, 1.3, 2.0] {
            let (v, d) = hermite(t0, t1, p(t0), p(t1), dp(t0), dp(t1), t);
            assert!(
                (v - p(t)).abs() < 1e-12 && (d - dp(t)).abs() < 1e-12,
                "t = {t}"
            );
        }
    }
}
