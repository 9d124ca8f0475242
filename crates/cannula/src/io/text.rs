//! Numbers and comments for people to read, as every command writes them in summaries and in
//! the comment lines of the files it writes (`plan -o`, `optimize -o`, `design -o`); the CLI
//! and the Python package share them, so that a file written from either is the same text.

/// `# …` lines, one per comment (control characters made spaces, so that a comment cannot
/// end its line), then `body`.
pub fn commented(comments: &[String], body: &str) -> String {
    let mut out = String::new();
    for c in comments {
        out.push_str("# ");
        out.push_str(&c.replace(|c: char| c.is_control(), " "));
        out.push('\n');
    }
    out.push_str(body);
    out
}

/// `x` with `decimals` decimals, without a minus sign on a value that rounds to zero.
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_owned()
    } else {
        s
    }
}

/// A length in metres for people to read, to three significant digits in the unit that
/// suits it: `2.47 mm`, `31.2 µm`, `4.05 nm`; from 1 m up in metres (`1.25 m`), and below
/// 1 nm in SI metres with an exponent (`3.1e-13 m`). Zero is `0 m`.
pub fn reading_length(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x} m");
    }
    if x == 0.0 {
        return "0 m".to_owned();
    }
    // Round to three significant digits first, so that 0.9996 mm reads 1.00 mm.
    let r: f64 = format!("{x:.2e}").parse().unwrap_or(x);
    let a = r.abs();
    let (value, unit) = if a >= 1.0 {
        (r, "m")
    } else if a >= 1e-3 {
        (r * 1e3, "mm")
    } else if a >= 1e-6 {
        (r * 1e6, "µm")
    } else if a >= 1e-9 {
        (r * 1e9, "nm")
    } else {
        return format!("{x:.1e} m");
    };
    let v = value.abs();
    let decimals = if v >= 100.0 {
        0
    } else if v >= 10.0 {
        1
    } else {
        2
    };
    format!("{} {unit}", fixed(value, decimals))
}

#[cfg(test)]
mod tests {
    use super::{commented, fixed, reading_length};

    #[test]
    fn lengths_read_in_a_sensible_unit() {
        assert_eq!(reading_length(0.0), "0 m");
        assert_eq!(reading_length(2.4712e-3), "2.47 mm");
        assert_eq!(reading_length(0.1), "100 mm");
        assert_eq!(reading_length(0.0785), "78.5 mm");
        assert_eq!(reading_length(31.24e-6), "31.2 µm");
        assert_eq!(reading_length(0.99996e-3), "1.00 mm");
        assert_eq!(reading_length(4.049e-9), "4.05 nm");
        assert_eq!(reading_length(3.14e-13), "3.1e-13 m");
        assert_eq!(reading_length(1.25), "1.25 m");
        assert_eq!(reading_length(-2.0e-3), "-2.00 mm");
    }

    #[test]
    fn fixed_has_no_negative_zero() {
        assert_eq!(fixed(-1e-9, 3), "0.000");
        assert_eq!(fixed(-0.0, 2), "0.00");
        assert_eq!(fixed(-0.5, 1), "-0.5");
        assert_eq!(fixed(12.34567, 3), "12.346");
    }

    #[test]
    fn comments_stay_on_their_lines() {
        let text = commented(&["a\nb".into(), "c".into()], "body\n");
        assert_eq!(text, "# a b\n# c\nbody\n");
    }
}
