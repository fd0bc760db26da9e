//! SI base-unit exponents for the UnitDefinitions of modelDescription.xml
//! (FMI 2.0 section 2.2.2). A unit symbol is parsed as a product of known
//! symbols with integer exponents, e.g. "m/s2", "kg.m2/s3", "m3/(s.Pa)",
//! "N.s/m", "1/s", "m/s^2"; '/' divides by the factor (or parenthesised
//! group) that follows it. A symbol outside the table makes the whole unit
//! unknown: it is then declared without a BaseUnit, which is legal FMI.

/// Order of the exponents, also the BaseUnit attribute names.
pub const BASE_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// A unit in SI base units: value_SI = factor * value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseUnit {
    pub exponents: [i32; 8],
    pub factor: f64,
}

/// Exponents in the order of BASE_NAMES.
const fn u(exponents: [i32; 8], factor: f64) -> BaseUnit {
    BaseUnit { exponents, factor }
}

/// The symbols the parser knows. Prefixed forms are listed explicitly
/// (a general prefix rule would misread "min" or "mol").
const SYMBOLS: &[(&str, BaseUnit)] = &[
    ("kg", u([1, 0, 0, 0, 0, 0, 0, 0], 1.0)),
    ("g", u([1, 0, 0, 0, 0, 0, 0, 0], 1e-3)),
    ("m", u([0, 1, 0, 0, 0, 0, 0, 0], 1.0)),
    ("mm", u([0, 1, 0, 0, 0, 0, 0, 0], 1e-3)),
    ("s", u([0, 0, 1, 0, 0, 0, 0, 0], 1.0)),
    ("ms", u([0, 0, 1, 0, 0, 0, 0, 0], 1e-3)),
    ("min", u([0, 0, 1, 0, 0, 0, 0, 0], 60.0)),
    ("h", u([0, 0, 1, 0, 0, 0, 0, 0], 3600.0)),
    ("A", u([0, 0, 0, 1, 0, 0, 0, 0], 1.0)),
    ("K", u([0, 0, 0, 0, 1, 0, 0, 0], 1.0)),
    ("mol", u([0, 0, 0, 0, 0, 1, 0, 0], 1.0)),
    ("cd", u([0, 0, 0, 0, 0, 0, 1, 0], 1.0)),
    ("rad", u([0, 0, 0, 0, 0, 0, 0, 1], 1.0)),
    (
        "deg",
        u([0, 0, 0, 0, 0, 0, 0, 1], std::f64::consts::PI / 180.0),
    ),
    (
        "rev",
        u([0, 0, 0, 0, 0, 0, 0, 1], 2.0 * std::f64::consts::PI),
    ),
    ("Hz", u([0, 0, -1, 0, 0, 0, 0, 0], 1.0)),
    ("N", u([1, 1, -2, 0, 0, 0, 0, 0], 1.0)),
    ("Pa", u([1, -1, -2, 0, 0, 0, 0, 0], 1.0)),
    ("bar", u([1, -1, -2, 0, 0, 0, 0, 0], 1e5)),
    ("J", u([1, 2, -2, 0, 0, 0, 0, 0], 1.0)),
    ("W", u([1, 2, -3, 0, 0, 0, 0, 0], 1.0)),
    ("C", u([0, 0, 1, 1, 0, 0, 0, 0], 1.0)),
    ("V", u([1, 2, -3, -1, 0, 0, 0, 0], 1.0)),
    ("Ohm", u([1, 2, -3, -2, 0, 0, 0, 0], 1.0)),
    ("L", u([0, 3, 0, 0, 0, 0, 0, 0], 1e-3)),
];

/// The SI decomposition of `symbol`, or None if any part is unknown.
pub fn base_unit(symbol: &str) -> Option<BaseUnit> {
    let mut p = Parser {
        b: symbol.as_bytes(),
        pos: 0,
        depth: 0,
    };
    let r = p.product()?;
    (p.pos == p.b.len()).then_some(r)
}

struct Parser<'a> {
    b: &'a [u8],
    pos: usize,
    depth: u32,
}

impl Parser<'_> {
    fn peek(&self) -> Option<u8> {
        self.b.get(self.pos).copied()
    }

    fn product(&mut self) -> Option<BaseUnit> {
        let mut acc = self.factor()?;
        while let Some(op) = self.peek() {
            let divide = match op {
                b'.' | b'*' => false,
                b'/' => true,
                _ => break,
            };
            self.pos += 1;
            let f = self.factor()?;
            acc = combine(acc, f, if divide { -1 } else { 1 });
        }
        Some(acc)
    }

    fn factor(&mut self) -> Option<BaseUnit> {
        let base = match self.peek()? {
            b'(' => {
                self.depth += 1;
                if self.depth > 8 {
                    return None;
                }
                self.pos += 1;
                let inner = self.product()?;
                if self.peek()? != b')' {
                    return None;
                }
                self.pos += 1;
                self.depth -= 1;
                inner
            }
            b'1' => {
                self.pos += 1;
                return Some(u([0, 0, 0, 0, 0, 0, 0, 0], 1.0));
            }
            c if c.is_ascii_alphabetic() => {
                let start = self.pos;
                while self.peek().is_some_and(|c| c.is_ascii_alphabetic()) {
                    self.pos += 1;
                }
                let name = std::str::from_utf8(&self.b[start..self.pos]).ok()?;
                SYMBOLS.iter().find(|(s, _)| *s == name)?.1
            }
            _ => return None,
        };
        let exp = self.exponent()?;
        Some(combine(u([0, 0, 0, 0, 0, 0, 0, 0], 1.0), base, exp))
    }

    /// Optional "^", optional "-", digits; no digits means exponent 1.
    fn exponent(&mut self) -> Option<i32> {
        let caret = self.peek() == Some(b'^');
        if caret {
            self.pos += 1;
        }
        let negative = self.peek() == Some(b'-');
        if negative {
            self.pos += 1;
        }
        let start = self.pos;
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        if self.pos == start {
            return if caret || negative { None } else { Some(1) };
        }
        let n: i32 = std::str::from_utf8(&self.b[start..self.pos])
            .ok()?
            .parse()
            .ok()?;
        if n > 12 {
            return None;
        }
        Some(if negative { -n } else { n })
    }
}

fn combine(acc: BaseUnit, f: BaseUnit, power: i32) -> BaseUnit {
    let mut e = acc.exponents;
    for (a, b) in e.iter_mut().zip(f.exponents) {
        *a += b * power;
    }
    BaseUnit {
        exponents: e,
        factor: acc.factor * f.factor.powi(power),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exps(s: &str) -> [i32; 8] {
        base_unit(s)
            .unwrap_or_else(|| panic!("{s} should parse"))
            .exponents
    }

    #[test]
    fn common_units() {
        assert_eq!(exps("m"), [0, 1, 0, 0, 0, 0, 0, 0]);
        assert_eq!(exps("m/s"), [0, 1, -1, 0, 0, 0, 0, 0]);
        assert_eq!(exps("m/s2"), [0, 1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(exps("m/s^2"), [0, 1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(exps("m/s/s"), [0, 1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(exps("rad/s"), [0, 0, -1, 0, 0, 0, 0, 1]);
        assert_eq!(exps("Pa"), [1, -1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(exps("V"), [1, 2, -3, -1, 0, 0, 0, 0]);
        assert_eq!(exps("N"), [1, 1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(exps("m3"), [0, 3, 0, 0, 0, 0, 0, 0]);
        assert_eq!(exps("m3/rad"), [0, 3, 0, 0, 0, 0, 0, -1]);
        assert_eq!(exps("N.s/m"), [1, 0, -1, 0, 0, 0, 0, 0]);
        assert_eq!(exps("m3/(s.Pa)"), [-1, 4, 1, 0, 0, 0, 0, 0]);
        assert_eq!(exps("1/s"), [0, 0, -1, 0, 0, 0, 0, 0]);
        assert_eq!(exps("s-1"), [0, 0, -1, 0, 0, 0, 0, 0]);
        assert_eq!(exps("1"), [0; 8]);
        let bar = base_unit("bar").unwrap();
        assert_eq!(bar.factor, 1e5);
        assert!((base_unit("mm/s").unwrap().factor - 1e-3).abs() < 1e-18);
    }

    #[test]
    fn unknown_or_malformed_units() {
        for s in [
            "",
            "furlong",
            "m/",
            "m^",
            "(m",
            "m)",
            "m2 s",
            "degC",
            "m/s^-",
            "m^99",
            "((((((((((m))))))))))",
        ] {
            assert!(base_unit(s).is_none(), "{s:?}");
        }
    }
}
