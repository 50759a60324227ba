//! The work budget of one driver call (an FMU's `fmi2DoStep`): at most a fixed number of
//! accepted internal steps between two communication points, so that every call returns in
//! bounded time, whatever the inputs and tolerances (steps, never seconds: the outcome does not
//! depend on the machine).

use std::fmt;

/// Counts the internal steps of one call that integrates from `from` to `to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBudget {
    from: f64,
    to: f64,
    max_steps: u64,
    used: u64,
}

/// The budget of a call ran out: the step [from, to] needed more than `max_steps` internal
/// steps; the integrator had reached `t` with the step size `h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBudgetExceeded {
    pub from: f64,
    pub to: f64,
    pub max_steps: u64,
    pub t: f64,
    pub h: f64,
}

impl fmt::Display for StepBudgetExceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the step [{}, {}] needed more than {} internal steps: the integrator had reached t = {} with step size {:e} (take shorter communication steps, or loosen the tolerances)",
            self.from, self.to, self.max_steps, self.t, self.h
        )
    }
}

impl std::error::Error for StepBudgetExceeded {}

impl StepBudget {
    /// A budget of `max_steps` internal steps for integrating from `from` to `to`.
    pub fn new(from: f64, to: f64, max_steps: u64) -> Self {
        Self {
            from,
            to,
            max_steps,
            used: 0,
        }
    }

    /// Charges one internal step about to be taken at `t` with step size `h`: an error once
    /// the call has taken `max_steps` steps.
    pub fn charge(&mut self, t: f64, h: f64) -> Result<(), StepBudgetExceeded> {
        if self.used >= self.max_steps {
            return Err(StepBudgetExceeded {
                from: self.from,
                to: self.to,
                max_steps: self.max_steps,
                t,
                h,
            });
        }
        self.used += 1;
        Ok(())
    }

    /// The steps charged so far.
    pub fn used(&self) -> u64 {
        self.used
    }
}

/// Runs `call` on `model` all or nothing: on an error `model` is put back as it was before
/// (`save` before the call, `restore` after a failure), so that a failed call changes nothing.
pub fn all_or_nothing<M, S, T, E>(
    model: &mut M,
    save: impl Fn(&M) -> S,
    restore: impl Fn(&mut M, &S) -> Result<(), E>,
    call: impl FnOnce(&mut M) -> Result<T, E>,
) -> Result<T, E> {
    let before = save(model);
    let result = call(model);
    if result.is_err() {
        restore(model, &before)?;
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_refuses_the_step_after_the_last_one_with_a_message() {
        let mut b = StepBudget::new(0.0, 0.1, 2);
        assert_eq!(b.charge(0.0, 0.01), Ok(()));
        assert_eq!(b.charge(0.01, 0.02), Ok(()));
        let e = b.charge(0.03, 0.04).unwrap_err();
        assert_eq!(b.used(), 2);
        assert_eq!(
            e.to_string(),
            "the step [0, 0.1] needed more than 2 internal steps: the integrator had reached t = 0.03 with step size 4e-2 (take shorter communication steps, or loosen the tolerances)"
        );
    }
}
