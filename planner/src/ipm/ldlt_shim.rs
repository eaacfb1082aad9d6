//! Temporary: QDLDL with the API of `linalg::SupernodalLdlt` until that lands.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};

use crate::linalg::CscPattern;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Inertia {
    pub positive: usize,
    pub negative: usize,
    pub zero: usize,
}

pub enum Ordering {
    Amd,
    Given(Vec<usize>),
}

pub struct SupernodalLdlt {
    pattern: CscPattern,
    perm: Option<Vec<usize>>,
    f: Option<QDLDLFactorisation>,
    ok: bool,
}

impl SupernodalLdlt {
    pub fn new(pattern: &CscPattern, ordering: Ordering) -> Option<Self> {
        Some(Self {
            pattern: pattern.clone(),
            perm: match ordering {
                Ordering::Amd => None,
                Ordering::Given(p) => Some(p),
            },
            f: None,
            ok: false,
        })
    }
    pub fn factor(&mut self, nz: &[f64]) -> Option<Inertia> {
        self.ok = false;
        if nz.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let n = self.pattern.n;
        let m = CscMatrix::new(
            n,
            n,
            self.pattern.colptr.clone(),
            self.pattern.rowval.clone(),
            nz.to_vec(),
        );
        let settings = QDLDLSettings {
            regularize_enable: false,
            perm: self.perm.clone(),
            ..QDLDLSettings::default()
        };
        match QDLDLFactorisation::new(&m, Some(settings)) {
            Ok(f) => {
                if f.D.iter().any(|d| !d.is_finite()) {
                    return None;
                }
                let scale = 0.0;
                let zero = f.D.iter().filter(|d| d.abs() <= 1e-14 * scale).count();
                let positive = f.D.iter().filter(|d| **d > 1e-14 * scale).count();
                self.ok = zero == 0;
                self.f = Some(f);
                Some(Inertia {
                    positive,
                    negative: n - positive - zero,
                    zero,
                })
            }
            Err(_) => Some(Inertia {
                positive: 0,
                negative: 0,
                zero: 1,
            }),
        }
    }
    pub fn solve(&mut self, b: &mut [f64]) -> bool {
        match (&mut self.f, self.ok) {
            (Some(f), true) => {
                f.solve(b);
                true
            }
            _ => false,
        }
    }
}
