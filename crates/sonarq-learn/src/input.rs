//! The checks every learner makes on what it is given: the input's length and finiteness, and
//! the reward's finiteness.

use crate::error::{LearnError, Result};

/// Checks that every element of `x` is finite (the error names the first that is not).
pub fn check_finite(x: &[f64]) -> Result<()> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(LearnError::NonFiniteInput { index, value: x[index] }),
        None => Ok(()),
    }
}

/// Checks that `x` has `n_inputs` elements.
pub(crate) fn check_length(x: &[f64], n_inputs: usize) -> Result<()> {
    if x.len() == n_inputs {
        Ok(())
    } else {
        Err(LearnError::InputLength { expected: n_inputs, got: x.len() })
    }
}

/// Checks the input's length and finiteness.
pub(crate) fn check_input(x: &[f64], n_inputs: usize) -> Result<()> {
    check_length(x, n_inputs)?;
    check_finite(x)
}

/// Checks that a reward is finite.
pub(crate) fn check_reward(reward: f64) -> Result<()> {
    if reward.is_finite() {
        Ok(())
    } else {
        Err(LearnError::OutOfRange { what: "reward", value: reward.to_string(), reason: "must be finite" })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_check_names_what_is_wrong() {
        assert!(matches!(check_length(&[0.0; 3], 4), Err(LearnError::InputLength { expected: 4, got: 3 })));
        let err = check_input(&[0.0, f64::NAN], 2).unwrap_err();
        assert!(matches!(err, LearnError::NonFiniteInput { index: 1, .. }), "{err}");
        assert!(check_input(&[0.0; 2], 3).is_err(), "the length is checked first");
        assert!(check_reward(f64::NEG_INFINITY).unwrap_err().to_string().contains("reward"));
        check_input(&[1.0, -1.0], 2).unwrap();
        check_reward(-1.0).unwrap();
    }
}
