//! Agent dynamics: the Lagrangian model (1) of the paper,
//!
//! ```math
//! M_i(q_i) \ddot q_i + C_i(q_i, \dot q_i) \dot q_i = u_i, \tag{1}
//! ```
//!
//! with an optional linear dissipation $-\rho_i \dot q_i$ on the right side, which the point
//! mass (16) has and which only helps the Lyapunov argument: it adds
//! $-\rho_i \lVert \dot q_i \rVert^2 / \bar\mu_i$ to $\dot V$. The proof of Theorem 5.1 uses
//!
//! * Property 2.1: $\dot M_i(q_i) = C_i(q_i, \dot q_i) + C_i^T(q_i, \dot q_i)$;
//! * Property 2.2: $\underline\lambda_i I \le M_i(q_i) \le \bar\lambda_i I$ for all $q_i$
//!   ([`InertiaBounds`]).
//!
//! The models:
//!
//! * [`PointMass`] is (16), in any dimension n:
//!
//!   ```math
//!   m_i \ddot q_i = u_i - \rho_i \dot q_i. \tag{16}
//!   ```
//!
//! * [`AddedMassField`] is a genuinely nonlinear model with configuration-dependent inertia
//!   $M(q) = m I + a w(q) w(q)^T$, $w_k(q) = \cos(\omega q_k)$ (a vehicle whose added mass
//!   depends on where it is, coupled across axes). Its $C$ is built from the Christoffel symbols
//!   of the first kind, so Property 2.1 holds, and Property 2.2 holds with
//!   $\underline\lambda = m$, $\bar\lambda = m + a n$.

use nalgebra::{DMatrix, DVector};

/// Property 2.2: $\underline\lambda I \le M(q) \le \bar\lambda I$ for all q
/// (`lambda_min` $= \underline\lambda$, `lambda_max` $= \bar\lambda$).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct InertiaBounds {
    pub lambda_min: f64,
    pub lambda_max: f64,
}

/// An n-DOF Lagrangian agent (1) with linear dissipation $\rho \ge 0$:
/// $M(q) \ddot q + C(q, \dot q) \dot q = u - \rho \dot q$.
pub trait Lagrangian {
    /// Number of degrees of freedom n.
    fn dim(&self) -> usize;
    /// The inertia matrix M(q).
    fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64>;
    /// The partial derivatives dM/dq_l, l = 1..n (used to build C from Christoffel symbols).
    fn mass_matrix_partials(&self, q: &[f64]) -> Vec<DMatrix<f64>>;
    /// Linear dissipation coefficient rho (force -rho q_dot); 0 for none.
    fn dissipation(&self) -> f64;
    /// Bounds of Property 2.2.
    fn inertia_bounds(&self) -> InertiaBounds;

    /// $C(q, \dot q)$ from the Christoffel symbols of the first kind:
    /// $C_{kj} = \sum_l \Gamma_{klj} \dot q_l$ with
    /// $\Gamma_{klj} = \frac{1}{2} \bigl( \partial M_{kj} / \partial q_l +
    /// \partial M_{kl} / \partial q_j - \partial M_{lj} / \partial q_k \bigr)$. With this choice
    /// $\dot M - 2C$ is skew-symmetric and Property 2.1 holds.
    fn coriolis_matrix(&self, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
        let n = self.dim();
        let dm = self.mass_matrix_partials(q);
        DMatrix::from_fn(n, n, |k, j| {
            (0..n)
                .map(|l| 0.5 * (dm[l][(k, j)] + dm[j][(k, l)] - dm[k][(l, j)]) * qd[l])
                .sum()
        })
    }

    /// $\ddot q = M^{-1} (u - C \dot q - \rho \dot q)$. The default allocates; models on the hot
    /// path override it with closed forms.
    fn acceleration(&self, q: &[f64], qd: &[f64], u: &[f64], out: &mut [f64]) {
        let m = self.mass_matrix(q);
        let c = self.coriolis_matrix(q, qd);
        let qdv = DVector::from_column_slice(qd);
        let rhs = DVector::from_column_slice(u) - c * &qdv - qdv * self.dissipation();
        let x = m
            .cholesky()
            .expect("M(q) is positive definite (Property 2.2)")
            .solve(&rhs);
        out.copy_from_slice(x.as_slice());
    }

    /// Kinetic energy term of the Lyapunov function (14) without the $1 / \bar\mu$ factor:
    /// $\frac{1}{2} \dot q^T M(q) \dot q$.
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let m = self.mass_matrix(q);
        let v = DVector::from_column_slice(qd);
        0.5 * v.dot(&(m * &v))
    }
}

/// Equation (16): $m \ddot q = u - \rho \dot q$, so $M = m I$ and $C = 0$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    pub n: usize,
    pub mass: f64,
    pub damping: f64,
}

impl Lagrangian for PointMass {
    fn dim(&self) -> usize {
        self.n
    }
    fn mass_matrix(&self, _q: &[f64]) -> DMatrix<f64> {
        DMatrix::identity(self.n, self.n) * self.mass
    }
    fn mass_matrix_partials(&self, _q: &[f64]) -> Vec<DMatrix<f64>> {
        vec![DMatrix::zeros(self.n, self.n); self.n]
    }
    fn dissipation(&self) -> f64 {
        self.damping
    }
    fn inertia_bounds(&self) -> InertiaBounds {
        InertiaBounds {
            lambda_min: self.mass,
            lambda_max: self.mass,
        }
    }
    fn coriolis_matrix(&self, _q: &[f64], _qd: &[f64]) -> DMatrix<f64> {
        DMatrix::zeros(self.n, self.n)
    }
    #[inline(always)]
    fn acceleration(&self, _q: &[f64], qd: &[f64], u: &[f64], out: &mut [f64]) {
        let inv = 1.0 / self.mass;
        // The length of `out` (n, as the caller slices it): a constant where the caller's is.
        debug_assert_eq!(out.len(), self.n, "acceleration: out must have length n");
        let n = out.len();
        let (qd, u) = (&qd[..n], &u[..n]);
        for k in 0..n {
            out[k] = (u[k] - self.damping * qd[k]) * inv;
        }
    }
    #[inline]
    fn kinetic_energy(&self, _q: &[f64], qd: &[f64]) -> f64 {
        0.5 * self.mass * crate::vecops::norm2(qd)
    }
}

impl PointMass {
    /// Exact zero-order-hold transition of (16) over a period `dt` with u held constant:
    /// the coefficients (phi_v, b_v, phi_q, b_q) with
    /// v' = phi_v v + b_v u and q' = q + phi_q v + b_q u.
    pub fn zoh_coefficients(&self, dt: f64) -> ZohCoefficients {
        let (m, rho) = (self.mass, self.damping);
        if rho == 0.0 {
            return ZohCoefficients {
                phi_v: 1.0,
                b_v: dt / m,
                phi_q: dt,
                b_q: dt * dt / (2.0 * m),
            };
        }
        let a = rho / m;
        let x = a * dt;
        // 1 - e^{-x}, and x - (1 - e^{-x}) = x^2/2 - x^3/6 + ... without cancellation.
        let one_m_e = -(-x).exp_m1();
        let x_m = if x < 1e-3 {
            x * x * (0.5 - x / 6.0 + x * x / 24.0 - x * x * x / 120.0)
        } else {
            x - one_m_e
        };
        ZohCoefficients {
            phi_v: 1.0 - one_m_e,
            b_v: one_m_e / rho,
            phi_q: one_m_e / a,
            // q' - q - phi_q v = (u/rho)(dt - (1-e^{-x})/a) = u * x_m / (rho a)
            b_q: x_m / (rho * a),
        }
    }
}

/// See [`PointMass::zoh_coefficients`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZohCoefficients {
    pub phi_v: f64,
    pub b_v: f64,
    pub phi_q: f64,
    pub b_q: f64,
}

/// $M(q) = m I + a w w^T$, $w_k = \cos(\omega q_k)$, with dissipation $\rho$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AddedMassField {
    pub n: usize,
    pub mass: f64,
    pub added_mass: f64,
    pub wavenumber: f64,
    pub damping: f64,
}

impl AddedMassField {
    /// C(q, q_dot) q_dot in closed form. From the Christoffel construction with
    /// dM_kj/dq_l = a w'_l (delta_kl w_j + w_k delta_jl), w'_l = -omega sin(omega q_l):
    /// (C q_dot)_k = a w_k sum_l w'_l q_dot_l^2.
    #[inline]
    pub fn coriolis_times_velocity(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let mut s = 0.0;
        for l in 0..self.n {
            s += -self.wavenumber * (self.wavenumber * q[l]).sin() * qd[l] * qd[l];
        }
        for k in 0..self.n {
            out[k] = self.added_mass * (self.wavenumber * q[k]).cos() * s;
        }
    }
}

impl Lagrangian for AddedMassField {
    fn dim(&self) -> usize {
        self.n
    }
    fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let w = DVector::from_fn(self.n, |k, _| (self.wavenumber * q[k]).cos());
        DMatrix::identity(self.n, self.n) * self.mass + &w * w.transpose() * self.added_mass
    }
    fn mass_matrix_partials(&self, q: &[f64]) -> Vec<DMatrix<f64>> {
        let n = self.n;
        let w: Vec<f64> = q.iter().map(|x| (self.wavenumber * x).cos()).collect();
        (0..n)
            .map(|l| {
                let dw = -self.wavenumber * (self.wavenumber * q[l]).sin();
                DMatrix::from_fn(n, n, |k, j| {
                    let mut v = 0.0;
                    if k == l {
                        v += dw * w[j];
                    }
                    if j == l {
                        v += w[k] * dw;
                    }
                    self.added_mass * v
                })
            })
            .collect()
    }
    fn dissipation(&self) -> f64 {
        self.damping
    }
    fn inertia_bounds(&self) -> InertiaBounds {
        InertiaBounds {
            lambda_min: self.mass,
            lambda_max: self.mass + self.added_mass * self.n as f64,
        }
    }
    /// Sherman-Morrison: (mI + a w w^T)^{-1} = (I - a w w^T / (m + a |w|^2)) / m. No allocation.
    #[inline]
    fn acceleration(&self, q: &[f64], qd: &[f64], u: &[f64], out: &mut [f64]) {
        self.coriolis_times_velocity(q, qd, out);
        let mut ww = 0.0;
        let mut wr = 0.0;
        for k in 0..self.n {
            let w = (self.wavenumber * q[k]).cos();
            out[k] = u[k] - out[k] - self.damping * qd[k];
            ww += w * w;
            wr += w * out[k];
        }
        let c = self.added_mass * wr / (self.mass + self.added_mass * ww);
        for k in 0..self.n {
            let w = (self.wavenumber * q[k]).cos();
            out[k] = (out[k] - c * w) / self.mass;
        }
    }
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let mut wv = 0.0;
        for k in 0..self.n {
            wv += (self.wavenumber * q[k]).cos() * qd[k];
        }
        0.5 * (self.mass * crate::vecops::norm2(qd) + self.added_mass * wv * wv)
    }
}

/// The built-in models, as an enum so the simulator dispatches without virtual calls, and any
/// other [`Lagrangian`] model through a trait object.
#[derive(Debug, Clone, PartialEq)]
pub enum Dynamics {
    PointMass(PointMass),
    AddedMassField(AddedMassField),
    /// A model of your own (not selectable from JSON; set `System::agents[i].dynamics`). Its
    /// `inertia_bounds` and `dissipation` are its author's claims: `certify` leaves Properties
    /// 2.1/2.2 undecided for it.
    Custom(CustomModel),
}

/// A user's [`Lagrangian`] model (compared by identity).
#[derive(Clone)]
pub struct CustomModel(pub std::sync::Arc<dyn Lagrangian + Send + Sync>);

impl std::fmt::Debug for CustomModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CustomModel(n = {})", self.0.dim())
    }
}

impl PartialEq for CustomModel {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Dynamics {
    pub fn as_lagrangian(&self) -> &dyn Lagrangian {
        match self {
            Dynamics::PointMass(p) => p,
            Dynamics::AddedMassField(a) => a,
            Dynamics::Custom(c) => &*c.0,
        }
    }
    #[inline(always)]
    pub fn acceleration(&self, q: &[f64], qd: &[f64], u: &[f64], out: &mut [f64]) {
        match self {
            Dynamics::PointMass(p) => p.acceleration(q, qd, u, out),
            Dynamics::AddedMassField(a) => a.acceleration(q, qd, u, out),
            Dynamics::Custom(c) => c.0.acceleration(q, qd, u, out),
        }
    }
    #[inline(always)]
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        match self {
            Dynamics::PointMass(p) => p.kinetic_energy(q, qd),
            Dynamics::AddedMassField(a) => a.kinetic_energy(q, qd),
            Dynamics::Custom(c) => c.0.kinetic_energy(q, qd),
        }
    }
    pub fn inertia_bounds(&self) -> InertiaBounds {
        self.as_lagrangian().inertia_bounds()
    }
}
