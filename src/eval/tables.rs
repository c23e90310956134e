//! `tables.md`: the paper's Tables 2-6 computed from [`Results`] (mean and sample spread over
//! seeds, the percentage against `ddqn`, the paper's numbers beside ours), and the table of
//! the figures and what each shows.

use std::fmt::Write as _;

use super::figures::FigureNote;
use super::paper::{PAPER_ABLATION, paper_ablation, paper_row};
use super::results::{Results, WorldMap};
use super::spread::Spread;
use crate::palette;

/// A missing number.
const NONE: &str = "—";

fn cell(spread: Option<Spread>, decimals: usize) -> String {
    spread.map_or(NONE.to_string(), |s| s.cell(decimals))
}

/// The paper's percentage for episodes: (base - x) / base, positive when x needs fewer.
fn fewer_pct(x: Option<Spread>, base: Option<Spread>) -> String {
    match (x, base) {
        (Some(x), Some(b)) if b.mean != 0.0 => {
            format!("{:+.2}%", 100.0 * (b.mean - x.mean) / b.mean)
        }
        _ => NONE.to_string(),
    }
}

/// The paper's percentage for rewards: (x - base) / |base|, positive when x earns more.
fn higher_pct(x: Option<Spread>, base: Option<Spread>) -> String {
    match (x, base) {
        (Some(x), Some(b)) if b.mean != 0.0 => {
            format!("{:+.2}%", 100.0 * (x.mean - b.mean) / b.mean.abs())
        }
        _ => NONE.to_string(),
    }
}

/// What the tables say about one planner on one world.
#[derive(Clone, Debug)]
pub struct AlgoSummary {
    /// Planner name.
    pub algo: String,
    /// Runs (seeds) found.
    pub runs: usize,
    /// Step-convergence episodes of the runs that converged.
    pub step: Option<Spread>,
    /// Reward-convergence episodes of the runs that converged.
    pub reward: Option<Spread>,
    /// Average paper return after reward convergence, of the runs that converged.
    pub avg_reward: Option<Spread>,
    /// Runs whose greedy path is optimal (the A* length; on terrain as fast as the cost-aware A*).
    pub optimal: usize,
    /// Runs whose greedy path reaches the goal.
    pub reached: usize,
    /// Greedy path moves of the runs that reach the goal.
    pub path: Option<Spread>,
    /// Their seconds on the ground (terrain only).
    pub seconds: Option<Spread>,
    /// Training wall time.
    pub train_seconds: Option<Spread>,
}

impl AlgoSummary {
    /// Summarises the runs of `algo` on `world` in `results`.
    pub fn new(results: &Results, world: &str, algo: &str) -> AlgoSummary {
        let planners: Vec<_> = results
            .runs_of(world, algo)
            .filter_map(|r| r.planner.as_ref())
            .collect();
        let spread_of = |f: &dyn Fn(&crate::report::PlannerReport) -> Option<f64>| {
            Spread::of(planners.iter().filter_map(|p| f(p)))
        };
        AlgoSummary {
            algo: algo.to_string(),
            runs: planners.len(),
            step: spread_of(&|p| p.step_convergence_episode.map(|e| e as f64)),
            reward: spread_of(&|p| p.reward_convergence_episode.map(|e| e as f64)),
            avg_reward: spread_of(&|p| p.avg_reward_after_convergence),
            optimal: planners.iter().filter(|p| p.optimal).count(),
            reached: planners.iter().filter(|p| p.reached_goal).count(),
            path: spread_of(&|p| p.reached_goal.then_some(p.path_length as f64)),
            seconds: spread_of(&|p| p.path_seconds.filter(|_| p.reached_goal)),
            train_seconds: spread_of(&|p| Some(p.train_seconds)),
        }
    }

    fn converged(&self, spread: Option<Spread>) -> String {
        format!("{} of {}", spread.map_or(0, |s| s.n), self.runs)
    }
}

/// The whole of `tables.md` for `results`, with the legend of `figures`.
pub fn tables_markdown(results: &Results, figures: &[FigureNote]) -> String {
    let mut md = String::new();
    let sweep = &results.sweep;
    let worlds: Vec<&str> = sweep.worlds.iter().map(|w| w.name.as_str()).collect();
    let _ = writeln!(
        md,
        "# Evaluation of {} on {}, seeds 1..={}\n",
        sweep.algos.join(", "),
        worlds.join(", "),
        sweep.seeds
    );
    let _ = writeln!(md, "{}", preamble(results));
    for world in &sweep.worlds {
        world_tables(&mut md, results, world);
        if world.movers > 0 {
            super::dynamic::dynamic_table(&mut md, results, world);
        }
    }
    figures_legend(&mut md, figures);
    md
}

fn preamble(results: &Results) -> String {
    let sweep = &results.sweep;
    let distinct = |f: &dyn Fn(&serde_json::Value) -> String| {
        let mut values: Vec<String> = results
            .runs
            .iter()
            .filter_map(|r| r.planner.as_ref())
            .map(|p| f(&p.config))
            .collect();
        values.sort();
        values.dedup();
        if values.is_empty() {
            NONE.to_string()
        } else {
            values.join(", ")
        }
    };
    let episodes = distinct(&|c| c["episodes"].to_string());
    let reward = distinct(&|c| c["reward"].as_str().unwrap_or("?").to_string());
    let set = if sweep.flags.set.is_empty() {
        "none (each planner's defaults)".to_string()
    } else {
        sweep
            .flags
            .set
            .iter()
            .map(|s| format!("`--set {s}`"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    format!(
        "Written by `rover-sim eval` (version {}) from `results.json` ({} runs; shard {}). \
         Episodes per run: {episodes}. Reward the agents learned from: {reward}. \
         Overrides: {set}. Each run's full config is in its report and its folder.\n\n\
         How to read the numbers: mean ± sample standard deviation (n - 1) over seeds. A run \
         that never converges (null in `results.json`) is counted in the \"converged\" column \
         (\"k of N\") and left out of the mean. Percentages are against `ddqn` as the paper gives \
         them: for episodes (ddqn - x) / ddqn, positive when x converges in fewer episodes; for \
         the average reward (x - ddqn) / |ddqn|, positive when x earns more. Rewards are returns \
         under the paper's reward table whatever preset the agent learned from. The `paper` \
         columns are the paper's Tables 2-6 as printed (its own percentages, including their \
         sign slips), matched by world name (`simple` = its 25x25 map, `complex` = its 30x30 map); \
         the paper reports means over 10 runs without spreads.\n",
        sweep.version,
        results.runs.len(),
        sweep.shard,
    )
}

fn world_tables(md: &mut String, results: &Results, world: &WorldMap) {
    let name = world.name.as_str();
    let summaries: Vec<AlgoSummary> = results
        .sweep
        .algos
        .iter()
        .map(|a| AlgoSummary::new(results, name, a))
        .collect();
    let (step_table, reward_table) = match name {
        "simple" => (" (paper Table 2)", " (paper Table 3)"),
        "complex" => (" (paper Table 4)", " (paper Table 5)"),
        _ => ("", ""),
    };
    let blocked = world.blocked_count();
    let ground = world.terrain.as_ref().map_or(String::new(), |t| {
        format!(
            " ({:.1} s on its ground); the fastest path {} moves, {:.1} s",
            t.shortest_path_seconds, t.fastest_path, t.fastest_path_seconds
        )
    });
    let _ = writeln!(
        md,
        "## {name}\n\n{} x {} cells, {} blocked ({:.1}%), start {:?}, goal {:?}, A* shortest path \
         {} moves{ground}.\n",
        world.cols,
        world.rows,
        blocked,
        100.0 * blocked as f64 / (world.cols * world.rows).max(1) as f64,
        <[u16; 2]>::from(world.start),
        <[u16; 2]>::from(world.goal),
        world.shortest_path
    );

    step_convergence_table(md, name, &summaries, step_table);
    reward_convergence_table(md, name, &summaries, reward_table);
    optimal_path_table(md, world, &summaries);
    md.push('\n');
    ablation_table(md, name, &summaries);
}

/// Episodes to step convergence per planner, beside DDQN and the paper.
fn step_convergence_table(md: &mut String, name: &str, summaries: &[AlgoSummary], title: &str) {
    let base = summaries.iter().find(|s| s.algo == "ddqn");
    let _ = writeln!(md, "### Step convergence{title}\n");
    let _ = writeln!(
        md,
        "| algorithm | episodes to step convergence | converged | vs ddqn | paper | paper vs ddqn |\n\
         |---|---|---|---|---|---|"
    );
    for s in summaries {
        let paper = paper_row(name, &s.algo);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            s.algo,
            cell(s.step, 1),
            s.converged(s.step),
            fewer_pct(s.step, base.and_then(|b| b.step)),
            paper.map_or(NONE.into(), |p| p.step.0.to_string()),
            paper.map_or(NONE, |p| p.step.1),
        );
    }
}

/// Episodes to reward convergence and the average reward after it, beside DDQN and the paper.
fn reward_convergence_table(md: &mut String, name: &str, summaries: &[AlgoSummary], title: &str) {
    let base = summaries.iter().find(|s| s.algo == "ddqn");
    let _ = writeln!(
        md,
        "\n### Reward convergence and average reward after convergence{title}\n"
    );
    let _ = writeln!(
        md,
        "| algorithm | episodes to reward convergence | converged | vs ddqn | paper | paper vs ddqn \
         | average reward after convergence | vs ddqn | paper | paper vs ddqn |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    );
    for s in summaries {
        let paper = paper_row(name, &s.algo);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.algo,
            cell(s.reward, 1),
            s.converged(s.reward),
            fewer_pct(s.reward, base.and_then(|b| b.reward)),
            paper.map_or(NONE.into(), |p| p.reward.0.to_string()),
            paper.map_or(NONE, |p| p.reward.1),
            cell(s.avg_reward, 2),
            higher_pct(s.avg_reward, base.and_then(|b| b.avg_reward)),
            paper.map_or(NONE.into(), |p| format!("{:.2}", p.avg_reward.0)),
            paper.map_or(NONE, |p| p.avg_reward.1),
        );
    }
}

/// How many runs found the A* length (on terrain: the fastest path's seconds), and their path
/// lengths (and seconds), beside the paper's paths.
fn optimal_path_table(md: &mut String, world: &WorldMap, summaries: &[AlgoSummary]) {
    let name = world.name.as_str();
    let _ = writeln!(md, "\n### Optimal path\n");
    let (rule, seconds_head) = match &world.terrain {
        None => (
            format!("in exactly the A* length ({} moves)", world.shortest_path),
            "",
        ),
        Some(t) => (
            format!(
                "as fast as the cost-aware A* path on the ground ({} moves, {:.1} s)",
                t.fastest_path, t.fastest_path_seconds
            ),
            " path seconds |",
        ),
    };
    let _ = writeln!(
        md,
        "A run finds the optimal path when its greedy (epsilon = 0) rollout reaches the goal \
         {rule}. Path moves are over the runs that reach the goal.\n"
    );
    let _ = writeln!(
        md,
        "| algorithm | optimal path | reaches goal | path moves |{seconds_head} paper path | train seconds |\n\
         |---|---|---|---|{}---|---|",
        if world.terrain.is_some() { "---|" } else { "" }
    );
    for s in summaries {
        let optimal = |yes: bool| if yes { "optimal" } else { "not optimal" };
        let paper = match (paper_row(name, &s.algo), paper_ablation(name, &s.algo)) {
            (Some(p), _) => format!("{} moves ({})", p.path.0, optimal(p.path.1)),
            // Table 6 says whether the ablations found the optimum, not how long their paths were.
            (None, Some(a)) => format!("{} (Table 6)", optimal(a.optimal)),
            (None, None) => NONE.into(),
        };
        let seconds = match world.terrain {
            Some(_) => format!(" {} |", cell(s.seconds, 1)),
            None => String::new(),
        };
        let _ = writeln!(
            md,
            "| {} | {} of {} | {} of {} | {} |{seconds} {} | {} |",
            s.algo,
            s.optimal,
            s.runs,
            s.reached,
            s.runs,
            cell(s.path, 1),
            paper,
            cell(s.train_seconds, 1),
        );
    }
}

/// Table 6: the two ablations against `iddqn`, when `iddqn` and one of them were run.
fn ablation_table(md: &mut String, world: &str, summaries: &[AlgoSummary]) {
    let Some(full) = summaries.iter().find(|s| s.algo == "iddqn") else {
        return;
    };
    let columns: Vec<&AlgoSummary> = PAPER_ABLATION
        .iter()
        .filter_map(|a| summaries.iter().find(|s| s.algo == a.algo))
        .collect();
    if columns.len() < 2 {
        return;
    }
    let has_paper = columns
        .iter()
        .any(|s| paper_ablation(world, &s.algo).is_some());
    let _ = writeln!(
        md,
        "### Ablations against iddqn{}\n",
        if has_paper { " (paper Table 6)" } else { "" }
    );
    let _ = writeln!(
        md,
        "Percentages against `iddqn`: episodes (iddqn - x) / iddqn, rewards (x - iddqn) / |iddqn|.\n"
    );
    let mut header = String::from("| | ");
    let mut rule = String::from("|---|");
    for s in &columns {
        header.push_str(&format!("{} | ", s.algo));
        rule.push_str("---|");
    }
    if has_paper {
        for s in &columns {
            header.push_str(&format!("paper {} | ", s.algo));
            rule.push_str("---|");
        }
    }
    let _ = writeln!(md, "{}\n{rule}", header.trim_end());
    type Ours<'a> = &'a dyn Fn(&AlgoSummary) -> String;
    type Theirs<'a> = &'a dyn Fn(&super::paper::PaperAblation) -> String;
    let mut line = |label: &str, ours: Ours, theirs: Theirs| {
        let mut text = format!("| {label} |");
        for s in &columns {
            text.push_str(&format!(" {} |", ours(s)));
        }
        if has_paper {
            for s in &columns {
                let p = paper_ablation(world, &s.algo).map_or(NONE.into(), theirs);
                text.push_str(&format!(" {p} |"));
            }
        }
        let _ = writeln!(md, "{text}");
    };
    let yes_no = |b: bool| if b { "YES" } else { "NO" }.to_string();
    line(
        "optimal path",
        &|s| format!("{} of {}", s.optimal, s.runs),
        &|p| yes_no(p.optimal),
    );
    line(
        "episodes to step convergence",
        &|s| format!("{} ({} converged)", cell(s.step, 1), s.converged(s.step)),
        &|p| p.step.0.to_string(),
    );
    line("vs iddqn", &|s| fewer_pct(s.step, full.step), &|p| {
        p.step.1.to_string()
    });
    line(
        "episodes to reward convergence",
        &|s| {
            format!(
                "{} ({} converged)",
                cell(s.reward, 1),
                s.converged(s.reward)
            )
        },
        &|p| p.reward.0.to_string(),
    );
    line("vs iddqn", &|s| fewer_pct(s.reward, full.reward), &|p| {
        p.reward.1.to_string()
    });
    line(
        "average reward after convergence",
        &|s| cell(s.avg_reward, 2),
        &|p| format!("{:.2}", p.avg_reward.0),
    );
    line(
        "vs iddqn",
        &|s| higher_pct(s.avg_reward, full.avg_reward),
        &|p| p.avg_reward.1.to_string(),
    );
    md.push('\n');
}

fn figures_legend(md: &mut String, figures: &[FigureNote]) {
    if figures.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "## Figures\n\n\
         Every figure in `figures/` is a PNG with an SVG of the same name beside it (its text \
         kept as text), and carries its own title, axis labels with units, tick labels and \
         legend, set in the DejaVu Sans font bundled with rover-sim. Curve figures: x is the \
         episode; each planner's curve is its mean over seeds per episode, each episode \
         averaged over the runs that reached it (the legend says when fewer runs contribute), \
         with a band of ± one standard deviation on the single-planner figures; the dashed grey \
         line is the optimum (A* moves on step figures, the A* path's return under the paper's \
         reward table on return figures). Map figures: row 0 at the bottom; the thick line in \
         the planner's colour is the greedy path most seeds share, thin lines the other seeds' \
         paths.\n"
    );
    let _ = writeln!(md, "| file | shows | x | y |\n|---|---|---|---|");
    for f in figures {
        let _ = writeln!(md, "| `{}` | {} | {} | {} |", f.file, f.shows, f.x, f.y);
    }
    let _ = writeln!(
        md,
        "\nColours of the planners (the same in every figure):\n"
    );
    let _ = writeln!(md, "| planner | colour |\n|---|---|");
    for (algo, swatch) in palette::PLANNERS {
        let _ = writeln!(md, "| {algo} | {} (`{}`) |", swatch.name, swatch.hex());
    }
    let optimum = palette::OPTIMUM;
    let _ = writeln!(
        md,
        "| A* optimum | {} (`{}`) |",
        optimum.name,
        optimum.hex()
    );
    md.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentages_follow_the_papers_convention() {
        let s = |m: f64| Spread::of([m]);
        // Table 2: DQN 983 against DDQN 818 is -20.17%; IDDQN 598 is +26.89%.
        assert_eq!(fewer_pct(s(983.0), s(818.0)), "-20.17%");
        assert_eq!(fewer_pct(s(598.0), s(818.0)), "+26.89%");
        // Table 3: 9.10 against 8.25 is +10.30%.
        assert_eq!(higher_pct(s(9.10), s(8.25)), "+10.30%");
        assert_eq!(fewer_pct(None, s(818.0)), NONE);
        assert_eq!(higher_pct(s(1.0), None), NONE);
    }

    #[test]
    fn a_spread_of_one_value_shows_the_mean_alone() {
        assert_eq!(Spread::of([598.0]).unwrap().cell(1), "598.0");
        assert_eq!(Spread::of([2.0, 4.0]).unwrap().cell(2), "3.00 ± 1.41");
    }
}
