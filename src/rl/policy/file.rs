//! A policy's file: safetensors (`w0, b0, w1, ...`, f32, row-major; the whole-map network's
//! parameters as one tensor `vprop`) whose metadata carries the config, grid size and world,
//! written with its header's keys in a fixed order, and read with every check a file from
//! elsewhere needs.

use std::path::Path;

use rapier2d::na::{DMatrix, DVector};
use safetensors::tensor::{Dtype, SafeTensors};

use super::{Net, Policy};
use crate::env::Encoding;
use crate::error::PolicyError;
use crate::rl::config::LearnerConfig;
use crate::rl::net::Mlp;
use crate::rl::vprop::{self, VProp};

const META_CONFIG: &str = "rover_sim.config";
/// The largest policy file read (the default 900-128-4 network takes about 470 kB).
const MAX_POLICY_FILE_BYTES: u64 = 1 << 30;
const META_GRID: &str = "rover_sim.grid";
const META_WORLD: &str = "rover_sim.world";
/// The name of the whole-map network's tensor in a policy file.
const VPROP_TENSOR: &str = "vprop";

impl Policy {
    /// Saves the policy as safetensors with its config, grid size and world in the metadata.
    /// The bytes depend only on the policy and its arguments: the header is written with its
    /// keys in a fixed order (the `safetensors` crate writes metadata from a `HashMap`, whose
    /// order changes from run to run), so the same seed gives the same file.
    pub fn save(&self, path: &Path, grid: (usize, usize), world: &str) -> Result<(), PolicyError> {
        let tensors = self.tensors();
        let mut header = String::new();
        self.write_header(&mut header, grid, world, &tensors)?;
        let offset: usize = tensors.iter().map(|t| t.2.len()).sum();
        let mut out = Vec::with_capacity(8 + header.len() + offset);
        out.extend_from_slice(&(header.len() as u64).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        for (_, _, data) in &tensors {
            out.extend_from_slice(data);
        }
        crate::atomic_write::write_atomically(path, &out).map_err(PolicyError::Write)
    }

    /// The network's tensors (name, shape, little-endian f32 bytes), sorted by name.
    fn tensors(&self) -> Vec<(String, Vec<usize>, Vec<u8>)> {
        let bytes = |values: &mut dyn Iterator<Item = f32>| -> Vec<u8> {
            values.flat_map(f32::to_le_bytes).collect()
        };
        let mut tensors: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
        match &self.net {
            Net::Mlp(net) => {
                for l in 0..net.layers() {
                    let w = &net.weights()[l];
                    let row_major = bytes(
                        &mut (0..w.nrows()).flat_map(|r| (0..w.ncols()).map(move |c| w[(r, c)])),
                    );
                    tensors.push((format!("w{l}"), vec![w.nrows(), w.ncols()], row_major));
                    let b = &net.biases()[l];
                    tensors.push((
                        format!("b{l}"),
                        vec![b.len()],
                        bytes(&mut b.iter().copied()),
                    ));
                }
            }
            Net::WholeMap(net) => {
                let p = net.params();
                tensors.push((
                    VPROP_TENSOR.into(),
                    vec![p.len()],
                    bytes(&mut p.iter().copied()),
                ));
            }
        }
        tensors.sort_by(|a, b| a.0.cmp(&b.0));
        tensors
    }

    /// The safetensors header of `tensors` with the metadata, its keys in a fixed order,
    /// padded so that the data starts 8-byte aligned.
    fn write_header(
        &self,
        header: &mut String,
        grid: (usize, usize),
        world: &str,
        tensors: &[(String, Vec<usize>, Vec<u8>)],
    ) -> Result<(), PolicyError> {
        let format = |e: serde_json::Error| PolicyError::Format(e.to_string());
        header.push_str("{\"__metadata__\":{");
        let metadata = [
            (
                META_CONFIG,
                serde_json::to_string(&self.config).map_err(format)?,
            ),
            (META_GRID, format!("{}x{}", grid.0, grid.1)),
            (META_WORLD, world.to_string()),
        ];
        for (i, (key, value)) in metadata.iter().enumerate() {
            let sep = if i == 0 { "" } else { "," };
            header.push_str(&format!(
                "{sep}{}:{}",
                serde_json::to_string(key).map_err(format)?,
                serde_json::to_string(value).map_err(format)?
            ));
        }
        header.push('}');
        let mut offset = 0;
        for (name, shape, data) in tensors {
            header.push_str(&format!(
                ",{}:{{\"dtype\":\"F32\",\"shape\":{},\"data_offsets\":[{offset},{}]}}",
                serde_json::to_string(name).map_err(format)?,
                serde_json::to_string(shape).map_err(format)?,
                offset + data.len()
            ));
            offset += data.len();
        }
        header.push('}');
        // The data starts 8-byte aligned, as the safetensors crate writes it.
        while !header.len().is_multiple_of(8) {
            header.push(' ');
        }
        Ok(())
    }

    /// Loads a policy; returns it with the grid size it was trained on.
    pub fn load(path: &Path) -> Result<(Policy, (usize, usize)), PolicyError> {
        let size = std::fs::metadata(path)
            .map_err(|e| PolicyError::Io {
                path: path.to_path_buf(),
                cause: e,
            })?
            .len();
        if size > MAX_POLICY_FILE_BYTES {
            return Err(PolicyError::Corrupt {
                path: path.to_path_buf(),
                why: format!("{size} bytes, more than the {MAX_POLICY_FILE_BYTES}-byte limit"),
            });
        }
        let bytes = crate::input_file::read_regular(path, MAX_POLICY_FILE_BYTES).map_err(|e| {
            PolicyError::Io {
                path: path.to_path_buf(),
                cause: e,
            }
        })?;
        let corrupt = |why: String| PolicyError::Corrupt {
            path: path.to_path_buf(),
            why,
        };
        let (_, header) = SafeTensors::read_metadata(&bytes)
            .map_err(|e| corrupt(format!("not a safetensors file ({e})")))?;
        let tensors = SafeTensors::deserialize(&bytes)
            .map_err(|e| corrupt(format!("not a safetensors file ({e})")))?;
        let meta = header.metadata().clone().unwrap_or_default();
        let config_text = meta
            .get(META_CONFIG)
            .ok_or_else(|| corrupt("no rover-sim config in its metadata".into()))?;
        let config: LearnerConfig = serde_json::from_str(config_text)
            .map_err(|e| corrupt(format!("unreadable config in its metadata ({e})")))?;
        config
            .validate()
            .map_err(|e| corrupt(format!("its metadata holds an {e}")))?;
        let grid = meta
            .get(META_GRID)
            .and_then(|g| g.split_once('x'))
            .and_then(|(c, r)| Some((c.parse().ok()?, r.parse().ok()?)))
            .ok_or_else(|| corrupt("no grid size in its metadata".into()))?;
        if !(2..=1024).contains(&grid.0) || !(2..=1024).contains(&grid.1) {
            return Err(corrupt(format!(
                "its metadata gives a {}x{} grid (2 to 1024 cells per axis)",
                grid.0, grid.1
            )));
        }
        if config.encoding == Encoding::WholeMap {
            let params =
                read_tensor(&tensors, VPROP_TENSOR, &[vprop::PARAMETERS]).map_err(corrupt)?;
            if tensors.names().len() != 1 {
                return Err(corrupt(format!(
                    "has {} tensors, the whole-map planner has 1",
                    tensors.names().len()
                )));
            }
            let net = VProp::from_params(params)
                .ok_or_else(|| corrupt("bad whole-map parameters".into()))?;
            return Ok((Policy::whole_map(config, net), grid));
        }
        let mut sizes = vec![config.encoding.dim(grid.0, grid.1)];
        sizes.extend(&config.hidden);
        sizes.push(4);
        let mut w = Vec::new();
        let mut b = Vec::new();
        for l in 0..sizes.len() - 1 {
            let (rows, cols) = (sizes[l + 1], sizes[l]);
            let wl = read_tensor(&tensors, &format!("w{l}"), &[rows, cols]).map_err(corrupt)?;
            let bl = read_tensor(&tensors, &format!("b{l}"), &[rows]).map_err(corrupt)?;
            w.push(DMatrix::from_row_slice(rows, cols, &wl));
            b.push(DVector::from_vec(bl));
        }
        if tensors.names().len() != 2 * (sizes.len() - 1) {
            return Err(corrupt(format!(
                "has {} tensors, the config implies {}",
                tensors.names().len(),
                2 * (sizes.len() - 1)
            )));
        }
        let net = Mlp::from_parts(&sizes, w, b);
        Ok((Policy::new(config, net), grid))
    }
}

fn read_tensor(tensors: &SafeTensors, name: &str, shape: &[usize]) -> Result<Vec<f32>, String> {
    let t = tensors
        .tensor(name)
        .map_err(|_| format!("tensor {name} is missing"))?;
    if t.dtype() != Dtype::F32 || t.shape() != shape {
        return Err(format!(
            "tensor {name} is {:?} {:?}, expected F32 {shape:?}",
            t.dtype(),
            t.shape()
        ));
    }
    let values: Vec<f32> = t
        .data()
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if values.iter().any(|v| !v.is_finite()) {
        return Err(format!("tensor {name} holds NaN or infinite values"));
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::GridEnv;
    use crate::grid::Task;
    use crate::rl::{Algo, Learner};

    fn tiny_policy() -> (Policy, Task) {
        let world = crate::world::World::resolve("tiny.ron").unwrap();
        let task = Task::new(&world).unwrap();
        let config = Algo::Ddqn.config();
        let env = GridEnv::for_task(&task, config.reward);
        (Learner::new(config, &env, 3).policy_view(), task)
    }

    #[test]
    fn saving_twice_gives_the_same_bytes_and_loads_back_the_same_policy() {
        let (policy, task) = tiny_policy();
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        policy.save(&a, task.grid_size(), "tiny").unwrap();
        policy.save(&b, task.grid_size(), "tiny").unwrap();
        let bytes = std::fs::read(&a).unwrap();
        assert_eq!(bytes, std::fs::read(&b).unwrap());
        // The safetensors crate reads what we wrote.
        let parsed = SafeTensors::deserialize(&bytes).unwrap();
        assert_eq!(parsed.names().len(), 2 * policy.mlp().unwrap().layers());
        let (loaded, grid) = Policy::load(&a).unwrap();
        assert_eq!(grid, task.grid_size());
        assert_eq!(loaded, policy);
    }

    #[test]
    fn a_whole_map_policy_saves_as_one_tensor_and_loads_back() {
        let (_, task) = tiny_policy();
        let config = crate::rl::LearnerConfig {
            encoding: Encoding::WholeMap,
            ..Algo::Ddqn.config().for_world_set()
        };
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(4);
        let policy = Policy::whole_map(config, VProp::new(&mut rng));
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("w");
        policy.save(&file, task.grid_size(), "tiny").unwrap();
        let bytes = std::fs::read(&file).unwrap();
        let parsed = SafeTensors::deserialize(&bytes).unwrap();
        assert_eq!(parsed.names(), vec![VPROP_TENSOR]);
        let (loaded, _) = Policy::load(&file).unwrap();
        assert_eq!(loaded, policy);
        assert_eq!(loaded.digest(), policy.digest());
        assert!(loaded.mlp().is_none() && loaded.input_size().is_none());
        // It fits any grid it takes, whatever the size it was trained on.
        assert!(loaded.check_fits(&task, (30, 30)).is_ok());
    }

    #[test]
    fn metadata_that_disagrees_with_what_training_accepts_is_refused() {
        let (mut policy, task) = tiny_policy();
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("p");
        policy.config.encoding = crate::env::Encoding::LocalPatch { k: 4 };
        policy.save(&file, task.grid_size(), "tiny").unwrap();
        let err = Policy::load(&file).unwrap_err().to_string();
        assert!(
            err.contains("corrupt policy file") && err.contains("encoding.k"),
            "{err}"
        );
        // An even coarse view once panicked `plan` and `drive` (no middle block to index).
        policy.config.encoding = crate::env::Encoding::Egocentric {
            k: 9,
            coarse: 2,
            movers: false,
            counts: 0,
            terrain: false,
        };
        policy.save(&file, task.grid_size(), "tiny").unwrap();
        let err = Policy::load(&file).unwrap_err().to_string();
        assert!(err.contains("encoding.coarse"), "{err}");
        let (policy, _) = tiny_policy();
        policy.save(&file, (1, 2000), "tiny").unwrap();
        let err = Policy::load(&file).unwrap_err().to_string();
        assert!(err.contains("1x2000 grid"), "{err}");
    }
}
