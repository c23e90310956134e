//! How movers move: a `Patrol` is a pure function of time along its polyline (no drift however
//! long the drive), a `Bounce` or `Wander` is stepped state whose straight runs are reflected
//! by whatever static geometry a shape cast of its footprint meets. Every random part (a
//! patrol's starting phase, a wanderer's headings) comes from a per-mover ChaCha stream of the
//! drive's seed, so the same seed gives the same motion bit for bit.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier2d::prelude::Vector;

use crate::world::{Behaviour, Cycle, Mover};

/// Where a mover is: centre and heading (its direction of motion).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoverPose {
    /// Centre, m.
    pub x: f32,
    /// Centre, m.
    pub y: f32,
    /// Direction of motion, rad.
    pub heading: f32,
}

/// The first static hit of a footprint swept for one step: the fraction of the step
/// travelled before it, and the obstacle's surface normal there (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepHit {
    /// Fraction of the displacement before contact, in [0, 1].
    pub fraction: f32,
    /// The static surface's normal at the contact.
    pub normal: Vector,
}

/// One mover's motion state.
#[derive(Clone, Debug)]
pub struct MoverMotion {
    kind: Kind,
}

#[derive(Clone, Debug)]
enum Kind {
    Patrol(PatrolPath),
    /// Boxed: its random stream makes it several times a patrol's size.
    Free(Box<FreeRun>),
}

/// A patrol path unrolled by arc length.
#[derive(Clone, Debug)]
struct PatrolPath {
    /// The polyline's points; for `Loop` the first point is repeated at the end.
    points: Vec<Vector>,
    /// Arc length at each point.
    at: Vec<f32>,
    speed: f32,
    cycle: Cycle,
    /// Arc length along the cycle at time 0.
    phase: f32,
}

/// Straight runs reflected by static geometry (`Bounce`), with a new heading every
/// `turn_every` seconds (`Wander`).
#[derive(Clone, Debug)]
struct FreeRun {
    position: Vector,
    velocity: Vector,
    turn: Option<(f32, f64, ChaCha8Rng)>,
    time: f64,
}

impl PatrolPath {
    /// One way along the path (`PingPong`) or once round it (`Loop`), m.
    fn length(&self) -> f32 {
        self.at.last().copied().unwrap_or(0.0)
    }

    /// Arc length of one whole cycle, m.
    fn period(&self) -> f32 {
        match self.cycle {
            Cycle::PingPong => 2.0 * self.length(),
            Cycle::Loop => self.length(),
        }
    }

    fn pose(&self, t: f64) -> MoverPose {
        let period = self.period() as f64;
        let mut s = ((self.phase as f64 + self.speed as f64 * t) % period) as f32;
        let mut backwards = false;
        if s > self.length() {
            s = 2.0 * self.length() - s;
            backwards = true;
        }
        // The segment holding arc length s.
        let seg = match self.at.partition_point(|&a| a <= s) {
            0 => 0,
            k => (k - 1).min(self.points.len() - 2),
        };
        let (a, b) = (self.points[seg], self.points[seg + 1]);
        let length = (self.at[seg + 1] - self.at[seg]).max(f32::MIN_POSITIVE);
        let p = a + (b - a) * ((s - self.at[seg]) / length).clamp(0.0, 1.0);
        let d = if backwards { a - b } else { b - a };
        MoverPose {
            x: p.x,
            y: p.y,
            heading: d.y.atan2(d.x),
        }
    }
}

impl MoverMotion {
    /// The motion of a validated `mover`, the `index`-th of its world, for the drive seeded
    /// with `seed`.
    pub fn new(mover: &Mover, index: usize, seed: u64) -> MoverMotion {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index as u64 + 1);
        let kind = match &mover.behaviour {
            Behaviour::Patrol {
                points,
                speed,
                cycle,
            } => {
                let mut points: Vec<Vector> =
                    points.iter().map(|p| Vector::new(p.0, p.1)).collect();
                if *cycle == Cycle::Loop {
                    points.push(points[0]);
                }
                let mut at = vec![0.0];
                for w in points.windows(2) {
                    at.push(at[at.len() - 1] + w[0].distance(w[1]));
                }
                let mut path = PatrolPath {
                    points,
                    at,
                    speed: *speed,
                    cycle: *cycle,
                    phase: 0.0,
                };
                path.phase = rng.random_range(0.0..path.period());
                Kind::Patrol(path)
            }
            Behaviour::Bounce { velocity } => Kind::Free(Box::new(FreeRun {
                position: start(mover),
                velocity: Vector::new(velocity.0, velocity.1),
                turn: None,
                time: 0.0,
            })),
            Behaviour::Wander { speed, turn_every } => {
                let heading = rng.random_range(0.0..std::f32::consts::TAU);
                Kind::Free(Box::new(FreeRun {
                    position: start(mover),
                    velocity: Vector::new(heading.cos(), heading.sin()) * *speed,
                    turn: Some((*turn_every, *turn_every as f64, rng)),
                    time: 0.0,
                }))
            }
        };
        MoverMotion { kind }
    }

    /// Where the mover is now.
    pub fn pose(&self) -> MoverPose {
        match &self.kind {
            Kind::Patrol(path) => path.pose(0.0),
            Kind::Free(run) => MoverPose {
                x: run.position.x,
                y: run.position.y,
                heading: run.velocity.y.atan2(run.velocity.x),
            },
        }
    }

    /// Where a patrol is `t` seconds after the start (`None` for other behaviours).
    pub fn patrol_pose_at(&self, t: f64) -> Option<MoverPose> {
        match &self.kind {
            Kind::Patrol(path) => Some(path.pose(t)),
            Kind::Free(_) => None,
        }
    }

    /// The pose at time `t + dt` given the pose at `t`: a patrol reads its path; a free
    /// mover runs straight, and when `sweep` (the footprint at a pose swept by a
    /// displacement, against static geometry) reports a hit, stops there and reflects its
    /// velocity about the surface normal, then goes on with the rest of the step if that is
    /// clear.
    pub fn advance(
        &mut self,
        t: f64,
        dt: f32,
        mut sweep: impl FnMut(MoverPose, Vector) -> Option<SweepHit>,
    ) -> MoverPose {
        match &mut self.kind {
            Kind::Patrol(path) => path.pose(t + dt as f64),
            Kind::Free(run) => {
                if let Some((every, next, rng)) = &mut run.turn
                    && run.time + 1e-9 >= *next
                {
                    let heading = rng.random_range(0.0..std::f32::consts::TAU);
                    run.velocity =
                        Vector::new(heading.cos(), heading.sin()) * run.velocity.length();
                    *next += *every as f64;
                }
                run.time += dt as f64;
                let mut left = dt;
                // At most two bounces in one step (into a corner).
                for _ in 0..3 {
                    if left <= 0.0 {
                        break;
                    }
                    let pose = MoverPose {
                        x: run.position.x,
                        y: run.position.y,
                        heading: run.velocity.y.atan2(run.velocity.x),
                    };
                    let motion = run.velocity * left;
                    match sweep(pose, motion) {
                        None => {
                            run.position += motion;
                            left = 0.0;
                        }
                        Some(hit) => {
                            let n = hit.normal.normalize_or_zero();
                            // Stop a hair short of the surface, then reflect.
                            let fraction = (hit.fraction - 1e-3).max(0.0);
                            run.position += motion * fraction;
                            left *= 1.0 - hit.fraction.clamp(0.0, 1.0);
                            let reflected = run.velocity - n * (2.0 * run.velocity.dot(n));
                            if reflected.dot(n) * run.velocity.dot(n) < 0.0 || n == Vector::ZERO {
                                run.velocity = reflected;
                            } else {
                                // Already moving away from the surface: nothing to reflect.
                                run.velocity = -run.velocity;
                            }
                        }
                    }
                }
                MoverPose {
                    x: run.position.x,
                    y: run.position.y,
                    heading: run.velocity.y.atan2(run.velocity.x),
                }
            }
        }
    }
}

/// The start point of a Bounce or Wander mover (validated to exist).
fn start(mover: &Mover) -> Vector {
    let (x, y) = mover.start.unwrap_or_default();
    Vector::new(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::MoverShape;

    fn patrol(cycle: Cycle) -> Mover {
        Mover {
            shape: MoverShape::Circle { radius: 0.5 },
            start: None,
            behaviour: Behaviour::Patrol {
                points: vec![(0.0, 0.0), (4.0, 0.0), (4.0, 3.0)],
                speed: 1.0,
                cycle,
            },
        }
    }

    #[test]
    fn a_patrol_is_where_its_arc_length_puts_it() {
        let motion = MoverMotion::new(&patrol(Cycle::PingPong), 0, 9);
        let start = motion.pose();
        let Kind::Patrol(path) = &motion.kind else {
            panic!()
        };
        let phase = path.phase;
        assert!((0.0..14.0).contains(&phase), "{phase}");
        // 7 m out and 7 m back: after a whole period it is where it started.
        let again = motion.patrol_pose_at(14.0).unwrap();
        assert!((again.x - start.x).abs() < 1e-4 && (again.y - start.y).abs() < 1e-4);
        // From phase 0 (a fresh path), 5.5 m along: 1.5 m up the second leg, heading north.
        let mut from_zero = path.clone();
        from_zero.phase = 0.0;
        let p = from_zero.pose(5.5);
        assert!(
            (p.x - 4.0).abs() < 1e-5 && (p.y - 1.5).abs() < 1e-5,
            "{p:?}"
        );
        assert!((p.heading - std::f32::consts::FRAC_PI_2).abs() < 1e-5);
        // 9 m: on the way back, 2 m from the end, heading south.
        let back = from_zero.pose(9.0);
        assert!(
            (back.x - 4.0).abs() < 1e-5 && (back.y - 1.0).abs() < 1e-5,
            "{back:?}"
        );
        assert!((back.heading + std::f32::consts::FRAC_PI_2).abs() < 1e-5);
        // A loop closes from the last point straight back to the first (5 m).
        let mut round = MoverMotion::new(&patrol(Cycle::Loop), 0, 9);
        let Kind::Patrol(path) = &mut round.kind else {
            panic!()
        };
        path.phase = 0.0;
        assert!((path.period() - 12.0).abs() < 1e-5);
        let p = path.pose(9.5);
        assert!(
            (p.x - 2.0).abs() < 1e-4 && (p.y - 1.5).abs() < 1e-4,
            "{p:?}"
        );
    }

    #[test]
    fn the_seed_sets_the_phase_and_the_same_seed_the_same_one() {
        let phase = |seed, index| match MoverMotion::new(&patrol(Cycle::Loop), index, seed).kind {
            Kind::Patrol(p) => p.phase,
            Kind::Free(_) => unreachable!(),
        };
        assert_eq!(phase(3, 0), phase(3, 0));
        assert_ne!(phase(3, 0), phase(4, 0));
        assert_ne!(phase(3, 0), phase(3, 1));
    }

    #[test]
    fn a_bounce_reflects_off_a_wall_at_x_equals_5() {
        let mover = Mover {
            shape: MoverShape::Circle { radius: 0.5 },
            start: Some((3.0, 2.0)),
            behaviour: Behaviour::Bounce {
                velocity: (1.0, 0.5),
            },
        };
        let mut motion = MoverMotion::new(&mover, 0, 1);
        // A wall filling x >= 5: the disc touches it when its centre reaches x = 4.5.
        let sweep = |pose: MoverPose, d: Vector| {
            let reach = 4.5 - pose.x;
            (pose.x + d.x > 4.5 && d.x > 0.0).then(|| SweepHit {
                fraction: (reach / d.x).clamp(0.0, 1.0),
                normal: Vector::new(-1.0, 0.0),
            })
        };
        let mut t = 0.0;
        let mut max_x = 0.0f32;
        for _ in 0..240 {
            let p = motion.advance(t, 1.0 / 60.0, sweep);
            max_x = max_x.max(p.x);
            t += 1.0 / 60.0;
        }
        // 4 s: 1.5 m to the wall, then 2.5 m back; y keeps rising at 0.5 m/s.
        let p = motion.pose();
        assert!(max_x <= 4.5 + 1e-4, "{max_x}");
        assert!((p.x - 2.0).abs() < 0.02, "{p:?}");
        assert!((p.y - 4.0).abs() < 0.02, "{p:?}");
        assert!(
            p.heading > std::f32::consts::FRAC_PI_2,
            "now heading west: {p:?}"
        );
    }
}
