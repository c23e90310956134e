//! Which figures a sweep gets and what they say: per world, each planner's and every
//! planner's steps and paper return per episode (mean ± std over seeds, like the paper's
//! Figs. 8, 9, 11, 12, 14, 15) and each planner's greedy paths over the map (Figs. 7, 10,
//! 13); their file names, titles and [`FigureNote`]s, and [`write_figures`], which draws them.

use std::collections::HashMap;
use std::path::Path;

use anyhow::{Context, Result, ensure};

use super::layout::{
    CurveFigure, MapFigure, Metric, Optimum, PAPER_RETURN, STEPS, all_planners_curve_figure,
    curve_axes, map_figure, planner_curve_figure, seeds_text,
};
use super::render::write_png_and_svg;
use crate::env::{MoveEvent, RewardPreset};
use crate::eval::{Curves, MeanCurve, Results, WorldMap};
use crate::grid::Cell;
use crate::report::Verdict;

/// What one figure shows, for the legend in `tables.md`.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureNote {
    /// Path of the PNG relative to the output folder (the SVG beside it has the same name).
    pub file: String,
    /// What is drawn.
    pub shows: String,
    /// The horizontal axis: quantity, range, tick spacing.
    pub x: String,
    /// The vertical axis: quantity, range, tick spacing.
    pub y: String,
}

/// A laid-out figure.
#[derive(Clone, Debug, PartialEq)]
pub enum Layout {
    /// Steps or return per episode.
    Curve(CurveFigure),
    /// Greedy paths over the map.
    Map(MapFigure),
}

/// A figure to draw: its layout and its note.
#[derive(Clone, Debug, PartialEq)]
pub struct Planned {
    /// What to draw.
    pub layout: Layout,
    /// Its file and legend row.
    pub note: FigureNote,
}

/// Draws every figure of `results` into `out/figures/`, each as PNG and SVG; `curves[i]`
/// belongs to `results.runs[i]`. Returns the legend of what was drawn.
pub fn write_figures(out: &Path, results: &Results, curves: &[Curves]) -> Result<Vec<FigureNote>> {
    ensure!(
        curves.len() == results.runs.len(),
        "{} curves for {} runs",
        curves.len(),
        results.runs.len()
    );
    draw_all(out, plan(results, Some(curves)))
}

/// Draws `planned` into `out/figures/` and returns their notes.
pub fn draw_all(out: &Path, planned: Vec<Planned>) -> Result<Vec<FigureNote>> {
    let dir = out.join("figures");
    crate::atomic_write::create_folder(&dir)
        .with_context(|| format!("cannot create {}", dir.display()))?;
    for p in &planned {
        let png = out.join(&p.note.file);
        match &p.layout {
            Layout::Curve(figure) => write_png_and_svg(&png, figure)?,
            Layout::Map(figure) => write_png_and_svg(&png, figure)?,
        }
    }
    Ok(planned.into_iter().map(|p| p.note).collect())
}

/// Every figure of `results`, world by world: the curve figures (only given `curves`, one
/// per run) and then the map figures, which need `results` alone.
pub fn plan(results: &Results, curves: Option<&[Curves]>) -> Vec<Planned> {
    let mut planned = Vec::new();
    for world in &results.sweep.worlds {
        // Per planner: the runs' indices into results.runs.
        let groups: Vec<(&str, Vec<usize>)> = results
            .sweep
            .algos
            .iter()
            .map(|algo| (algo.as_str(), results.run_indices_of(&world.name, algo)))
            .filter(|(_, runs)| !runs.is_empty())
            .collect();
        if groups.is_empty() {
            continue;
        }
        if let Some(curves) = curves {
            for metric in [STEPS, PAPER_RETURN] {
                planned.extend(plan_curves(world, &groups, curves, metric));
            }
        }
        planned.extend(plan_maps(results, world, &groups));
    }
    planned
}

/// The return of the A* path under the paper's reward table, scored move by move as the
/// learner scores an episode: a shortest path never revisits a cell, so its `moves` moves
/// enter `moves - 1` fresh cells and then the goal.
pub fn astar_paper_return(moves: usize) -> f64 {
    let table = RewardPreset::Paper.table();
    let events = std::iter::repeat_n(MoveEvent::Fresh, moves.saturating_sub(1))
        .chain((moves > 0).then_some(MoveEvent::Goal));
    events.map(|e| f64::from(table.reward(e))).sum()
}

fn plan_curves<'a>(
    world: &WorldMap,
    groups: &[(&str, Vec<usize>)],
    curves: &'a [Curves],
    metric: Metric,
) -> Vec<Planned> {
    let pick = |c: &'a Curves| -> &'a [f64] {
        if metric == STEPS {
            &c.steps
        } else {
            &c.return_paper
        }
    };
    let optimum = if metric == STEPS {
        Optimum {
            value: world.shortest_path as f64,
            label: format!("A* optimum: {} moves", world.shortest_path),
        }
    } else {
        let value = astar_paper_return(world.shortest_path);
        Optimum {
            value,
            label: format!("A* path's return: {value:.2}"),
        }
    };
    let means: Vec<(&str, MeanCurve)> = groups
        .iter()
        .map(|(algo, runs)| {
            let series = runs.iter().map(|&i| pick(&curves[i]));
            (*algo, MeanCurve::over_runs(series))
        })
        .collect();
    let all: Vec<&MeanCurve> = means.iter().map(|(_, m)| m).collect();
    let axes = curve_axes(metric, &all, optimum.value);
    let note = |file: String, shows: String| FigureNote {
        file,
        shows,
        x: axes.0.describe(),
        y: axes.1.describe(),
    };
    let mut planned = Vec::new();
    for (algo, mean) in &means {
        let n = mean.max_runs();
        let title = format!(
            "{} — {algo}: {}, mean ± std over {n} seed{}",
            world.name,
            metric.y_label,
            if n == 1 { "" } else { "s" }
        );
        planned.push(Planned {
            note: note(
                format!("figures/{}__{algo}__{}.png", world.name, metric.slug),
                format!(
                    "{algo} on {}: {} per episode, mean ± std over {}",
                    world.name,
                    metric.y_label,
                    seeds_text(mean)
                ),
            ),
            layout: Layout::Curve(planner_curve_figure(
                title,
                axes.clone(),
                algo,
                mean,
                &optimum,
            )),
        });
    }
    let refs: Vec<(&str, &MeanCurve)> = means.iter().map(|(a, m)| (*a, m)).collect();
    planned.push(Planned {
        note: note(
            format!("figures/{}__all-planners__{}.png", world.name, metric.slug),
            format!(
                "every planner on {}: mean {} over seeds",
                world.name, metric.y_label
            ),
        ),
        layout: Layout::Curve(all_planners_curve_figure(
            format!(
                "{} — every planner: {}, mean over seeds",
                world.name, metric.y_label
            ),
            axes.clone(),
            &refs,
            &optimum,
        )),
    });
    planned
}

fn plan_maps(results: &Results, world: &WorldMap, groups: &[(&str, Vec<usize>)]) -> Vec<Planned> {
    let mut planned = Vec::new();
    for (algo, runs) in groups {
        let paths: Vec<&[Cell]> = runs
            .iter()
            .filter_map(|&i| results.runs[i].planner.as_ref())
            .map(|p| p.path.as_slice())
            .collect();
        let Some((modal, shared)) = modal_path(&paths) else {
            continue;
        };
        let others: Vec<&[Cell]> = paths.iter().copied().filter(|p| *p != modal).collect();
        let moves = modal.len().saturating_sub(1);
        let reaches = modal.last() == Some(&world.goal);
        let verdict = Verdict::of(reaches, reaches && moves == world.shortest_path);
        let title = format!(
            "{} — {algo}: greedy path after training, {moves} moves ({verdict}; A* {})",
            world.name, world.shortest_path
        );
        let figure = map_figure(title, world, algo, (modal, shared, paths.len()), &others);
        let seeds = |n: usize| format!("{n} seed{}", if n == 1 { "" } else { "s" });
        planned.push(Planned {
            note: FigureNote {
                file: format!("figures/{}__{algo}__greedy-paths-on-map.png", world.name),
                shows: format!(
                    "{algo} on {}: thick path shared by {shared} of {} ({moves} moves, {})",
                    world.name,
                    seeds(paths.len()),
                    verdict
                ),
                x: format!(
                    "column 0..{} left to right, one square per cell, ticks every {}",
                    world.cols.saturating_sub(1),
                    figure.x.tick_label(figure.x.step)
                ),
                y: format!(
                    "row 0..{} bottom to top, ticks every {}",
                    world.rows.saturating_sub(1),
                    figure.y.tick_label(figure.y.step)
                ),
            },
            layout: Layout::Map(figure),
        });
    }
    planned
}

/// The path most runs share (the lowest seed's on a tie), and how many share it.
fn modal_path<'a>(paths: &[&'a [Cell]]) -> Option<(&'a [Cell], usize)> {
    let mut counts: HashMap<&[Cell], (usize, usize)> = HashMap::new();
    for (i, p) in paths.iter().enumerate() {
        counts.entry(p).or_insert((0, i)).0 += 1;
    }
    counts
        .into_iter()
        .max_by_key(|(_, (count, first))| (*count, std::cmp::Reverse(*first)))
        .map(|(path, (count, _))| (path, count))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::figures::layout::Mark;
    use crate::eval::figures::render::svg;
    use crate::palette;

    /// The committed 10-seed paper sweep: 2 worlds x 8 planners x 10 seeds.
    fn paper_results() -> Results {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/docs/results/paper-10-seeds.json"
        );
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    /// Made-up curves for every run (its episodes.csv is not committed): 600 episodes of
    /// steps falling from about 900 to the optimum and returns rising, with seed-dependent
    /// wiggle; the last seed of `ddqn` stops 100 episodes early.
    fn synthetic_curves(results: &Results) -> Vec<Curves> {
        results
            .runs
            .iter()
            .map(|run| {
                let p = run.planner.as_ref().unwrap();
                let short = p.algo == "ddqn" && p.seed == results.sweep.seeds;
                let episodes = if short { 500 } else { 600 };
                let k = results
                    .sweep
                    .algos
                    .iter()
                    .position(|a| *a == p.algo)
                    .unwrap();
                let rate = 25.0 + 12.0 * k as f64 + 2.0 * p.seed as f64;
                let best = run.shortest_path as f64;
                let (mut steps, mut returns) = (Vec::new(), Vec::new());
                for e in 0..episodes {
                    let decay = (-(e as f64) / rate).exp();
                    let wiggle = ((e * 7919 + p.seed as usize * 104_729) % 97) as f64 / 97.0;
                    steps.push(best + 900.0 * decay + 40.0 * decay.sqrt() * wiggle);
                    returns.push(astar_paper_return(run.shortest_path) - 300.0 * decay - wiggle);
                }
                Curves {
                    steps,
                    return_paper: returns,
                }
            })
            .collect()
    }

    #[test]
    fn the_optimum_return_is_the_paper_tables_return_of_the_astar_path() {
        for moves in [1, 2, 42, 52] {
            let by_formula = 0.20 * (moves as f64 - 1.0) + 0.70;
            assert!(
                (astar_paper_return(moves) - by_formula).abs() < 1e-5,
                "{moves}"
            );
        }
        assert_eq!(astar_paper_return(0), 0.0);
    }

    #[test]
    fn the_modal_path_is_the_most_shared_then_the_earliest() {
        let a = [Cell::new(0, 0), Cell::new(0, 1)];
        let b = [Cell::new(0, 0), Cell::new(1, 0)];
        let (path, n) = modal_path(&[&a, &b, &b]).unwrap();
        assert_eq!((path, n), (&b[..], 2));
        let (path, n) = modal_path(&[&a, &b]).unwrap();
        assert_eq!((path, n), (&a[..], 1));
    }

    #[test]
    fn the_paper_sweep_gets_every_figure_with_one_legend_entry_per_planner() {
        let results = paper_results();
        let curves = synthetic_curves(&results);
        let planned = plan(&results, Some(&curves));
        let algos = &results.sweep.algos;
        // Per world: 2 metrics x (8 planners + all-planners), and 8 maps.
        assert_eq!(planned.len(), 2 * (2 * (algos.len() + 1) + algos.len()));
        for p in &planned {
            assert!(p.note.file.starts_with("figures/") && p.note.file.ends_with(".png"));
            let (frame, planners): (_, Vec<&str>) = match &p.layout {
                Layout::Curve(f) => (&f.frame, f.series.iter().map(|s| &*s.planner).collect()),
                Layout::Map(f) => (&f.frame, vec![p.note.file.split("__").nth(1).unwrap()]),
            };
            let lines: Vec<_> = frame
                .legend
                .iter()
                .filter(|e| e.mark == Mark::Line)
                .collect();
            assert_eq!(lines.len(), planners.len(), "{}", p.note.file);
            for (entry, planner) in lines.iter().zip(&planners) {
                assert!(entry.label.starts_with(planner), "{}", entry.label);
                assert_eq!(entry.colour, palette::planner(planner).rgb);
            }
            if p.note.file.contains("all-planners") {
                let names: Vec<String> = planners.iter().map(|s| s.to_string()).collect();
                assert_eq!(&names, algos);
            }
            if let Layout::Curve(f) = &p.layout {
                let dashed = frame.legend.iter().filter(|e| e.mark == Mark::Dashed);
                assert_eq!(dashed.count(), 1, "the optimum is in the legend");
                assert_eq!(f.optimum.map(|o| o.1), Some(palette::OPTIMUM.rgb));
            }
        }
        // The short ddqn run thins its mean, and its legend says so.
        let ddqn = planned
            .iter()
            .find(|p| p.note.file == "figures/simple__ddqn__steps-vs-episode.png")
            .unwrap();
        let Layout::Curve(f) = &ddqn.layout else {
            panic!()
        };
        assert_eq!(
            f.frame.legend[0].label,
            "ddqn: mean of 10 seeds, fewer from episode 501"
        );
        assert_eq!(f.series[0].mean.len(), 600);
    }

    /// The contents of every `<text>` element of an SVG.
    fn svg_texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let body = &t[t.find('>')? + 1..t.find("</text>")?];
                Some(body.trim().replace("&apos;", "'"))
            })
            .collect()
    }

    #[test]
    fn the_svgs_keep_axes_ticks_and_planners_as_text() {
        let results = paper_results();
        let curves = synthetic_curves(&results);
        let planned = plan(&results, Some(&curves));
        let find = |file: &str| {
            let p = planned.iter().find(|p| p.note.file == file).unwrap();
            match &p.layout {
                Layout::Curve(f) => svg(f).unwrap(),
                Layout::Map(f) => svg(f).unwrap(),
            }
        };
        let all = find("figures/complex__all-planners__steps-vs-episode.png");
        let texts = svg_texts(&all);
        for wanted in [
            "episode",
            "steps per episode",
            "100",
            "600",
            "A* optimum: 52 moves",
        ] {
            assert!(
                texts.iter().any(|t| t == wanted),
                "no <text>{wanted}: {texts:?}"
            );
        }
        for algo in &results.sweep.algos {
            assert!(
                texts
                    .iter()
                    .any(|t| t.starts_with(&format!("{algo} (mean of 10 seeds"))),
                "{algo} is not named: {texts:?}"
            );
        }
        assert!(all.contains("font-family=\"DejaVu Sans, sans-serif\""));
        let one = svg_texts(&find("figures/simple__iddqn__paper-return-vs-episode.png"));
        for wanted in ["return (paper reward table)", "± 1 std over seeds"] {
            assert!(
                one.iter().any(|t| t == wanted),
                "no <text>{wanted}: {one:?}"
            );
        }
        let map = svg_texts(&find("figures/complex__iddqn__greedy-paths-on-map.png"));
        for wanted in ["column", "row", "start", "goal", "obstacle cell"] {
            assert!(
                map.iter().any(|t| t == wanted),
                "no <text>{wanted}: {map:?}"
            );
        }
        assert!(map.iter().any(|t| t.starts_with("iddqn: path of ")));
    }

    #[test]
    fn write_figures_writes_each_figure_as_png_and_svg() {
        let mut results = paper_results();
        // One world, two planners: enough to draw every kind of figure.
        results.sweep.worlds.truncate(1);
        results.sweep.algos.truncate(2);
        let keep = |r: &crate::report::Report| {
            r.world == results.sweep.worlds[0].name
                && results
                    .sweep
                    .algos
                    .contains(&r.planner.as_ref().unwrap().algo)
        };
        results.runs = results.runs.iter().filter(|r| keep(r)).cloned().collect();
        let curves = synthetic_curves(&results);
        let out = tempfile::tempdir().unwrap();
        let notes = write_figures(out.path(), &results, &curves).unwrap();
        assert_eq!(notes.len(), 2 * 3 + 2);
        for note in &notes {
            let png = std::fs::read(out.path().join(&note.file)).unwrap();
            assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{}", note.file);
            let svg = std::fs::read_to_string(out.path().join(&note.file).with_extension("svg"));
            assert!(svg.unwrap().starts_with("<svg"), "{}", note.file);
        }
        assert!(write_figures(out.path(), &results, &curves[1..]).is_err());
    }

    /// Where the two tests below draw: `$FIGS_OUT/<kind>` when set (to look at the figures),
    /// else a temporary folder.
    fn figs_out(kind: &str) -> (std::path::PathBuf, Option<tempfile::TempDir>) {
        match std::env::var_os("FIGS_OUT") {
            Some(root) => (std::path::PathBuf::from(root).join(kind), None),
            None => {
                let dir = tempfile::tempdir().unwrap();
                (dir.path().to_path_buf(), Some(dir))
            }
        }
    }

    /// Each note's PNG and SVG exist under `out` and are what they claim to be.
    fn assert_drawn(out: &std::path::Path, notes: &[FigureNote]) {
        for note in notes {
            let png = std::fs::read(out.join(&note.file)).unwrap();
            assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{}", note.file);
            let svg = std::fs::read_to_string(out.join(&note.file).with_extension("svg"));
            assert!(svg.unwrap().starts_with("<svg"), "{}", note.file);
        }
    }

    /// The map figures of the committed paper sweep, which need only its results.json
    /// (the curve figures need the runs' episodes.csv, which are not committed): one map of
    /// greedy paths per world and planner.
    #[test]
    fn the_paper_sweeps_map_figures_show_every_planner_on_every_world() {
        let results = paper_results();
        let maps: Vec<Planned> = plan(&results, None);
        let (out, _keep) = figs_out("paper-maps");
        let notes = draw_all(&out, maps).unwrap();
        assert_drawn(&out, &notes);
        for world in &results.sweep.worlds {
            for algo in &results.sweep.algos {
                let file = format!("figures/{}__{algo}__greedy-paths-on-map.png", world.name);
                assert!(notes.iter().any(|n| n.file == file), "no {file}");
            }
        }
    }

    /// Every figure of the paper sweep, drawn from made-up curves: per world, each planner's
    /// three figures and the two of all planners, as in the one-world test above.
    #[test]
    fn the_paper_sweeps_figures_from_synthetic_curves_are_all_drawn() {
        let results = paper_results();
        let (out, _keep) = figs_out("synthetic");
        let notes = write_figures(&out, &results, &synthetic_curves(&results)).unwrap();
        assert_drawn(&out, &notes);
        let (worlds, algos) = (results.sweep.worlds.len(), results.sweep.algos.len());
        assert_eq!(notes.len(), worlds * (3 * algos + 2));
    }
}
