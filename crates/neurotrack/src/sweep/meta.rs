//! The content of `sweep.json`: what identifies a sweep, its shard and its rows.

use super::kernel::{LaneKernel, LaneMath};
use crate::controllers::ControllerId;
use serde::{Deserialize, Serialize};

/// Version of the `sweep.json` format.
pub const SWEEP_JSON_FORMAT: u32 = 1;

/// What identifies a sweep in `sweep.json`: shards of one sweep have equal metadata.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepMeta {
    /// [`SWEEP_JSON_FORMAT`].
    pub format: u32,
    /// Sweep name.
    pub name: String,
    /// `grid` or `monte_carlo`.
    pub kind: String,
    /// Number of samples of the whole sweep.
    pub samples_total: usize,
    /// Controllers, in output order.
    pub controllers: Vec<ControllerId>,
    /// Parameter paths, sorted.
    pub params: Vec<String>,
    /// The requirements whose margins runs.csv holds (names, in the order of the columns).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub requirements: Vec<String>,
    /// The sweep file as parsed (JSON).
    pub definition: serde_json::Value,
    /// The resolved base scenario table, with the duration override (JSON).
    pub base_scenario: serde_json::Value,
    /// The lanes' math and kernel if the rows were not bit for bit the scalar runs. No sweep
    /// writes it (every kernel gives the scalar runs' bits); a `sweep.json` that has it is read,
    /// and merges only with shards whose record is equal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lanes: Option<LaneRecord>,
}

/// What computed a sweep's lanes when they are not bit for bit the scalar runs.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct LaneRecord {
    /// The math.
    pub math: LaneMath,
    /// The kernel that ran it.
    pub kernel: LaneKernel,
}

/// Shard information in `sweep.json`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct ShardInfo {
    /// This shard's index `i` (runs the samples with `index % count == i`).
    pub index: usize,
    /// Number of shards `N`.
    pub count: usize,
}

/// The content of `sweep.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepJson {
    /// The sweep.
    #[serde(flatten)]
    pub meta: SweepMeta,
    /// The shard these outputs hold (`0/1` for an unsharded or merged sweep).
    pub shard: ShardInfo,
    /// Number of rows in `runs.csv`.
    pub runs: usize,
    /// For merged outputs: how many shards were merged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub merged_from_shards: Option<usize>,
}
