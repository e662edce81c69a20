//! The individual: a GNP-RL program graph in a flat layout.
//!
//! Nodes are numbered `0` (start), `1 ..= n_j` (judgment), `n_j + 1 ..= n_j + n_p` (processing).
//! Every judgment/processing node holds `m` subnodes; subnode `p` of node `i` has the flat index
//! `s = (i - 1) * m + p` into `functions`, `params` and `q`, and its connections live at
//! `next[s * branches ..][.. branches]` (a processing subnode uses only the first slot, the others
//! are kept equal to it so that the layout is uniform).
//!
//! Invariants (checked by [`Program::validate`], kept by every operator of the crate):
//! * no connection points to the start node or to the node it leaves; every target is `< n`;
//! * every function index is in the library, every parameter in its function's range;
//! * every Q value is finite.

use crate::config::ProgramConfig;
use crate::task::Library;
use rand::RngExt;
use thiserror::Error;

/// The index of a node in a program (0 is the start node).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct NodeId(pub u32);

/// The three kinds of node (the paper's `NT_i`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NodeKind {
    Start,
    Judgment,
    Processing,
}

impl NodeKind {
    pub fn name(self) -> &'static str {
        match self {
            NodeKind::Start => "start",
            NodeKind::Judgment => "judgment",
            NodeKind::Processing => "processing",
        }
    }
}

/// An invariant a program breaks, naming the node and subnode.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ProgramError {
    #[error("the program's shape does not match: {0}")]
    Shape(String),
    #[error("node {node} subnode {subnode} branch {branch}: connection to {target} {why}")]
    BadConnection {
        node: u32,
        subnode: u32,
        branch: u32,
        target: u32,
        why: &'static str,
    },
    #[error("start node: connection to {target} {why}")]
    BadStart { target: u32, why: &'static str },
    #[error(
        "node {node} subnode {subnode}: {kind} function {function} does not exist (the library has {available})"
    )]
    BadFunction {
        node: u32,
        subnode: u32,
        kind: &'static str,
        function: u32,
        available: usize,
    },
    #[error("node {node} subnode {subnode}: parameter {param} outside [{min}, {max}]")]
    BadParam {
        node: u32,
        subnode: u32,
        param: i32,
        min: i32,
        max: i32,
    },
    #[error("node {node} subnode {subnode}: Q value {q} is not finite")]
    BadQ { node: u32, subnode: u32, q: f64 },
}

/// One GNP-RL individual. See the module documentation for the layout and its invariants.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub(crate) judgment_nodes: u32,
    pub(crate) processing_nodes: u32,
    pub(crate) subnodes: u32,
    pub(crate) branches: u32,
    pub(crate) start_next: u32,
    pub(crate) functions: Vec<u16>,
    pub(crate) params: Vec<i32>,
    pub(crate) q: Vec<f64>,
    pub(crate) next: Vec<u32>,
}

impl Program {
    /// A program of the given shape whose every subnode runs function 0 with its range's minimum
    /// and connects every branch to the next node (cyclically); the start node points to node 1.
    /// Meant for hand-building programs with the setters below.
    pub fn blank(config: &ProgramConfig, library: &Library) -> Program {
        let n = config.judgment_nodes + config.processing_nodes;
        assert!(
            n >= 2 && config.subnodes.per_node() >= 1,
            "ProgramConfig must be validated first"
        );
        let subnodes = config.subnodes.per_node();
        let branches = library.branches() as u32;
        let total = (n * subnodes) as usize;
        let mut program = Program {
            judgment_nodes: config.judgment_nodes,
            processing_nodes: config.processing_nodes,
            subnodes,
            branches,
            start_next: 1,
            functions: vec![0; total],
            params: vec![0; total],
            q: vec![0.0; total],
            next: vec![0; total * branches as usize],
        };
        for node in 1..=n {
            let target = node % n + 1;
            for p in 0..subnodes {
                let s = program.flat(node, p);
                program.params[s] = program.range_of(library, node, 0).min;
                program.next[s * branches as usize..][..branches as usize].fill(target);
            }
        }
        program
    }

    /// A random individual (paper §2.4): random connections, functions and parameters, Q = 0.
    pub fn random(config: &ProgramConfig, library: &Library, rng: &mut crate::GnpRng) -> Program {
        let mut program = Program::blank(config, library);
        program.start_next = rng.random_range(1..=program.node_count() - 1);
        for node in 1..program.node_count() {
            let kind = program.kind(NodeId(node));
            let functions = program.functions_of_kind(library, kind);
            for p in 0..program.subnodes {
                let s = program.flat(node, p);
                let function = rng.random_range(0..functions);
                program.functions[s] = function as u16;
                let range = program.range_of(library, node, function);
                program.params[s] = rng.random_range(range.min..=range.max);
                for b in 0..program.connection_count(kind) {
                    let target = program.random_target(node, None, rng);
                    program.set_next_raw(s, kind, b, target);
                }
            }
        }
        program
    }

    // ----- shape -----

    pub fn node_count(&self) -> u32 {
        1 + self.judgment_nodes + self.processing_nodes
    }

    pub fn judgment_nodes(&self) -> u32 {
        self.judgment_nodes
    }

    pub fn processing_nodes(&self) -> u32 {
        self.processing_nodes
    }

    /// Subnodes per macro node, `m`.
    pub fn subnodes(&self) -> u32 {
        self.subnodes
    }

    /// Branches of a judgment subnode.
    pub fn branches(&self) -> u32 {
        self.branches
    }

    pub fn kind(&self, node: NodeId) -> NodeKind {
        if node.0 == 0 {
            NodeKind::Start
        } else if node.0 <= self.judgment_nodes {
            NodeKind::Judgment
        } else {
            NodeKind::Processing
        }
    }

    /// Connections of one subnode of a node of this kind.
    pub fn connection_count(&self, kind: NodeKind) -> u32 {
        match kind {
            NodeKind::Judgment => self.branches,
            NodeKind::Processing | NodeKind::Start => 1,
        }
    }

    // ----- reading genes -----

    pub fn start_next(&self) -> NodeId {
        NodeId(self.start_next)
    }

    pub fn function(&self, node: NodeId, subnode: u32) -> u32 {
        u32::from(self.functions[self.flat(node.0, subnode)])
    }

    pub fn param(&self, node: NodeId, subnode: u32) -> i32 {
        self.params[self.flat(node.0, subnode)]
    }

    pub fn q(&self, node: NodeId, subnode: u32) -> f64 {
        self.q[self.flat(node.0, subnode)]
    }

    pub fn next(&self, node: NodeId, subnode: u32, branch: u32) -> NodeId {
        let s = self.flat(node.0, subnode);
        NodeId(self.next[s * self.branches as usize + branch as usize])
    }

    /// All Q values, subnode by subnode in node order.
    pub fn q_values(&self) -> &[f64] {
        &self.q
    }

    // ----- writing genes (for hand-built programs; `validate` afterwards) -----

    pub fn set_start_next(&mut self, target: NodeId) {
        self.start_next = target.0;
    }

    /// Sets function, parameter and connections of a subnode (`next` has one target for a
    /// processing node, `branches` for a judgment node). Q is left unchanged.
    pub fn set_subnode(
        &mut self,
        node: NodeId,
        subnode: u32,
        function: u32,
        param: i32,
        next: &[NodeId],
    ) {
        let kind = self.kind(node);
        assert_eq!(
            next.len() as u32,
            self.connection_count(kind),
            "wrong number of connections for a {} node",
            kind.name()
        );
        let s = self.flat(node.0, subnode);
        self.functions[s] = function as u16;
        self.params[s] = param;
        for (b, target) in next.iter().enumerate() {
            self.set_next_raw(s, kind, b as u32, target.0);
        }
    }

    pub fn set_q(&mut self, node: NodeId, subnode: u32, q: f64) {
        let s = self.flat(node.0, subnode);
        self.q[s] = q;
    }

    /// Sets every Q value to 0.
    pub fn reset_q(&mut self) {
        self.q.fill(0.0);
    }

    // ----- the adaptive number of subnodes (crate::adaptive) -----

    /// Gives every subnode from index `active` on an optimistic Q — at least the best Q among
    /// the node's first `active` subnodes — so that greedy choice tries the new alternatives.
    pub(crate) fn make_alternatives_selectable(&mut self, active: u32) {
        let m = self.subnodes as usize;
        let active = (active as usize).min(m);
        for node in 1..self.node_count() {
            let base = self.flat(node, 0);
            let qs = &mut self.q[base..base + m];
            let best = qs[..active]
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            for q in &mut qs[active..] {
                *q = q.max(best);
            }
        }
    }

    /// Orders each node's subnodes by Q, highest first (stable among equals), so that the first
    /// `base_subnodes` — the selectable ones — are the most valuable. Returns where every flat
    /// subnode index went.
    pub(crate) fn order_subnodes_by_q(&mut self) -> Vec<usize> {
        let m = self.subnodes as usize;
        let stride = self.branches as usize;
        let mut moved: Vec<usize> = (0..self.q.len()).collect();
        for node in 1..self.node_count() {
            let base = self.flat(node, 0);
            let mut order: Vec<usize> = (0..m).collect();
            order.sort_by(|&a, &b| self.q[base + b].total_cmp(&self.q[base + a]));
            let functions: Vec<u16> = order.iter().map(|&p| self.functions[base + p]).collect();
            let params: Vec<i32> = order.iter().map(|&p| self.params[base + p]).collect();
            let q: Vec<f64> = order.iter().map(|&p| self.q[base + p]).collect();
            let next: Vec<u32> = order
                .iter()
                .flat_map(|&p| self.next[(base + p) * stride..(base + p + 1) * stride].to_vec())
                .collect();
            self.functions[base..base + m].copy_from_slice(&functions);
            self.params[base..base + m].copy_from_slice(&params);
            self.q[base..base + m].copy_from_slice(&q);
            self.next[base * stride..(base + m) * stride].copy_from_slice(&next);
            for (new, &old) in order.iter().enumerate() {
                moved[base + old] = base + new;
            }
        }
        moved
    }

    // ----- invariants -----

    /// Checks every invariant of the module documentation against `library`.
    pub fn validate(&self, library: &Library) -> Result<(), ProgramError> {
        let n = self.node_count();
        let total = ((n - 1) * self.subnodes) as usize;
        if self.judgment_nodes + self.processing_nodes < 2 {
            return Err(ProgramError::Shape(
                "fewer than 2 judgment and processing nodes".into(),
            ));
        }
        if self.subnodes == 0 {
            return Err(ProgramError::Shape("0 subnodes per node".into()));
        }
        if self.branches as usize != library.branches() {
            return Err(ProgramError::Shape(format!(
                "{} branches per judgment, the library has {}",
                self.branches,
                library.branches()
            )));
        }
        if self.functions.len() != total
            || self.params.len() != total
            || self.q.len() != total
            || self.next.len() != total * self.branches as usize
        {
            return Err(ProgramError::Shape(
                "gene vectors of inconsistent length".into(),
            ));
        }
        if self.start_next == 0 {
            return Err(ProgramError::BadStart {
                target: 0,
                why: "points to the start node",
            });
        }
        if self.start_next >= n {
            return Err(ProgramError::BadStart {
                target: self.start_next,
                why: "does not exist",
            });
        }
        for node in 1..n {
            let kind = self.kind(NodeId(node));
            let available = self.functions_of_kind(library, kind);
            for p in 0..self.subnodes {
                let s = self.flat(node, p);
                let function = u32::from(self.functions[s]);
                if function as usize >= available {
                    return Err(ProgramError::BadFunction {
                        node,
                        subnode: p,
                        kind: kind.name(),
                        function,
                        available,
                    });
                }
                let range = self.range_of(library, node, function as usize);
                let param = self.params[s];
                if !range.contains(param) {
                    return Err(ProgramError::BadParam {
                        node,
                        subnode: p,
                        param,
                        min: range.min,
                        max: range.max,
                    });
                }
                if !self.q[s].is_finite() {
                    return Err(ProgramError::BadQ {
                        node,
                        subnode: p,
                        q: self.q[s],
                    });
                }
                let slots = &self.next[s * self.branches as usize..][..self.branches as usize];
                for (b, &target) in slots.iter().enumerate() {
                    let why = if target == 0 {
                        Some("points to the start node")
                    } else if target == node {
                        Some("points to its own node")
                    } else if target >= n {
                        Some("does not exist")
                    } else {
                        None
                    };
                    if let Some(why) = why {
                        return Err(ProgramError::BadConnection {
                            node,
                            subnode: p,
                            branch: b as u32,
                            target,
                            why,
                        });
                    }
                    if kind == NodeKind::Processing && target != slots[0] {
                        return Err(ProgramError::Shape(format!(
                            "node {node} subnode {p}: unused branch slots of a processing node differ"
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    // ----- crate internals -----

    #[inline]
    pub(crate) fn flat(&self, node: u32, subnode: u32) -> usize {
        debug_assert!(node >= 1 && node < self.node_count() && subnode < self.subnodes);
        ((node - 1) * self.subnodes + subnode) as usize
    }

    pub(crate) fn functions_of_kind(&self, library: &Library, kind: NodeKind) -> usize {
        match kind {
            NodeKind::Judgment => library.judgments().len(),
            NodeKind::Processing => library.processings().len(),
            NodeKind::Start => 0,
        }
    }

    pub(crate) fn range_of(
        &self,
        library: &Library,
        node: u32,
        function: usize,
    ) -> crate::ParamRange {
        match self.kind(NodeId(node)) {
            NodeKind::Judgment => library.judgments()[function],
            _ => library.processings()[function],
        }
    }

    /// Writes connection `branch` of flat subnode `s`; a processing subnode mirrors its one target
    /// into every slot.
    pub(crate) fn set_next_raw(&mut self, s: usize, kind: NodeKind, branch: u32, target: u32) {
        let b = self.branches as usize;
        match kind {
            NodeKind::Judgment => self.next[s * b + branch as usize] = target,
            _ => self.next[s * b..][..b].fill(target),
        }
    }

    /// A uniformly random valid target for a connection leaving `node` (never 0, never `node`),
    /// different from `avoid` when given and possible.
    pub(crate) fn random_target(
        &self,
        node: u32,
        avoid: Option<u32>,
        rng: &mut crate::GnpRng,
    ) -> u32 {
        let n = self.node_count();
        // Valid targets are 1..n without `node` (the start node 0 is never a target, so it has
        // nothing of its own to exclude) and without `avoid`: draw an index into that list and
        // step over the excluded values in ascending order.
        let own = (node >= 1).then_some(node);
        let other = avoid.filter(|&a| Some(a) != own && (1..n).contains(&a));
        let mut excluded = [own.unwrap_or(u32::MAX), other.unwrap_or(u32::MAX)];
        excluded.sort_unstable();
        let candidates = (n - 1) - u32::from(own.is_some()) - u32::from(other.is_some());
        if candidates == 0 {
            // Only one other node exists and it is the current target: nothing to change to.
            return avoid.unwrap_or(node % (n - 1) + 1);
        }
        let mut t = rng.random_range(1..=candidates);
        for &e in &excluded {
            if t >= e {
                t += 1;
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn targets_drawn(program: &Program, node: u32, avoid: Option<u32>) -> Vec<u32> {
        let mut rng = crate::GnpRng::seed_from_u64(7);
        let mut seen = vec![0u32; program.node_count() as usize];
        for _ in 0..2000 {
            seen[program.random_target(node, avoid, &mut rng) as usize] += 1;
        }
        (0..program.node_count())
            .filter(|&t| seen[t as usize] > 0)
            .collect()
    }

    #[test]
    fn random_target_reaches_every_valid_node_and_nothing_else() {
        let config = crate::ProgramConfig {
            judgment_nodes: 2,
            processing_nodes: 2,
            subnodes: crate::Subnodes::Fixed(2),
        };
        let range = crate::ParamRange { min: 0, max: 3 };
        let library = Library::new(vec![range], vec![range], 2).unwrap();
        let mut rng = crate::GnpRng::seed_from_u64(1);
        let program = Program::random(&config, &library, &mut rng);
        // The start node may move to any of 1..=4 but its current target.
        assert_eq!(targets_drawn(&program, 0, Some(2)), vec![1, 3, 4]);
        assert_eq!(targets_drawn(&program, 0, Some(1)), vec![2, 3, 4]);
        assert_eq!(targets_drawn(&program, 0, None), vec![1, 2, 3, 4]);
        // An ordinary node never targets itself, the start node, or its current target.
        assert_eq!(targets_drawn(&program, 3, Some(1)), vec![2, 4]);
        assert_eq!(targets_drawn(&program, 1, None), vec![2, 3, 4]);
    }
}
