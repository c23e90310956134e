//! Every Rerun call of the product: the static scene, the training curves and Q-maps on the
//! `episode` timeline, the plan and the drive on the `sim_time` timeline, an evaluation
//! sweep's curves, and the blueprints the viewer opens on. Commands open one [`Recording`] at
//! the edge and pass `&RecordingStream` here; no other module builds archetypes. Everything
//! logged is plain data from the other modules (a `Task`, a `QMap`, a `Trajectory`).
pub use blueprint::{blueprint, sweep_blueprint};
pub use drive::{log_drive, log_plan};
pub use dynamic::log_dynamic;
pub use gym::{EpisodeLog, STEP};
pub use recording::{LogTarget, Recording};
pub use scene::log_scene;
pub use sweep::log_sweep_curve;
pub use training::{log_convergence, log_episode, log_optimum, log_q_map, log_training_series};

mod blueprint;
mod drive;
mod dynamic;
mod frame;
mod gym;
mod recording;
mod scene;
mod sweep;
mod terrain;
mod training;

/// The application id every recording and blueprint of the product shares.
pub const APP_ID: &str = "rover-sim";
/// The training timeline: one tick per episode (1-based).
pub const EPISODE: &str = "episode";
/// The drive timeline: simulated seconds.
pub const SIM_TIME: &str = "sim_time";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Task;
    use crate::rl::QMap;
    use crate::sim::{ExecuteOptions, WaypointController, Waypoints, execute};
    use crate::world::World;
    use rerun::Arrows2D;
    use rerun::log::{Chunk, LogMsg};
    use std::collections::BTreeMap;

    /// Rows per entity path in what a memory recording received.
    fn rows_by_entity(msgs: &[LogMsg]) -> BTreeMap<String, usize> {
        let mut rows = BTreeMap::new();
        for msg in msgs {
            if let LogMsg::ArrowMsg(_, arrow) = msg {
                let chunk = Chunk::from_arrow_msg(arrow).expect("a valid chunk");
                *rows.entry(chunk.entity_path().to_string()).or_insert(0) += chunk.num_rows();
            }
        }
        rows
    }

    #[test]
    fn the_scene_plan_and_drive_land_under_their_entity_paths() {
        let world = World::resolve("tiny.ron").unwrap();
        let task = Task::new(&world).unwrap();
        let (grid, cells) = (&task.grid, task.shortest.clone());
        let waypoints = Waypoints::for_world(&world, grid, &cells);
        let drive = execute(
            &world,
            &waypoints,
            &WaypointController::default(),
            &ExecuteOptions::default(),
        );
        let (rec, storage) = rerun::RecordingStreamBuilder::new(APP_ID).memory().unwrap();
        log_scene(&rec, &world, &task).unwrap();
        log_plan(&rec, grid, "astar", &cells, &waypoints).unwrap();
        log_drive(&rec, &world, &drive).unwrap();
        rec.flush_blocking().unwrap();
        let rows = rows_by_entity(&storage.take());
        for entity in [
            "/world/arena",
            "/world/obstacles",
            "/world/start",
            "/world/goal",
            "/grid",
            "/plan/astar",
            "/plan/path",
            "/plan/waypoints",
            "/rover/trail",
            "/rover/cross_track",
            "/rover/wheels/left",
            "/rover/events",
        ] {
            assert!(rows.contains_key(entity), "{entity} missing from {rows:?}");
        }
        // One pose per sample, plus the static style row.
        assert_eq!(rows["/rover/body"], drive.samples.len() + 1);
        assert_eq!(rows["/rover/heading"], drive.samples.len() + 1);
        assert!(rows["/rover/trail"] <= drive::TRAIL_UPDATES + 3);
    }

    #[test]
    fn a_q_map_values_every_free_cell_but_the_goal() {
        use crate::rl::{Algo, Learner};
        let world = World::resolve("tiny.ron").unwrap();
        let config = Algo::Iddqn.config();
        let task = Task::new(&world).unwrap();
        let env = crate::env::GridEnv::for_task(&task, config.reward);
        let policy = Learner::new(config, &env, 1).policy_view();
        let qmap = QMap::of(&policy, &task).unwrap();
        let (rec, storage) = rerun::RecordingStreamBuilder::new(APP_ID).memory().unwrap();
        log_training_series(&rec, "iddqn", &task.grid).unwrap();
        log_q_map(&rec, "iddqn", 7, &task.grid, &qmap).unwrap();
        rec.flush_blocking().unwrap();
        let vectors = Arrows2D::descriptor_vectors().component;
        let mut arrows = 0;
        let mut images = 0;
        for msg in storage.take() {
            if let LogMsg::ArrowMsg(_, arrow) = msg {
                let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
                match chunk.entity_path().to_string().as_str() {
                    "/train/iddqn/greedy_action" => {
                        arrows += chunk
                            .components()
                            .get_array(vectors)
                            .map_or(0, |a| a.values().len());
                    }
                    "/train/iddqn/q_map" => images += chunk.num_rows(),
                    _ => {}
                }
            }
        }
        let grid = &task.grid;
        assert_eq!(
            arrows,
            grid.free_count() - 1,
            "one arrow per free cell but the goal"
        );
        // The static frame, and the image at episode 7.
        assert_eq!(images, 2);
    }

    #[test]
    fn obstacle_outlines_follow_the_parry_shapes_with_y_flipped() {
        use crate::world::Obstacle;
        let b = Obstacle::Box {
            center: (5.0, 2.0),
            half_extents: (1.0, 0.5),
            angle: 0.0,
        };
        let outline = frame::obstacle_outline(&b);
        assert_eq!(outline.len(), 5, "four corners, closed");
        assert_eq!(outline.first(), outline.last());
        for p in &outline[..4] {
            assert!(((p[0] - 5.0).abs() - 1.0).abs() < 1e-5, "{p:?}");
            assert!(((-p[1] - 2.0).abs() - 0.5).abs() < 1e-5, "{p:?}");
        }
        let c = Obstacle::Circle {
            center: (3.0, 4.0),
            radius: 1.5,
        };
        for p in frame::obstacle_outline(&c) {
            assert!(((p[0] - 3.0).hypot(-p[1] - 4.0) - 1.5).abs() < 1e-4);
        }
    }

    #[test]
    fn the_colormap_runs_from_dark_to_bright() {
        let lum = |c: [u8; 3]| c.iter().map(|v| *v as u32).sum::<u32>();
        use training::colormap;
        assert!(lum(colormap(0.0)) < lum(colormap(0.5)));
        assert!(lum(colormap(0.5)) < lum(colormap(1.0)));
        assert_eq!(colormap(-1.0), colormap(0.0));
        assert_eq!(colormap(2.0), [253, 231, 37]);
    }
}
