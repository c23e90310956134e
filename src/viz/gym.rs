//! Episodes of the [`crate::gym`] environments logged as they run, in the entity layout of the
//! command line's logs: the scene of each episode's world (`world/*`, `grid`), and step by
//! step on the `sim_time` timeline (the drive) or the `step` timeline (the grid) the rover
//! (`rover/body`, `rover/heading`, `rover/trail`), the lidar's returns
//! (`rover/lidar/points`), the movers (`movers/footprints`) and, on the grid, the agent's
//! path (`plan/path`). The `episode` timeline counts episodes from 1.

use rerun::{Arrows2D, LineStrips2D, Points2D, Radius, RecordingStream, RecordingStreamResult};

use super::dynamic::{footprint, lidar_hits};
use super::frame::{PATH, ROVER, TRAIL, cell_point, map, rgb};
use super::{EPISODE, SIM_TIME, log_scene};
use crate::gym::{DriveGym, GridGym};

/// The grid task's timeline: steps of the episode.
pub const STEP: &str = "step";

const LIDAR: rerun::Color = rgb(120, 255, 140);
const MOVER: rerun::Color = rgb(240, 90, 90);

/// What a log of episodes keeps between steps: the episode count and the trail so far.
#[derive(Debug, Default)]
pub struct EpisodeLog {
    episode: i64,
    trail: Vec<[f32; 2]>,
}

impl EpisodeLog {
    /// A log with no episode yet.
    pub fn new() -> EpisodeLog {
        EpisodeLog::default()
    }

    fn start(&mut self, rec: &RecordingStream) {
        self.episode += 1;
        self.trail.clear();
        rec.set_time_sequence(EPISODE, self.episode);
    }

    /// A new episode of a drive: its world's scene, then the first pose.
    pub fn drive_reset(
        &mut self,
        rec: &RecordingStream,
        gym: &DriveGym,
    ) -> RecordingStreamResult<()> {
        self.start(rec);
        log_scene(rec, gym.world(), &gym.entry().task)?;
        self.drive_step(rec, gym)
    }

    /// The rover, its trail, the lidar's returns and the movers now.
    pub fn drive_step(
        &mut self,
        rec: &RecordingStream,
        gym: &DriveGym,
    ) -> RecordingStreamResult<()> {
        let physics = gym.physics();
        rec.set_duration_secs(SIM_TIME, physics.time());
        let s = physics.rover_state();
        let r = gym.world().rover.radius;
        let at = map(s.x, s.y);
        rec.log(
            "rover/body",
            &Points2D::new([at])
                .with_radii([r])
                .with_colors([ROVER])
                .with_draw_order(40.0),
        )?;
        let ahead = map(s.x + r * s.heading.cos(), s.y + r * s.heading.sin());
        rec.log(
            "rover/heading",
            &Arrows2D::from_vectors([[ahead[0] - at[0], ahead[1] - at[1]]])
                .with_origins([at])
                .with_colors([ROVER])
                .with_draw_order(41.0),
        )?;
        self.trail.push(at);
        rec.log(
            "rover/trail",
            &LineStrips2D::new([self.trail.clone()])
                .with_colors([TRAIL])
                .with_radii([Radius::new_ui_points(1.0)]),
        )?;
        if let Some(scan) = gym.last_scan() {
            rec.log(
                "rover/lidar/points",
                &Points2D::new(lidar_hits(scan))
                    .with_colors([LIDAR])
                    .with_radii([0.05]),
            )?;
        }
        let world = gym.world();
        if !world.movers.is_empty() {
            let outlines: Vec<Vec<[f32; 2]>> = physics
                .mover_poses()
                .zip(&world.movers)
                .map(|(pose, mover)| footprint(&mover.shape, &pose))
                .collect();
            rec.log(
                "movers/footprints",
                &LineStrips2D::new(outlines)
                    .with_colors([MOVER])
                    .with_draw_order(35.0),
            )?;
        }
        Ok(())
    }

    /// A new episode of the grid task: its world's scene, then the agent at the start.
    pub fn grid_reset(
        &mut self,
        rec: &RecordingStream,
        gym: &GridGym,
    ) -> RecordingStreamResult<()> {
        self.start(rec);
        log_scene(rec, &gym.world().world, &gym.world().task)?;
        self.grid_step(rec, gym)
    }

    /// The agent, its path so far and the movers' cells now.
    pub fn grid_step(&mut self, rec: &RecordingStream, gym: &GridGym) -> RecordingStreamResult<()> {
        let env = gym.env();
        let grid = env.grid();
        rec.set_time_sequence(STEP, i64::from(env.steps()));
        let at = cell_point(grid, env.agent());
        self.trail.push(at);
        let (cw, ch) = grid.cell_size();
        rec.log(
            "rover/body",
            &Points2D::new([at])
                .with_radii([0.35 * cw.min(ch)])
                .with_colors([ROVER])
                .with_draw_order(40.0),
        )?;
        rec.log(
            "plan/path",
            &LineStrips2D::new([self.trail.clone()])
                .with_colors([PATH])
                .with_draw_order(20.0),
        )?;
        if env.has_movers() {
            let cells: Vec<[f32; 2]> = env
                .mover_cells()
                .iter()
                .map(|c| cell_point(grid, *c))
                .collect();
            rec.log(
                "movers/footprints",
                &Points2D::new(cells)
                    .with_radii([0.4 * cw.min(ch)])
                    .with_colors([MOVER]),
            )?;
        }
        Ok(())
    }
}
