//! The Integer parameters that choose a mode (`criterion`, `tendon`, `foot_load`, ...): one
//! `TryFrom<i32>` for all of them, whose refusal names the parameter, the value and the
//! choices (the FMU logs it as it is).

/// `TryFrom<i32>` for a mode enum: each listed Integer maps to its variant, any other is
/// refused with `"<param> = <value>: <choices>"`.
macro_rules! integer_choices {
    ($ty:ident, $param:literal, $choices:literal, { $($v:literal => $variant:ident),+ $(,)? }) => {
        impl TryFrom<i32> for $ty {
            type Error = String;
            fn try_from(v: i32) -> Result<Self, String> {
                match v {
                    $($v => Ok($ty::$variant),)+
                    _ => Err(format!(concat!($param, " = {}: ", $choices), v)),
                }
            }
        }
        impl $crate::choices::IntegerChoice for $ty {
            fn get(&self) -> i32 {
                *self as i32
            }
            fn set(&mut self, x: i32) -> Result<(), String> {
                *self = Self::try_from(x)?;
                Ok(())
            }
        }
    };
}
pub(crate) use integer_choices;

/// A choice held as an Integer: read as its code, set from one (refused with why).
pub trait IntegerChoice {
    fn get(&self) -> i32;
    fn set(&mut self, x: i32) -> Result<(), String>;
}

/// A switch: 0 off, 1 on.
impl IntegerChoice for bool {
    fn get(&self) -> i32 {
        *self as i32
    }
    fn set(&mut self, x: i32) -> Result<(), String> {
        *self = match x {
            0 => false,
            1 => true,
            _ => return Err(format!("{x}: 0 or 1")),
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::analysis::{Criterion, TendonMode};
    use crate::capacity::CapacityMode;
    use crate::fatigue::FatigueModel;
    use crate::leg::{Derivatives, Exertion, FootLoad, MotionInput};

    /// Every choice maps to the variant with that discriminant; a value outside is refused
    /// with the message the FMU has always logged.
    #[test]
    fn choices_round_trip_and_refusals_name_the_parameter() {
        fn check<T: TryFrom<i32, Error = String>>(
            discriminant: fn(T) -> i32,
            valid: std::ops::RangeInclusive<i32>,
            bad: i32,
            message: &str,
        ) {
            for v in valid {
                let t = T::try_from(v).unwrap_or_else(|e| panic!("{v}: {e}"));
                assert_eq!(discriminant(t), v);
            }
            assert_eq!(T::try_from(bad).err().as_deref(), Some(message));
        }
        check(
            |t: FatigueModel| t as i32,
            0..=2,
            3,
            "fatigue_model = 3: 0 (none), 1 (Giat pH) or 2 (three-compartment)",
        );
        check(
            |t: Derivatives| t as i32,
            0..=1,
            2,
            "derivatives = 2: 0 (inputs) or 1 (estimated)",
        );
        check(
            |t: Exertion| t as i32,
            0..=2,
            -1,
            "exertion = -1: 0 (task), 1 (maximal torque) or 2 (maximal acceleration)",
        );
        check(
            |t: MotionInput| t as i32,
            0..=1,
            2,
            "motion_input = 2: 0 (joints) or 1 (foot contact)",
        );
        check(|t: FootLoad| t as i32, 0..=2, 3, "foot_load = 3: 0 (inputs), 1 (chosen by the leg, the static optimisation's criterion) or 2 (chosen by the leg, minimal joint torques)");
        check(|t: Criterion| t as i32, 1..=6, 0, "criterion = 0: 1 to 6");
        check(
            |t: TendonMode| t as i32,
            0..=1,
            2,
            "tendon = 2: 0 (rigid) or 1 (compliant)",
        );
        check(
            |t: CapacityMode| t as i32,
            0..=1,
            2,
            "capacity_mode = 2: 0 (others free) or 1 (keep the task)",
        );
    }
}
