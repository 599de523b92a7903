//! Parameters as a model validates them: the variable with its declared bounds, and the one
//! place that turns a bound violation into a refusal message.

use crate::{Kind, Variable};

/// A parameter row: its FMI variable and whether its lower bound is strict.
///
/// FMI 2.0 declares only inclusive bounds, so a strict bound (`> 0`) is declared as `min = 0`:
/// the importer may set the bound itself, and the model refuses it when it validates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    pub variable: Variable,
    /// True if the value must exceed the declared `min`.
    pub min_exclusive: bool,
}

impl Parameter {
    pub const fn of(variable: Variable) -> Self {
        Parameter {
            variable,
            min_exclusive: false,
        }
    }

    /// Inclusive lower bound (`min` in modelDescription.xml).
    pub const fn min(mut self, value: f64) -> Self {
        self.variable = self.variable.min(value);
        self.min_exclusive = false;
        self
    }

    /// Strict lower bound: declared as `min`, refused by [`Parameter::check`] when equal.
    pub const fn above(mut self, value: f64) -> Self {
        self.variable = self.variable.min(value);
        self.min_exclusive = true;
        self
    }

    /// Inclusive upper bound (`max` in modelDescription.xml).
    pub const fn max(mut self, value: f64) -> Self {
        self.variable = self.variable.max(value);
        self
    }

    pub const fn name(&self) -> &'static str {
        self.variable.name
    }

    /// The SI unit, empty for dimensionless ("1") and non-Real parameters.
    pub fn unit(&self) -> &'static str {
        match self.variable.kind {
            Kind::Real { unit, .. } if unit != "1" => unit,
            _ => "",
        }
    }

    /// `name = value unit`, as a refusal message quotes the parameter.
    pub fn show(&self, value: f64) -> String {
        format!("{} = {}", self.name(), self.quantity(value))
    }

    /// `value unit` (an Integer as an integer).
    pub fn quantity(&self, value: f64) -> String {
        let number = match self.variable.kind {
            Kind::Real { .. } => number(value),
            _ => format!("{}", value as i64),
        };
        match self.unit() {
            "" => number,
            unit => format!("{number} {unit}"),
        }
    }

    /// The declared (min, max), Integer bounds as numbers.
    fn bounds(&self) -> (Option<f64>, Option<f64>) {
        match self.variable.kind {
            Kind::Real { min, max, .. } => (min, max),
            Kind::Integer { min, max, .. } => (min.map(f64::from), max.map(f64::from)),
            Kind::Enumeration { .. } | Kind::Boolean { .. } => (None, None),
        }
    }

    /// Refuses a non-finite value and one outside the declared bounds, with a message that
    /// names the parameter, the value and the bound.
    pub fn check(&self, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!("{} must be finite", self.show(value)));
        }
        let (min, max) = self.bounds();
        let low_ok = match min {
            Some(m) if self.min_exclusive => value > m,
            Some(m) => value >= m,
            None => true,
        };
        let high_ok = max.is_none_or(|m| value <= m);
        if low_ok && high_ok {
            return Ok(());
        }
        let open = if self.min_exclusive { "(" } else { "[" };
        let bound = match (min, max) {
            (Some(lo), Some(hi)) => format!("lie in {open}{}, {}]", number(lo), number(hi)),
            (Some(lo), None) if self.min_exclusive => format!("be > {}", number(lo)),
            (Some(lo), None) => format!("be >= {}", number(lo)),
            (None, Some(hi)) => format!("be <= {}", number(hi)),
            (None, None) => unreachable!("a value without bounds is in bounds"),
        };
        Err(format!("{} must {bound}", self.show(value)))
    }
}

/// A number as it reads best in a message: plain in [1e-3, 1e6), exponent notation otherwise.
pub fn number(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A model's field that holds one parameter's value: a Real (`f64`), an Integer (`i32`), or an
/// enumeration type of the model. A table's parameter-access macro converts through it, so
/// that one generic match arm serves every kind.
pub trait ParameterValue: Copy {
    fn real(self) -> Option<f64> {
        None
    }
    fn integer(self) -> Option<i32> {
        None
    }
    fn from_real(_value: f64) -> Option<Self> {
        None
    }
    /// `None` for a value that is not one of the type's (an unknown enumeration item).
    fn from_integer(_value: i32) -> Option<Self> {
        None
    }
    /// The value of `variable`'s start.
    fn from_start(variable: &Variable) -> Option<Self> {
        match variable.start_real() {
            Some(x) => Self::from_real(x),
            None => variable.start_integer().and_then(Self::from_integer),
        }
    }
}

/// A parameter's field behind its value reference, whatever its type: what a table's
/// parameter-access macro hands out, so that one match on the value reference serves every
/// kind and every direction.
pub trait ParameterSlot {
    fn get_real(&self) -> Option<f64>;
    fn get_integer(&self) -> Option<i32>;
    /// Stores `value` if it converts to the field's type; false (field unchanged) otherwise.
    fn set_real(&mut self, value: f64) -> bool;
    /// Stores `value` if it converts to the field's type; false (field unchanged) otherwise.
    fn set_integer(&mut self, value: i32) -> bool;
}

impl<T: ParameterValue> ParameterSlot for T {
    fn get_real(&self) -> Option<f64> {
        self.real()
    }
    fn get_integer(&self) -> Option<i32> {
        self.integer()
    }
    fn set_real(&mut self, value: f64) -> bool {
        T::from_real(value).map(|v| *self = v).is_some()
    }
    fn set_integer(&mut self, value: i32) -> bool {
        T::from_integer(value).map(|v| *self = v).is_some()
    }
}

/// Implements [`ParameterValue`] for a model's enumeration type from its items' values,
/// `enumeration_value!(Coupling { Standalone = COUPLING_STANDALONE, ... })`.
#[macro_export]
macro_rules! enumeration_value {
    ($ty:ty { $($variant:ident = $value:path),* $(,)? }) => {
        impl $crate::ParameterValue for $ty {
            fn integer(self) -> Option<i32> {
                Some(match self {
                    $(Self::$variant => $value,)*
                })
            }
            fn from_integer(value: i32) -> Option<Self> {
                [$((Self::$variant, $value)),*]
                    .into_iter()
                    .find(|&(_, v)| v == value)
                    .map(|(item, _)| item)
            }
        }
    };
}

impl ParameterValue for f64 {
    fn real(self) -> Option<f64> {
        Some(self)
    }
    fn from_real(value: f64) -> Option<Self> {
        Some(value)
    }
}

impl ParameterValue for i32 {
    fn integer(self) -> Option<i32> {
        Some(self)
    }
    fn from_integer(value: i32) -> Option<Self> {
        Some(value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::build::parameter;

    #[test]
    fn messages_name_parameter_value_and_bound() {
        let p = Parameter::of(parameter(0, "a.mass", "kg", "", 1.0, "")).above(0.0);
        assert_eq!(p.check(0.0).unwrap_err(), "a.mass = 0 kg must be > 0");
        assert!(p.check(1e-300).is_ok());
        assert_eq!(
            p.check(f64::NAN).unwrap_err(),
            "a.mass = NaN kg must be finite"
        );
        let n = Parameter::of(parameter(1, "n", "1", "", 1.1, ""))
            .min(1.0)
            .max(1.67);
        assert_eq!(n.check(0.5).unwrap_err(), "n = 0.5 must lie in [1, 1.67]");
        assert!(n.check(1.0).is_ok() && n.check(1.67).is_ok());
        let p = Parameter::of(parameter(2, "p", "Pa", "", 1.0, "")).min(0.0);
        assert_eq!(p.check(-3e6).unwrap_err(), "p = -3e6 Pa must be >= 0");
    }
}
