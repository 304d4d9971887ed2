//! Numbers for tables and reports, with significant digits suited to what they measure.
//!
//! [`sig`] rounds to a number of significant digits and drops trailing zeros after the
//! decimal point (`115.833333` with 4 digits is `115.8`, `56.0` with 3 digits is `56`);
//! very small or very large magnitudes use exponent form (`1.23e-7`). [`Quantity`] names
//! the digits used for each kind of quantity, so that every table of crashkit shows, say, a
//! time with the same precision.

/// Magnitudes from this value (inclusive) up to [`FIXED_MAX`] are written in fixed notation.
const FIXED_MIN: f64 = 1e-3;
/// Magnitudes from this value on are written in exponent form.
const FIXED_MAX: f64 = 1e6;

/// What a number measures; picks the significant digits of [`Quantity::format`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Times and durations (ms, s): 4 digits (`115.8` ms).
    Time,
    /// Speeds and velocity changes (km/h, m/s): 3 digits (`56`, `27.5`).
    Speed,
    /// Accelerations (g, m/s²) and angular velocities: 3 digits (`38.4` g).
    Acceleration,
    /// Forces, deflections, lengths, masses, strains: 3 digits (`4.52` kN, `0.0231`).
    Measure,
    /// Probabilities and risks in \[0, 1\]: 3 digits (`0.0123`).
    Probability,
    /// Percentages: 3 digits (`27.5` %).
    Percent,
    /// Injury criteria (HIC, BrIC) and rating scores: 4 digits (`1234`, `0.8531`).
    Criterion,
    /// Anything else (counts, weights, parameters): 4 digits.
    Other,
}

impl Quantity {
    /// The significant digits this quantity is shown with.
    pub fn digits(self) -> usize {
        match self {
            Quantity::Time | Quantity::Criterion | Quantity::Other => 4,
            Quantity::Speed
            | Quantity::Acceleration
            | Quantity::Measure
            | Quantity::Probability
            | Quantity::Percent => 3,
        }
    }

    /// `x` with this quantity's significant digits (see [`sig`]).
    pub fn format(self, x: f64) -> String {
        sig(x, self.digits())
    }
}

/// `x` rounded to `digits` significant digits (at least 1), trailing zeros after the
/// decimal point dropped. Fixed notation for magnitudes in \[1e-3, 1e6), exponent form
/// outside (`1.5e-5`, `2.35e7`); zero is `0`, non-finite values are `NaN`, `inf`, `-inf`.
pub fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let digits = digits.max(1);
    if x == 0.0 {
        return "0".into();
    }
    let r = round_sig(x, digits);
    if !(FIXED_MIN..FIXED_MAX).contains(&r.abs()) {
        return exponent_form(r, digits);
    }
    let exp = r.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - exp).max(0) as usize;
    let s = trim_zeros(format!("{r:.decimals$}"));
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// `x` rounded to `digits` significant digits, as a number.
fn round_sig(x: f64, digits: usize) -> f64 {
    // the text round trip avoids the error of multiplying by powers of ten
    format!("{x:.prec$e}", prec = digits - 1).parse().unwrap_or(x)
}

fn exponent_form(x: f64, digits: usize) -> String {
    let s = format!("{x:.prec$e}", prec = digits - 1);
    match s.split_once('e') {
        Some((mantissa, exp)) => format!("{}e{exp}", trim_zeros(mantissa.to_string())),
        None => s,
    }
}

/// Drops trailing zeros after a decimal point, and the point itself if nothing follows.
fn trim_zeros(s: String) -> String {
    if !s.contains('.') {
        return s;
    }
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_to_significant_digits_and_drops_trailing_zeros() {
        assert_eq!(sig(115.833333, 4), "115.8");
        assert_eq!(sig(56.0, 3), "56");
        assert_eq!(sig(27.5, 3), "27.5");
        assert_eq!(sig(0.0123456, 3), "0.0123");
        assert_eq!(sig(1234.56, 4), "1235");
        assert_eq!(sig(123456.0, 3), "123000");
        assert_eq!(sig(-4.5678, 3), "-4.57");
        assert_eq!(sig(0.10, 3), "0.1");
    }

    #[test]
    fn rounding_up_to_the_next_decade_keeps_the_digits() {
        assert_eq!(sig(9.9996, 4), "10");
        assert_eq!(sig(0.99996, 3), "1");
        assert_eq!(sig(999_999.7, 4), "1e6");
    }

    #[test]
    fn tiny_and_huge_magnitudes_use_exponent_form() {
        assert_eq!(sig(1.5e-5, 3), "1.5e-5");
        assert_eq!(sig(2.3456e7, 3), "2.35e7");
        assert_eq!(sig(-1e-9, 2), "-1e-9");
        assert_eq!(sig(0.001, 3), "0.001");
    }

    #[test]
    fn zero_negative_zero_and_non_finite() {
        assert_eq!(sig(0.0, 3), "0");
        assert_eq!(sig(-0.0, 3), "0");
        assert_eq!(sig(-0.00049, 1), "-5e-4");
        assert_eq!(sig(f64::NAN, 3), "NaN");
        assert_eq!(sig(f64::INFINITY, 3), "inf");
        assert_eq!(sig(f64::NEG_INFINITY, 3), "-inf");
        assert_eq!(sig(3.0, 0), "3");
    }

    #[test]
    fn quantities_have_their_digits() {
        assert_eq!(Quantity::Time.format(115.833333), "115.8");
        assert_eq!(Quantity::Speed.format(56.04), "56");
        assert_eq!(Quantity::Probability.format(0.123456), "0.123");
        assert_eq!(Quantity::Criterion.format(0.853149), "0.8531");
        assert_eq!(Quantity::Measure.format(4521.7), "4520");
    }
}
