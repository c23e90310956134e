//! The layouts the viewer opens on: the main job's (map, training curves, drive, events) and
//! an evaluation sweep's curves, with the side panels collapsed.

use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView, Tabs,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};

use super::EPISODE;

/// The layout the viewer opens on: the 2D map on the left, the time series on the right
/// (training above, the drive below), and the event log; the side panels start collapsed.
/// `algos` are the trained planners' names; `timeline` is the timeline selected at start
/// (`episode` or `sim_time`).
pub fn blueprint(algos: &[String], timeline: &str) -> Blueprint {
    let series = |name: &str, leaf: &[&str]| -> ContainerLike {
        let mut contents: Vec<String> = algos
            .iter()
            .flat_map(|a| leaf.iter().map(move |l| format!("/train/{a}/{l}")))
            .collect();
        if leaf.contains(&"steps") {
            contents.push("/train/optimum".into());
        }
        TimeSeriesView::new(name)
            .with_origin("/train")
            .with_contents(contents)
            .into()
    };
    let map_view = Spatial2DView::new("map").with_origin("/").with_contents([
        "/world/**",
        "/grid/**",
        "/plan/**",
        "/rover/**",
        "/movers/**",
        "/train/**",
    ]);
    let training = Tabs::new([
        series("steps per episode", &["steps", "greedy_path_length"]),
        series("return", &["return", "return_paper"]),
        series("loss", &["loss"]),
        series("epsilon", &["epsilon"]),
    ]);
    let drive = Tabs::new([
        TimeSeriesView::new("wheel speeds (m/s)")
            .with_origin("/rover/wheels")
            .into(),
        TimeSeriesView::new("cross-track error (m)")
            .with_origin("/rover")
            .with_contents(["/rover/cross_track"])
            .into(),
        TimeSeriesView::new("guard (0 go, 1 slow, 2 stop)")
            .with_origin("/rover")
            .with_contents(["/rover/guard"])
            .into(),
    ]);
    let events = TextLogView::new("events")
        .with_origin("/")
        .with_contents(["/rover/events", "/train/**"]);
    let right = Vertical::new([training.into(), drive.into(), events.into()])
        .with_row_shares([2.0, 2.0, 1.0]);
    with_panels(
        Blueprint::new(
            Horizontal::new([map_view.into(), right.into()]).with_column_shares([3.0, 2.0]),
        ),
        timeline,
    )
}

/// The layout of an evaluation sweep's `curves.rrd`: one tab per world, steps per episode
/// above and return per episode (paper reward) below, every planner's seeds and mean in each.
pub fn sweep_blueprint(worlds: &[String]) -> Blueprint {
    let tabs: Vec<ContainerLike> = worlds
        .iter()
        .map(|w| {
            Vertical::new([
                TimeSeriesView::new(format!("{w}: steps per episode"))
                    .with_origin(format!("/curves/{w}/steps"))
                    .into(),
                TimeSeriesView::new(format!("{w}: return per episode (paper reward)"))
                    .with_origin(format!("/curves/{w}/return"))
                    .into(),
            ])
            .into()
        })
        .collect();
    with_panels(Blueprint::new(Tabs::new(tabs)), EPISODE)
}

/// Side panels collapsed and the time panel on `timeline`, for every layout of the product.
fn with_panels(blueprint: Blueprint, timeline: &str) -> Blueprint {
    blueprint
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
        // A saved run opens on its end state (full curves, full trail); play rewinds it. The
        // time panel starts as its one-line bar (timeline, play controls, time cursor).
        .with_time_panel(
            TimePanel::new()
                .with_state(PanelState::Collapsed)
                .with_timeline(timeline)
                .with_play_state(PlayState::Following),
        )
}
