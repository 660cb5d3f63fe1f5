//! Named coordinate frames joined by static or timed transforms.

use crate::{CoreError, Pose, PoseRecord, Result, Trajectory};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The transform from a child frame into its parent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrameTransform {
    /// A fixed `T_parent_child` (an extrinsic calibration).
    Static(PoseRecord),
    /// `T_parent_child` over time (a platform moving in the map).
    Timed(Trajectory),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Edge {
    parent: String,
    transform: FrameTransform,
}

/// A forest of named frames. Each frame has at most one parent; [`FrameTree::lookup`] composes
/// transforms through the nearest common ancestor, so any two connected frames can be related.
///
/// Deserialisation rebuilds the tree edge by edge through [`FrameTree::add`], so a file cannot
/// smuggle in a cycle or a broken pose.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(
    try_from = "BTreeMap<String, Option<Edge>>",
    into = "BTreeMap<String, Option<Edge>>"
)]
pub struct FrameTree {
    /// Every known frame; roots map to `None`.
    frames: BTreeMap<String, Option<Edge>>,
}

impl TryFrom<BTreeMap<String, Option<Edge>>> for FrameTree {
    type Error = CoreError;
    fn try_from(frames: BTreeMap<String, Option<Edge>>) -> Result<Self> {
        let mut tree = FrameTree::new();
        for (name, edge) in frames {
            match edge {
                None => tree.add_root(&name),
                Some(e) => tree.add(&e.parent, &name, e.transform)?,
            }
        }
        Ok(tree)
    }
}

impl From<FrameTree> for BTreeMap<String, Option<Edge>> {
    fn from(tree: FrameTree) -> Self {
        tree.frames
    }
}

impl FrameTree {
    /// An empty tree.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a frame without a parent (e.g. `map`). Adding a frame that exists already is a no-op.
    pub fn add_root(&mut self, name: &str) {
        self.frames.entry(name.to_owned()).or_insert(None);
    }

    /// Adds `T_parent_child` as a static transform. See [`FrameTree::add`].
    pub fn add_static(&mut self, parent: &str, child: &str, t_parent_child: Pose) -> Result<()> {
        self.add(
            parent,
            child,
            FrameTransform::Static(PoseRecord::from(&t_parent_child)),
        )
    }

    /// Joins `child` under `parent` (the parent is created as a root if new). Refused when the
    /// child already has a parent, when the two are the same frame, or when the child is an
    /// ancestor of the parent (that would close a cycle).
    pub fn add(&mut self, parent: &str, child: &str, transform: FrameTransform) -> Result<()> {
        if parent == child {
            return Err(CoreError::FrameTree(format!(
                "frame '{child}' cannot be its own parent"
            )));
        }
        if let FrameTransform::Static(rec) = &transform
            && rec.to_pose().is_none()
        {
            return Err(CoreError::FrameTree(format!(
                "transform {parent} -> {child} is not a finite rigid pose"
            )));
        }
        if let Some(Some(edge)) = self.frames.get(child) {
            return Err(CoreError::FrameTree(format!(
                "frame '{child}' already has parent '{}'",
                edge.parent
            )));
        }
        if self.chain_to_root(parent).iter().any(|f| f == child) {
            return Err(CoreError::FrameTree(format!(
                "adding {parent} -> {child} would make a cycle"
            )));
        }
        self.add_root(parent);
        self.frames.insert(
            child.to_owned(),
            Some(Edge {
                parent: parent.to_owned(),
                transform,
            }),
        );
        Ok(())
    }

    /// True when the frame is known.
    pub fn contains(&self, name: &str) -> bool {
        self.frames.contains_key(name)
    }

    /// All frame names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.frames.keys().map(String::as_str)
    }

    /// The parent of a frame and its transform, `None` for a root or an unknown frame.
    pub fn parent(&self, name: &str) -> Option<(&str, &FrameTransform)> {
        self.frames
            .get(name)
            .and_then(|e| e.as_ref())
            .map(|e| (e.parent.as_str(), &e.transform))
    }

    /// Frames from `name` up to its root, `name` first (empty for an unknown frame).
    fn chain_to_root(&self, name: &str) -> Vec<String> {
        let mut chain = Vec::new();
        let mut cur = name;
        while self.frames.contains_key(cur) {
            chain.push(cur.to_owned());
            match self.parent(cur) {
                Some((p, _)) => cur = p,
                None => break,
            }
        }
        chain
    }

    /// `T_ancestor_frame` along the chain, evaluating timed transforms at `stamp_ns`.
    fn to_ancestor(&self, chain: &[String], stamp_ns: Option<u64>) -> Result<Pose> {
        let mut t = Pose::identity();
        for frame in &chain[..chain.len() - 1] {
            let (_, tf) = self
                .parent(frame)
                .ok_or_else(|| CoreError::UnknownFrame(frame.clone()))?;
            let step = match tf {
                FrameTransform::Static(rec) => rec
                    .to_pose()
                    .ok_or_else(|| CoreError::FrameTree(format!("bad transform of '{frame}'")))?,
                FrameTransform::Timed(traj) => {
                    let at = stamp_ns.ok_or_else(|| CoreError::Timed {
                        frame: frame.clone(),
                        problem: "timed transform looked up without a time".into(),
                    })?;
                    traj.interpolate(at).map_err(|e| CoreError::Timed {
                        frame: frame.clone(),
                        problem: e.to_string(),
                    })?
                }
            };
            t = step * t;
        }
        Ok(t)
    }

    /// `T_a_b` (maps coordinates of frame `b` into frame `a`) between frames joined by static
    /// transforms only.
    pub fn lookup(&self, a: &str, b: &str) -> Result<Pose> {
        self.lookup_at(a, b, None)
    }

    /// `T_a_b` at a time: timed transforms on the path are interpolated at `stamp_ns`.
    /// Errors for unknown frames, frames in different trees, and timed transforms without a time.
    pub fn lookup_at(&self, a: &str, b: &str, stamp_ns: Option<u64>) -> Result<Pose> {
        for f in [a, b] {
            if !self.contains(f) {
                return Err(CoreError::UnknownFrame(f.to_owned()));
            }
        }
        let chain_a = self.chain_to_root(a);
        let chain_b = self.chain_to_root(b);
        let common = chain_a
            .iter()
            .position(|f| chain_b.contains(f))
            .ok_or_else(|| {
                CoreError::FrameTree(format!("frames '{a}' and '{b}' are not connected"))
            })?;
        let ancestor = &chain_a[common];
        let pos_b = chain_b.iter().position(|f| f == ancestor).unwrap_or(0);
        let t_anc_a = self.to_ancestor(&chain_a[..=common], stamp_ns)?;
        let t_anc_b = self.to_ancestor(&chain_b[..=pos_b], stamp_ns)?;
        Ok(t_anc_a.inverse() * t_anc_b)
    }
}
