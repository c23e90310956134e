//! World names that stand for generated worlds: `gen:KIND:S` is the world of one seed and
//! `gen:KIND:A..B` the set of seeds A to B-1, anywhere a world is accepted. Every generated
//! world of a name uses the default options (30 x 30 m, 30 x 30 cells, the kind's density).

use super::GenKind;
use crate::error::NameError;

/// The most worlds one `gen:KIND:A..B` may name.
pub const MAX_SET_SIZE: u64 = 1_000_000;

/// One world name: a file or bundled world, or a generated one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum WorldName {
    /// A file path or the name of a bundled world.
    File(String),
    /// `gen:KIND:S`.
    Generated {
        /// The generator.
        kind: GenKind,
        /// Its seed.
        seed: u64,
    },
}

impl std::fmt::Display for WorldName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorldName::File(name) => f.write_str(name),
            WorldName::Generated { kind, seed } => write!(f, "gen:{kind}:{seed}"),
        }
    }
}

/// What a `gen:` name holds: one seed, or a half-open range of seeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GenSeeds {
    /// `gen:KIND:S`.
    One(u64),
    /// `gen:KIND:A..B`: seeds A to B-1.
    Range(u64, u64),
}

/// Parses a name starting with `gen:`; `Ok(None)` for any other name. The error is one line
/// naming what is wrong.
pub fn parse_gen_name(name: &str) -> Result<Option<(GenKind, GenSeeds)>, NameError> {
    let Some(rest) = name.strip_prefix("gen:") else {
        return Ok(None);
    };
    let kinds = GenKind::ALL.map(GenKind::name).join(", ");
    let Some((kind, seeds)) = rest.split_once(':') else {
        return Err(NameError::NotGenForm {
            name: name.to_string(),
            kinds,
        });
    };
    let kind = GenKind::from_name(kind).ok_or_else(|| NameError::NoGenerator {
        name: name.to_string(),
        kind: kind.to_string(),
        kinds,
    })?;
    let number = |text: &str| {
        text.parse::<u64>().map_err(|_| NameError::BadSeed {
            name: name.to_string(),
            text: text.to_string(),
        })
    };
    let seeds = match seeds.split_once("..") {
        None => GenSeeds::One(number(seeds)?),
        Some((a, b)) => {
            let (a, b) = (number(a)?, number(b)?);
            if b <= a {
                return Err(NameError::EmptyRange {
                    name: name.to_string(),
                    range: (a, b),
                });
            }
            if b - a > MAX_SET_SIZE {
                return Err(NameError::TooMany {
                    name: name.to_string(),
                    count: b - a,
                    max: MAX_SET_SIZE,
                });
            }
            GenSeeds::Range(a, b)
        }
    };
    Ok(Some((kind, seeds)))
}

/// The worlds of a list of names (each a file, a bundled name, `gen:KIND:S` or
/// `gen:KIND:A..B`), in order.
pub fn expand_world_set<S: AsRef<str>>(names: &[S]) -> Result<Vec<WorldName>, NameError> {
    let mut out = Vec::new();
    for name in names {
        let name = name.as_ref().trim();
        if name.is_empty() {
            continue;
        }
        match parse_gen_name(name)? {
            None => out.push(WorldName::File(name.to_string())),
            Some((kind, GenSeeds::One(seed))) => out.push(WorldName::Generated { kind, seed }),
            Some((kind, GenSeeds::Range(a, b))) => {
                out.extend((a..b).map(|seed| WorldName::Generated { kind, seed }))
            }
        }
    }
    if out.is_empty() {
        return Err(NameError::NoWorld);
    }
    Ok(out)
}

/// The warning for training worlds drawn from the held-out test range, if any are.
pub fn test_seed_warning(names: &[WorldName]) -> Option<String> {
    let held_out = names
        .iter()
        .filter(
            |n| matches!(n, WorldName::Generated { seed, .. } if *seed >= super::TEST_SEEDS_FROM),
        )
        .count();
    (held_out > 0).then(|| {
        format!(
            "{held_out} training world(s) have seeds from {} up, the held-out test range: results on that range no longer measure unseen worlds",
            super::TEST_SEEDS_FROM
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gen_names_parse_and_bad_ones_say_why() {
        assert_eq!(
            parse_gen_name("gen:maze:7"),
            Ok(Some((GenKind::Maze, GenSeeds::One(7))))
        );
        assert_eq!(
            parse_gen_name("gen:rocks:1000000..1000200"),
            Ok(Some((
                GenKind::Rocks,
                GenSeeds::Range(1_000_000, 1_000_200)
            )))
        );
        assert_eq!(parse_gen_name("complex.ron"), Ok(None));
        let err = |n: &str| parse_gen_name(n).unwrap_err().to_string();
        assert!(
            err("gen:lava:1").contains("no generator `lava`"),
            "{}",
            err("gen:lava:1")
        );
        assert!(err("gen:maze").contains("gen:KIND:SEED"));
        assert!(err("gen:maze:x").contains("`x` is not a seed"));
        assert!(err("gen:maze:5..5").contains("is empty"));
        assert!(err("gen:maze:-1").contains("not a seed"));
        assert!(err("gen:maze:0..2000000").contains("limit"));
    }

    #[test]
    fn world_sets_expand_in_order() {
        let set = expand_world_set(&["simple", "gen:orchard:3..5", "gen:maze:9"]).unwrap();
        let names: Vec<String> = set.iter().map(|w| w.to_string()).collect();
        assert_eq!(
            names,
            ["simple", "gen:orchard:3", "gen:orchard:4", "gen:maze:9"]
        );
        assert!(expand_world_set::<&str>(&[]).is_err());
    }
}
