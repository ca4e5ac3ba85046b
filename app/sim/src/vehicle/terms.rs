//! Hydrodynamic derivatives as compiled polynomial terms.
//!
//! A vehicle file writes each derivative as `"monomial" = coefficient` under its degree of
//! freedom (`[hydro.Y] "u*v" = -1.0e-1` is Healey's `Yv u v`). At load time each monomial is
//! parsed into factor indices and the coefficient is scaled to SI, so evaluating a term during a
//! step is a handful of multiplications from a factor table filled once per evaluation.

/// Factor index: relative surge velocity u (m/s). v, w, p, q, r follow at 1..=5.
pub const F_U: usize = 0;
/// First magnitude factor `|u|`; `|v|` … `|r|` follow at 7..=11.
pub const F_ABS: usize = 6;
/// Relative speed `U = √(u² + v² + w²)` (m/s).
pub const F_SPEED: usize = 12;
/// `u · ε`, the slipstream factor already multiplied by one `u` (finite at u = 0).
pub const F_U_EPS: usize = 13;
/// The constant 1, used to pad terms to a fixed number of factors.
pub const F_ONE: usize = 14;
/// First fin factor: effective deflection (rad) of fin 0.
pub const F_FIN0: usize = 15;
/// Most fins a vehicle may have.
pub const MAX_FINS: usize = 32;
/// Size of the factor table: a power of two above `F_FIN0 + MAX_FINS`, so that a masked `u8`
/// index is provably in bounds and the hot loop carries no bounds checks.
pub const N_FACTORS: usize = 64;
const FACTOR_MASK: usize = N_FACTORS - 1;
const _: () = assert!(F_FIN0 + MAX_FINS <= N_FACTORS);
/// Most factors in one monomial (after `eps·u` is merged into one factor).
pub const MAX_TERM_FACTORS: usize = 5;

const VELOCITY_NAMES: [&str; 6] = ["u", "v", "w", "p", "q", "r"];

/// One compiled term: `coef · Π factors[i]`, added to generalised force `dof`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// 0..6 for X, Y, Z, K, M, N.
    pub dof: usize,
    /// SI coefficient.
    pub coef: f64,
    /// Factor indices, padded with [`F_ONE`].
    pub factors: [u8; MAX_TERM_FACTORS],
}

/// A parsed monomial, before scaling.
#[derive(Debug, Clone, PartialEq)]
pub struct Monomial {
    /// Factor indices (eps already merged with one u).
    pub factors: Vec<usize>,
    /// Number of velocity factors (linear and angular, magnitudes and U included).
    pub velocity_degree: u32,
    /// Number of angular-rate factors.
    pub angular_degree: u32,
}

/// Parses `"u*r*rudder"`-style monomials. `fins` are the vehicle's fin names in actuator order;
/// `has_slipstream` says whether `eps` is defined.
pub fn parse_monomial(
    text: &str,
    fins: &[String],
    has_slipstream: bool,
) -> Result<Monomial, String> {
    let mut factors = Vec::new();
    let mut velocity_degree = 0;
    let mut angular_degree = 0;
    let mut eps_count = 0;
    for raw in text.split('*') {
        let name = raw.trim();
        if name.is_empty() {
            return Err(format!(
                "monomial `{text}` has an empty factor; write factors joined by `*`"
            ));
        }
        if let Some(i) = VELOCITY_NAMES.iter().position(|v| *v == name) {
            factors.push(F_U + i);
            velocity_degree += 1;
            angular_degree += u32::from(i >= 3);
        } else if let Some(i) = VELOCITY_NAMES.iter().position(|v| format!("|{v}|") == name) {
            factors.push(F_ABS + i);
            velocity_degree += 1;
            angular_degree += u32::from(i >= 3);
        } else if name == "U" {
            factors.push(F_SPEED);
            velocity_degree += 1;
        } else if name == "eps" {
            if !has_slipstream {
                return Err(format!(
                    "monomial `{text}` uses `eps` but the vehicle has no [slipstream] table"
                ));
            }
            eps_count += 1;
        } else if let Some(i) = fins.iter().position(|f| f == name) {
            factors.push(F_FIN0 + i);
        } else {
            return Err(format!(
                "unknown factor `{name}` in monomial `{text}`; expected one of u v w p q r, |u| … |r|, U, eps or a fin name ({})",
                fins.join(", ")
            ));
        }
    }
    if eps_count > 1 {
        return Err(format!("monomial `{text}` uses `eps` more than once"));
    }
    if eps_count == 1 {
        match factors.iter().position(|&f| f == F_U) {
            Some(i) => factors[i] = F_U_EPS,
            None => {
                return Err(format!(
                    "monomial `{text}`: `eps` must be multiplied by `u` (εu stays finite at u = 0)"
                ))
            }
        }
    }
    if factors.len() > MAX_TERM_FACTORS {
        return Err(format!(
            "monomial `{text}` has {} factors; at most {MAX_TERM_FACTORS}",
            factors.len()
        ));
    }
    Ok(Monomial {
        factors,
        velocity_degree,
        angular_degree,
    })
}

impl Term {
    /// Builds a term from a parsed monomial and an SI coefficient.
    pub fn new(dof: usize, coef: f64, monomial: &Monomial) -> Term {
        let mut factors = [F_ONE as u8; MAX_TERM_FACTORS];
        for (slot, f) in factors.iter_mut().zip(&monomial.factors) {
            *slot = *f as u8;
        }
        Term { dof, coef, factors }
    }
}

/// Terms grouped by monomial: each distinct product of factors is evaluated once per model
/// evaluation and spread over the degrees of freedom it acts on (Healey's `u v` appears in Y,
/// K and N).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Polynomial {
    /// Sorted factor indices of each distinct monomial (padded with [`F_ONE`]).
    pub factors: Vec<[u8; MAX_TERM_FACTORS]>,
    /// SI coefficient of each monomial in X, Y, Z, K, M, N.
    pub coefs: Vec<[f64; 6]>,
    /// The monomials of one or two factors (they come first), as evaluated.
    short: Vec<ShortMonomial>,
    /// The monomials of three or more factors (padded with [`F_ONE`]), as evaluated.
    long: Vec<LongMonomial>,
}

/// A monomial of one or two factors (one padded with [`F_ONE`]) and its coefficients, laid out
/// for [`Polynomial::eval`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct ShortMonomial {
    factors: [u8; 2],
    coefs: [f64; 6],
}

/// A monomial of three to five factors and its coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LongMonomial {
    factors: [u8; MAX_TERM_FACTORS],
    coefs: [f64; 6],
}

impl Polynomial {
    /// Groups terms by monomial (factor order does not matter: `r*p` is `p*r`).
    pub fn from_terms(terms: &[Term]) -> Polynomial {
        let mut poly = Polynomial::default();
        for t in terms {
            let mut key = t.factors;
            // Real factors first, padding last.
            key.sort_unstable_by_key(|&f| (f as usize == F_ONE, f));
            match poly.factors.iter().position(|k| *k == key) {
                Some(i) => poly.coefs[i][t.dof] += t.coef,
                None => {
                    let mut c = [0.0; 6];
                    c[t.dof] = t.coef;
                    poly.factors.push(key);
                    poly.coefs.push(c);
                }
            }
        }
        // Fewest factors first.
        let mut order: Vec<usize> = (0..poly.factors.len()).collect();
        order.sort_by_key(|&i| {
            poly.factors[i]
                .iter()
                .filter(|&&f| f as usize != F_ONE)
                .count()
        });
        let factors: Vec<_> = order.iter().map(|&i| poly.factors[i]).collect();
        let coefs: Vec<_> = order.iter().map(|&i| poly.coefs[i]).collect();
        let mut short = Vec::new();
        let mut long = Vec::new();
        for (k, c) in factors.iter().zip(&coefs) {
            let masked = k.map(|f| (f as usize & FACTOR_MASK) as u8);
            if k[2] as usize == F_ONE {
                short.push(ShortMonomial {
                    factors: [masked[0], masked[1]],
                    coefs: *c,
                });
            } else {
                long.push(LongMonomial {
                    factors: masked,
                    coefs: *c,
                });
            }
        }
        Polynomial {
            factors,
            coefs,
            short,
            long,
        }
    }

    /// Number of distinct monomials.
    pub fn len(&self) -> usize {
        self.factors.len()
    }

    /// Whether there are no terms.
    pub fn is_empty(&self) -> bool {
        self.factors.is_empty()
    }

    /// The generalised force for the factor table `f`: the monomials in order (fewest factors
    /// first), each one's product spread over the degrees of freedom.
    #[inline]
    pub fn eval(&self, f: &[f64; N_FACTORS]) -> [f64; 6] {
        let mut tau = [0.0; 6];
        let x = |i: u8| f[i as usize & FACTOR_MASK];
        for m in &self.short {
            let p = x(m.factors[0]) * x(m.factors[1]);
            for i in 0..6 {
                tau[i] += m.coefs[i] * p;
            }
        }
        for m in &self.long {
            let k = m.factors;
            let p = x(k[0]) * x(k[1]) * x(k[2]) * x(k[3]) * x(k[4]);
            for i in 0..6 {
                tau[i] += m.coefs[i] * p;
            }
        }
        tau
    }
}

/// Sums the terms' contributions into a generalised force (one term at a time; the model
/// evaluates the equivalent [`Polynomial`]).
pub fn eval_terms(terms: &[Term], f: &[f64; N_FACTORS]) -> [f64; 6] {
    let mut tau = [0.0; 6];
    for t in terms {
        let [a, b, c, d, e] = t.factors;
        tau[t.dof] +=
            t.coef * f[a as usize] * f[b as usize] * f[c as usize] * f[d as usize] * f[e as usize];
    }
    tau
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fins() -> Vec<String> {
        vec!["rudder".into(), "stern_plane".into()]
    }

    #[test]
    fn parses_velocities_rates_and_fins() {
        let m = parse_monomial("u*r*rudder", &fins(), false).unwrap();
        assert_eq!(m.factors, vec![F_U, F_U + 5, F_FIN0]);
        assert_eq!((m.velocity_degree, m.angular_degree), (2, 1));
        let m = parse_monomial("v*|v|", &fins(), false).unwrap();
        assert_eq!(m.factors, vec![F_U + 1, F_ABS + 1]);
    }

    #[test]
    fn eps_merges_with_u() {
        let m = parse_monomial("u*q*stern_plane*eps", &fins(), true).unwrap();
        assert_eq!(m.factors, vec![F_U_EPS, F_U + 4, F_FIN0 + 1]);
        assert!(parse_monomial("w*eps", &fins(), true)
            .unwrap_err()
            .contains("multiplied by `u`"));
        assert!(parse_monomial("u*eps", &fins(), false)
            .unwrap_err()
            .contains("[slipstream]"));
    }

    #[test]
    fn unknown_factor_is_named() {
        let e = parse_monomial("u*rudr", &fins(), false).unwrap_err();
        assert!(e.contains("`rudr`"), "{e}");
        assert!(parse_monomial("u**v", &fins(), false).is_err());
    }

    #[test]
    fn polynomial_groups_monomials_and_agrees_with_term_sum() {
        let names = fins();
        let terms: Vec<Term> = [
            (1, 2.0, "u*v"),
            (5, -3.0, "v*u"),
            (3, 0.5, "u*v"),
            (0, 1.5, "r*r*rudder"),
            (2, 4.0, "u*|u|"),
        ]
        .iter()
        .map(|(dof, c, m)| Term::new(*dof, *c, &parse_monomial(m, &names, false).unwrap()))
        .collect();
        let poly = Polynomial::from_terms(&terms);
        assert_eq!(poly.len(), 3);
        let mut f = [0.0; N_FACTORS];
        for (i, v) in f.iter_mut().enumerate() {
            *v = 0.3 + i as f64 * 0.17;
        }
        f[F_ONE] = 1.0;
        let a = poly.eval(&f);
        let b = eval_terms(&terms, &f);
        for i in 0..6 {
            assert!(
                (a[i] - b[i]).abs() < 1e-12 * b[i].abs().max(1.0),
                "{i}: {a:?} vs {b:?}"
            );
        }
    }

    #[test]
    fn evaluation_multiplies_factors() {
        let m = parse_monomial("u*v", &fins(), false).unwrap();
        let t = Term::new(1, 2.0, &m);
        let mut f = [0.0; N_FACTORS];
        f[F_ONE] = 1.0;
        f[F_U] = 3.0;
        f[F_U + 1] = 5.0;
        assert_eq!(eval_terms(&[t], &f), [0.0, 30.0, 0.0, 0.0, 0.0, 0.0]);
    }
}
