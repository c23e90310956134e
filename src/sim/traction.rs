//! The wheel-ground contact: the impulse the ground gives one wheel hub in one step. Each
//! hub carries half the rover's weight, N = m g / 2, on the ground under it
//! ([`GroundProps`]: traction mu, rolling resistance C_rr, speed cap, slip constant k).
//!
//! - **Traction.** The drive asks for the impulse that would make the hub's ground speed
//!   match its wheel's rim speed along the heading, and cancel its sideways speed (lateral
//!   grip). Along the heading the ground gives at most F(s) dt with the slip curve
//!   F(s) = mu N (1 - exp(-|s| / k)), s = (rim - u) / max(|rim|, |u|, 0.05 m/s) the slip
//!   ratio of rim speed against ground speed u; k = 0 is the ideal ground's step (mu N at any
//!   slip). The whole impulse, along and sideways, stays within the friction circle mu N dt.
//! - **Rolling resistance.** A further impulse C_rr N dt against the hub's rolling
//!   direction, never more than stops it: a coasting rover decelerates at C_rr g, and a
//!   driven one holds the slip s* = -k ln(1 - C_rr / mu) at which F balances it.
//! - **Speed cap.** The wheels turn no faster than the ground's `max_speed` (the rover's
//!   wheel limits apply it, see [`super::WheelCommand::limited`]).
//!
//! So top acceleration on flat ground is (mu - C_rr) g where the wheels can spin up faster, a
//! rover pushing into an obstacle spins its wheels, and soft ground slows it to
//! `max_speed (1 - s*)` or stalls it where C_rr >= mu. On the ideal ground (C_rr = 0, k = 0)
//! the impulse is the one of the rover model before terrain, bit for bit.

use rapier2d::prelude::Vector;

use crate::world::GroundProps;

/// Speeds below this do not define a slip ratio (m/s): the ratio's denominator floor.
const SLIP_SPEED_FLOOR: f32 = 0.05;

/// One hub in one step: what the drive asks of the ground there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HubDemand {
    /// The impulse along the heading that would cancel the hub's slip, N s.
    pub along: f32,
    /// The impulse sideways that would cancel its lateral speed, N s.
    pub lateral: f32,
    /// Its wheel's rim speed, m/s.
    pub rim: f32,
    /// Its ground speed along the heading, m/s.
    pub ground_speed: f32,
    /// Whether the wheel rolls freely (no drive torque): no traction along the heading.
    pub coasting: bool,
}

/// The rover's weight on the ground.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Load {
    /// The rover's mass, kg (each hub carries half).
    pub mass: f32,
    /// Gravity, m/s^2.
    pub gravity: f32,
}

/// The ground's impulse on a hub (world frame) for `demand`, on `ground`, under `load`, over
/// `dt` seconds, the rover heading along the unit vector `forward`.
pub(crate) fn hub_impulse(
    demand: HubDemand,
    ground: &GroundProps,
    load: Load,
    dt: f32,
    forward: Vector,
) -> Vector {
    let left = forward.perp();
    // mu N dt, in the order of the ideal ground's model before terrain (the same bits).
    let cap = ground.traction * 0.5 * load.mass * load.gravity * dt;
    let mut along = if demand.coasting { 0.0 } else { demand.along };
    if ground.slip > 0.0 {
        let (rim, u) = (demand.rim, demand.ground_speed);
        let s = (rim - u) / rim.abs().max(u.abs()).max(SLIP_SPEED_FLOOR);
        let curve = cap * (1.0 - (-s.abs() / ground.slip).exp());
        along = along.clamp(-curve, curve);
    }
    let impulse = forward * along + left * demand.lateral;
    let size = impulse.length();
    let mut impulse = if size > cap {
        impulse * (cap / size)
    } else {
        impulse
    };
    if ground.rolling_resistance > 0.0 {
        let u = demand.ground_speed;
        let resist = ground.rolling_resistance * 0.5 * load.mass * load.gravity * dt;
        let stop = resist.min(0.5 * load.mass * u.abs());
        impulse -= forward * (u.signum() * stop);
    }
    impulse
}
