//! The eight planners (docs/planners.md) as presets over the learner's parts: each is the
//! default config with its target rule, replay, n-step, loss and action mask set.

use serde::{Deserialize, Serialize};

use super::config::{ActionMask, LearnerConfig, LossKind, ReplayKind, TargetRule};

/// The planners by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
pub enum Algo {
    /// Q-network + target network, max target, uniform replay.
    #[value(name = "dqn")]
    #[serde(rename = "dqn")]
    Dqn,
    /// Double DQN: online net picks a', target net values it.
    #[value(name = "ddqn")]
    #[serde(rename = "ddqn")]
    Ddqn,
    /// DQN + tabu list on cells visited this episode.
    #[value(name = "tls-dqn")]
    #[serde(rename = "tls-dqn")]
    TlsDqn,
    /// DDQN with 3-step returns.
    #[value(name = "ms-ddqn")]
    #[serde(rename = "ms-ddqn")]
    MsDdqn,
    /// MS-DDQN + two-pool (near-obstacle) replay.
    #[value(name = "ecms-ddqn")]
    #[serde(rename = "ecms-ddqn")]
    EcmsDdqn,
    /// Ablation: DDQN + Module A (sum-tree prioritized replay).
    #[value(name = "iddqn-a")]
    #[serde(rename = "iddqn-a")]
    IddqnA,
    /// Ablation: DDQN + Module B (second-order TD error).
    #[value(name = "iddqn-b")]
    #[serde(rename = "iddqn-b")]
    IddqnB,
    /// DDQN + Module A + Module B.
    #[value(name = "iddqn")]
    #[serde(rename = "iddqn")]
    Iddqn,
}

impl Algo {
    /// All planners, in the paper's order.
    pub const ALL: [Algo; 8] = [
        Algo::Dqn,
        Algo::Ddqn,
        Algo::TlsDqn,
        Algo::MsDdqn,
        Algo::EcmsDdqn,
        Algo::IddqnA,
        Algo::IddqnB,
        Algo::Iddqn,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Algo::Dqn => "dqn",
            Algo::Ddqn => "ddqn",
            Algo::TlsDqn => "tls-dqn",
            Algo::MsDdqn => "ms-ddqn",
            Algo::EcmsDdqn => "ecms-ddqn",
            Algo::IddqnA => "iddqn-a",
            Algo::IddqnB => "iddqn-b",
            Algo::Iddqn => "iddqn",
        }
    }

    /// A planner by name.
    pub fn parse(name: &str) -> Option<Algo> {
        Algo::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The learner config of this planner: shared defaults, its own parts.
    pub fn config(self) -> LearnerConfig {
        let base = LearnerConfig::default();
        let prioritized = base.replay;
        let second_order = base.loss;
        let (target, replay, n_step, loss, mask) = match self {
            Algo::Dqn => (
                TargetRule::Max,
                ReplayKind::Uniform,
                1,
                LossKind::Td,
                ActionMask::None,
            ),
            Algo::Ddqn => (
                TargetRule::Double,
                ReplayKind::Uniform,
                1,
                LossKind::Td,
                ActionMask::None,
            ),
            Algo::TlsDqn => (
                TargetRule::Max,
                ReplayKind::Uniform,
                1,
                LossKind::Td,
                ActionMask::Tabu,
            ),
            Algo::MsDdqn => (
                TargetRule::Double,
                ReplayKind::Uniform,
                3,
                LossKind::Td,
                ActionMask::None,
            ),
            Algo::EcmsDdqn => (
                TargetRule::Double,
                ReplayKind::TwoPool,
                3,
                LossKind::Td,
                ActionMask::None,
            ),
            Algo::IddqnA => (
                TargetRule::Double,
                prioritized,
                1,
                LossKind::Td,
                ActionMask::None,
            ),
            Algo::IddqnB => (
                TargetRule::Double,
                ReplayKind::Uniform,
                1,
                second_order,
                ActionMask::None,
            ),
            Algo::Iddqn => (
                TargetRule::Double,
                prioritized,
                1,
                second_order,
                ActionMask::None,
            ),
        };
        LearnerConfig {
            algo: self.name().into(),
            target,
            replay,
            n_step,
            loss,
            mask,
            ..base
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_presets_differ_only_in_their_parts() {
        for algo in Algo::ALL {
            assert_eq!(Algo::parse(algo.name()), Some(algo));
            let c = algo.config();
            let base = LearnerConfig::default();
            assert_eq!(
                (c.gamma, c.hidden.clone(), c.episodes),
                (base.gamma, base.hidden.clone(), base.episodes)
            );
        }
        assert_eq!(Algo::MsDdqn.config().n_step, 3);
        assert_eq!(Algo::TlsDqn.config().mask, ActionMask::Tabu);
        assert!(matches!(
            Algo::Iddqn.config().replay,
            ReplayKind::Prioritized { .. }
        ));
        assert!(matches!(
            Algo::Iddqn.config().loss,
            LossKind::SecondOrderTd { .. }
        ));
        assert!(matches!(Algo::IddqnA.config().loss, LossKind::Td));
        assert!(matches!(Algo::IddqnB.config().replay, ReplayKind::Uniform));
        // The whole table of parts (docs/planners.md): target, replay, n-step, loss, mask.
        let parts = |a: Algo| {
            let c = a.config();
            let replay = match c.replay {
                ReplayKind::Uniform => "uniform",
                ReplayKind::Prioritized { .. } => "prioritized",
                ReplayKind::TwoPool => "two-pool",
            };
            let loss = match c.loss {
                LossKind::Td => "td",
                LossKind::SecondOrderTd { .. } => "second-order",
            };
            (c.target, replay, c.n_step, loss, c.mask)
        };
        use ActionMask::{None as All, Tabu};
        use TargetRule::{Double, Max};
        let table = [
            (Algo::Dqn, (Max, "uniform", 1, "td", All)),
            (Algo::Ddqn, (Double, "uniform", 1, "td", All)),
            (Algo::TlsDqn, (Max, "uniform", 1, "td", Tabu)),
            (Algo::MsDdqn, (Double, "uniform", 3, "td", All)),
            (Algo::EcmsDdqn, (Double, "two-pool", 3, "td", All)),
            (Algo::IddqnA, (Double, "prioritized", 1, "td", All)),
            (Algo::IddqnB, (Double, "uniform", 1, "second-order", All)),
            (Algo::Iddqn, (Double, "prioritized", 1, "second-order", All)),
        ];
        for (algo, expected) in table {
            assert_eq!(parts(algo), expected, "{}", algo.name());
        }
    }
}
