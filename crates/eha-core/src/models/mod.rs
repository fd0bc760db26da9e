//! Plant models of the electrohydraulic actuator (SPEC section 2) and the
//! pieces a simulated plant needs around them (noise, sensors).
//!
//! State convention everywhere: x = [position m, velocity m/s, acceleration m/s^2].

pub mod end_stops;
pub mod linear;
pub mod load_profile;
pub mod mechanical_load;
pub mod noise;
pub mod nonlinear;
pub mod physical;
pub mod plant;
pub mod plant_config;
pub mod sensor_faults;

use nalgebra::{Matrix3, Vector3};

pub type State = Vector3<f64>;

/// The seed's sign function: sgn(0) = 0 (Rust's `signum` gives 1 for +0.0,
/// which would put Coulomb friction on a body at rest).
pub fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// A discrete-time model x_{k+1} = F(x_k, u_k) as the estimators and
/// controllers use it internally (always the seed's forward-Euler form).
pub trait DiscreteModel {
    /// Sampling period the map is built for.
    fn ts(&self) -> f64;
    /// x_{k+1} = F(x_k, u_k).
    fn step(&self, x: &State, u: f64) -> State;
    /// dF/dx at (x, u) (D(21)).
    fn jacobian(&self, x: &State, u: f64) -> Matrix3<f64>;
    /// Continuous-time drift f^(x) (u excluded), B(13)/E(1).
    fn drift(&self, x: &State) -> State;
    /// Input vector b^ (continuous time), constant for the EHA.
    fn input_vector(&self) -> State;
}

/// One classical fourth-order Runge-Kutta step of x' = f(x) over `dt`.
pub fn rk4<F: Fn(&State) -> State>(f: F, x: &State, dt: f64) -> State {
    let k1 = f(x);
    let k2 = f(&(x + k1 * (0.5 * dt)));
    let k3 = f(&(x + k2 * (0.5 * dt)));
    let k4 = f(&(x + k3 * dt));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}
