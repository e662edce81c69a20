//! What the replay page shows of the program itself: the node table (each subnode in the
//! task's words with its Q value) and the graph, [`gnp_graph`]'s drawing in which node `K` is
//! the group `id="node-K"` and the edge from node `A` to node `B` the group `id="edge-A-B"`, so
//! that the page can light the nodes and connections a step executes.

use super::{REWARD_DECIMALS, ReplayNode, ReplaySubnode, rounded};
use crate::error::Result;
use crate::wall::WallLabels;
use gnp::{NodeId, NodeKind, Program};
use gnp_graph::{Labels, View};

/// The node table of a wall-following program: judgment subnodes as `"sensor 3 ≥ 512"`,
/// processing ones as `"right wheel = 7"` / `"left wheel = -3"` ([`WallLabels`]), named
/// `J<node>` and `P<node>` by node number (`start` for node 0), with the program's Q values.
pub(crate) fn nodes_from_program(program: &Program) -> Vec<ReplayNode> {
    (0..program.node_count())
        .map(|i| {
            let node = NodeId(i);
            let kind = program.kind(node);
            let subnodes = match kind {
                NodeKind::Start => Vec::new(),
                _ => (0..program.subnodes())
                    .map(|p| {
                        let (f, a) = (program.function(node, p), program.param(node, p));
                        let label = match kind {
                            NodeKind::Judgment => WallLabels.judgment(f, a),
                            _ => WallLabels.processing(f, a),
                        };
                        ReplaySubnode {
                            label,
                            q: rounded(program.q(node, p), REWARD_DECIMALS),
                        }
                    })
                    .collect(),
            };
            ReplayNode {
                kind: kind.name().to_string(),
                name: node_name(kind, i),
                subnodes,
            }
        })
        .collect()
}

fn node_name(kind: NodeKind, i: u32) -> String {
    match kind {
        NodeKind::Start => "start".to_string(),
        NodeKind::Judgment => format!("J{i}"),
        NodeKind::Processing => format!("P{i}"),
    }
}

/// The program's graph for the page's graph slot: [`gnp_graph::svg`] in the task's words (each
/// node with its subnodes and Q values, connections labelled like `2A`), without counts. The
/// `xmlns` attribute is left out so that the page names no URL at all; HTML's parser puts an
/// inline `<svg>` in the SVG namespace by itself. Fails only for a program that was not
/// validated (a connection to a node it does not have).
pub fn program_graph_svg(program: &Program) -> Result<String> {
    let svg = gnp_graph::svg(&View::new(program, &WallLabels))?;
    Ok(svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1))
}
