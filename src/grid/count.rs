//! Counts written as numbers: `10000`, `10_000`, `1e4`, `1.5e3`. The grid's
//! whole numbers (`num`, `row_group_rows`) and the command's `--max-rows`
//! read them alike.

use std::fmt;

/// Why a text is not a count (see [`parse_count`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CountError {
    /// Not a decimal number.
    NotANumber,
    /// Below zero.
    Negative,
    /// A number with a fraction (`1.5`, `1e-3`).
    Fractional,
    /// Above [`u64::MAX`].
    TooLarge,
}

impl fmt::Display for CountError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CountError::NotANumber => {
                "not a number (a count is written as 1000000, 1_000_000 or 1e6)"
            }
            CountError::Negative => "below zero",
            CountError::Fractional => "not a whole number",
            CountError::TooLarge => "above 18446744073709551615, the largest count",
        })
    }
}

/// The count that `text` names, exactly: decimal digits, optionally with
/// underscores between them (`10_000`), a fraction and an exponent, as
/// long as the number they make is a whole one (`1e7`, `1.5e3`, `2.0`).
/// The value is computed from the digits, not through a float, so
/// `12345678901234567e0` is that number and `1.00000000000000001` is not
/// whole. A sign `+` is allowed; `-0` is 0.
///
/// ```
/// use msd_sweep::grid::{CountError, parse_count};
/// assert_eq!(parse_count("1e14"), Ok(100_000_000_000_000));
/// assert_eq!(parse_count("10_000"), Ok(10_000));
/// assert_eq!(parse_count("2.5e1"), Ok(25));
/// assert_eq!(parse_count("2.5"), Err(CountError::Fractional));
/// ```
pub fn parse_count(text: &str) -> Result<u64, CountError> {
    let text = text.trim();
    let (negative, unsigned) = match text.as_bytes().first() {
        Some(b'-') => (true, &text[1..]),
        Some(b'+') => (false, &text[1..]),
        _ => (false, text),
    };
    let (mantissa, exponent) = match unsigned.find(['e', 'E']) {
        Some(at) => (&unsigned[..at], Some(&unsigned[at + 1..])),
        None => (unsigned, None),
    };
    let (whole, fraction) = match mantissa.split_once('.') {
        Some((w, f)) => (w, Some(f)),
        None => (mantissa, None),
    };
    let whole = digits(whole).ok_or(CountError::NotANumber)?;
    let fraction = match fraction {
        // `1.` and `.5` are not numbers in TOML, nor here.
        Some(_) if whole.is_empty() => return Err(CountError::NotANumber),
        Some(f) => digits(f)
            .filter(|d| !d.is_empty())
            .ok_or(CountError::NotANumber)?,
        None => String::new(),
    };
    if whole.is_empty() {
        return Err(CountError::NotANumber);
    }
    let exponent = match exponent {
        Some(e) => exponent_value(e).ok_or(CountError::NotANumber)?,
        None => 0,
    };
    // The value is `significand · 10^scale`.
    let significand = format!("{whole}{fraction}");
    let significand = significand.trim_start_matches('0');
    if significand.is_empty() {
        return Ok(0);
    }
    if negative {
        return Err(CountError::Negative);
    }
    let scale = exponent.saturating_sub(fraction.len() as i64);
    let kept = if scale < 0 {
        let cut = significand
            .len()
            .saturating_sub(scale.unsigned_abs() as usize);
        let (kept, dropped) = significand.split_at(cut);
        if dropped.bytes().any(|b| b != b'0') {
            return Err(CountError::Fractional);
        }
        kept.to_owned()
    } else {
        // u64::MAX has 20 digits.
        if significand.len() as i64 + scale > 20 {
            return Err(CountError::TooLarge);
        }
        format!("{significand}{}", "0".repeat(scale as usize))
    };
    kept.parse().map_err(|_| CountError::TooLarge)
}

/// The decimal digits of `s`, which may have single underscores between
/// digits; `None` for anything else. Empty for an empty `s`.
fn digits(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = String::with_capacity(s.len());
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'0'..=b'9' => out.push(b as char),
            b'_' if i > 0
                && i + 1 < bytes.len()
                && bytes[i - 1].is_ascii_digit()
                && bytes[i + 1].is_ascii_digit() => {}
            _ => return None,
        }
    }
    Some(out)
}

/// An exponent: an optional sign and digits, saturated far beyond any count.
fn exponent_value(e: &str) -> Option<i64> {
    let (sign, rest) = match e.as_bytes().first() {
        Some(b'-') => (-1, &e[1..]),
        Some(b'+') => (1, &e[1..]),
        _ => (1, e),
    };
    let d = digits(rest).filter(|d| !d.is_empty())?;
    let d = d.trim_start_matches('0');
    // Anything beyond 10^6 is far out of range either way.
    let value: i64 = if d.len() > 7 {
        10_000_000
    } else {
        d.parse().unwrap_or(0)
    };
    Some(sign * value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_read_exactly_in_every_form() {
        let ok = [
            ("0", 0),
            ("-0", 0),
            ("+7", 7),
            ("10_000", 10_000),
            ("1e7", 10_000_000),
            ("1E14", 100_000_000_000_000),
            ("1.5e3", 1500),
            ("2.0", 2),
            ("2.50e1", 25),
            ("1_000.000_0e0", 1000),
            ("12345678901234567e0", 12_345_678_901_234_567),
            ("18446744073709551615", u64::MAX),
            ("1844674407370955161.5e1", u64::MAX),
            ("0.0e400", 0),
            ("500e-2", 5),
        ];
        for (text, n) in ok {
            assert_eq!(parse_count(text), Ok(n), "{text}");
        }
        let refused = [
            ("", CountError::NotANumber),
            ("1e", CountError::NotANumber),
            ("1.", CountError::NotANumber),
            (".5", CountError::NotANumber),
            ("1__0", CountError::NotANumber),
            ("_10", CountError::NotANumber),
            ("10_", CountError::NotANumber),
            ("0x10", CountError::NotANumber),
            ("inf", CountError::NotANumber),
            ("1e3x", CountError::NotANumber),
            ("-3", CountError::Negative),
            ("-1e3", CountError::Negative),
            ("1.5", CountError::Fractional),
            ("1e-3", CountError::Fractional),
            ("1.00000000000000001", CountError::Fractional),
            ("18446744073709551616", CountError::TooLarge),
            ("1e20", CountError::TooLarge),
            ("1e99999999999", CountError::TooLarge),
        ];
        for (text, e) in refused {
            assert_eq!(parse_count(text), Err(e), "{text}");
        }
    }
}
