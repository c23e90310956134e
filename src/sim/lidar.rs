//! The 2D lidar: `beams` rays from the rover's axle centre, spread evenly over the field of
//! view around its heading, cast against walls, obstacles and movers (never the rover
//! itself; the candidates within range come from rapier's broad phase, one query per scan),
//! with seeded Gaussian range noise. A ray that meets
//! nothing within range is a miss, reported at the full range.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rapier2d::prelude::{Ray, Vector};

use super::physics::Physics;
use crate::world::LidarSpec;

/// One beam of a scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beam {
    /// Direction in the world frame, rad.
    pub angle: f32,
    /// Measured range, m (the full range for a miss).
    pub range: f32,
    /// Whether the ray hit something within range.
    pub hit: bool,
    /// Whether what it hit is a wall or static obstacle. The closed loop uses it only to skip
    /// a second ray cast whose answer it already is: the static map predicts exactly the true
    /// range of such a return.
    pub(crate) on_static: bool,
}

/// One scan: where it was taken and its beams.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// Simulated time, s.
    pub t: f64,
    /// The sensor's position, m.
    pub origin: Vector,
    /// The beams, counter-clockwise from the right edge of the field of view.
    pub beams: Vec<Beam>,
}

impl Scan {
    /// The world point a beam's return lies at.
    pub fn point(&self, beam: &Beam) -> Vector {
        self.origin + Vector::new(beam.angle.cos(), beam.angle.sin()) * beam.range
    }
}

/// A lidar with its own noise stream.
#[derive(Clone, Debug)]
pub struct Lidar {
    spec: LidarSpec,
    noise: Option<Normal<f32>>,
    rng: ChaCha8Rng,
}

impl Lidar {
    /// A lidar of `spec` whose noise is seeded with `seed`.
    pub fn new(spec: LidarSpec, seed: u64) -> Lidar {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Its own stream, apart from the movers' (streams 1..).
        rng.set_stream(0);
        let noise = (spec.noise_std > 0.0)
            .then(|| Normal::new(0.0, spec.noise_std).ok())
            .flatten();
        Lidar { spec, noise, rng }
    }

    /// The spec.
    pub fn spec(&self) -> &LidarSpec {
        &self.spec
    }

    /// Seconds between scans.
    pub fn period(&self) -> f64 {
        1.0 / self.spec.rate_hz as f64
    }

    /// The direction of beam `i` for a sensor facing `heading`: a full circle spreads the
    /// beams `2 pi / beams` apart, a narrower field of view spans its two edges.
    pub fn beam_angle(&self, heading: f32, i: u32) -> f32 {
        let n = self.spec.beams;
        let full = self.spec.fov >= std::f32::consts::TAU - 1e-4;
        let step = if full || n < 2 {
            self.spec.fov / n as f32
        } else {
            self.spec.fov / (n - 1) as f32
        };
        let first = if full || n < 2 {
            -0.5 * self.spec.fov + 0.5 * step
        } else {
            -0.5 * self.spec.fov
        };
        heading + first + step * i as f32
    }

    /// A scan from the rover's current pose in `physics`: the colliders within range come
    /// from one query of rapier's broad phase, then each beam is cast against them.
    pub fn scan(&mut self, physics: &Physics) -> Scan {
        let state = physics.rover_state();
        let origin = state.position();
        let range = self.spec.range;
        let targets = physics.lidar_candidates(origin, range);
        let beams = (0..self.spec.beams)
            .map(|i| {
                let angle = self.beam_angle(state.heading, i);
                let dir = Vector::new(angle.cos(), angle.sin());
                let ray = Ray::new(origin, dir);
                let nearest = targets
                    .iter()
                    .filter_map(|t| {
                        t.shape
                            .cast_ray(t.pose, &ray, range, true)
                            .map(|d| (d, t.on_static))
                    })
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                match nearest {
                    Some((distance, on_static)) => {
                        let noise = self.noise.map_or(0.0, |n| n.sample(&mut self.rng));
                        Beam {
                            angle,
                            range: (distance + noise).clamp(0.0, range),
                            hit: true,
                            on_static,
                        }
                    }
                    None => Beam {
                        angle,
                        range,
                        hit: false,
                        on_static: false,
                    },
                }
            })
            .collect();
        Scan {
            t: physics.time(),
            origin,
            beams,
        }
    }
}
