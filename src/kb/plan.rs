//! Symbolic planning over the state machine (the paper's "A* or dynamic programming"): the shortest
//! operator sequence from a node to a goal node, honouring alternatives ("a or b", both orders) and
//! repetition (edges that rebind a variable are taken once per further object).

use super::KnowledgeBase;
use std::collections::VecDeque;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlanStep {
    /// The node the step starts in.
    pub node: usize,
    /// The edge taken.
    pub edge: usize,
}

/// A path through the machine ending in a goal node.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    pub steps: Vec<PlanStep>,
    pub goal: usize,
}

impl Plan {
    /// `goto(k) → pickup(k) → …`.
    pub fn operators(&self, kb: &KnowledgeBase) -> Vec<String> {
        self.steps
            .iter()
            .map(|s| kb.edges[s.edge].label())
            .collect()
    }
    /// `start -goto(k)-> at-key -pickup(k)-> has-key …`.
    pub fn describe(&self, kb: &KnowledgeBase) -> String {
        let mut s = String::new();
        for st in &self.steps {
            s += &format!(
                "{} -{}-> ",
                kb.nodes[st.node].name,
                kb.edges[st.edge].label()
            );
        }
        s + &kb.nodes[self.goal].name
    }
}

impl KnowledgeBase {
    /// The shortest plan from `from` with the repetition done `repeat` times in all (1 = no loop
    /// back; 0 = as often as it takes: a rebinding edge counts as any other, what acting wants,
    /// where the node the agent perceives says how many objects are left). Ties go to the edge
    /// written first. `None` if no goal is reachable.
    pub fn plan(&self, from: usize, repeat: usize) -> Option<Plan> {
        let loops = self.edges.iter().any(|e| !e.rebind.is_empty());
        let free = repeat == 0;
        let need = if loops && !free { repeat - 1 } else { 0 };
        let n = self.nodes.len();
        let id = |node: usize, taken: usize| taken * n + node;
        let mut parent: Vec<Option<(usize, usize)>> = vec![None; n * (need + 1)];
        let mut seen = vec![false; n * (need + 1)];
        let mut q = VecDeque::new();
        seen[id(from, 0)] = true;
        q.push_back((from, 0usize));
        while let Some((node, taken)) = q.pop_front() {
            if self.is_goal(node) && taken == need {
                let mut steps = Vec::new();
                let mut cur = id(node, taken);
                while let Some((prev, edge)) = parent[cur] {
                    steps.push(PlanStep {
                        node: prev % n,
                        edge,
                    });
                    cur = prev;
                }
                steps.reverse();
                return Some(Plan { steps, goal: node });
            }
            for e in self.out_edges(node) {
                let t = if free {
                    0
                } else {
                    taken + usize::from(!self.edges[e].rebind.is_empty())
                };
                if t > need {
                    continue;
                }
                let next = self.edge_target(e);
                if !seen[id(next, t)] {
                    seen[id(next, t)] = true;
                    parent[id(next, t)] = Some((id(node, taken), e));
                    q.push_back((next, t));
                }
            }
        }
        None
    }

    /// The shortest plan of at least one step from `from`: the way on from a goal node while the
    /// episode goes on (a KB with several goals, whose mission wants another one). Ties go to the
    /// edge written first. `None` if no goal lies beyond.
    pub fn plan_onward(&self, from: usize, repeat: usize) -> Option<Plan> {
        self.out_edges(from)
            .into_iter()
            .filter_map(|e| {
                let rest = self.plan(self.edge_target(e), repeat)?;
                let mut steps = vec![PlanStep {
                    node: from,
                    edge: e,
                }];
                steps.extend(rest.steps);
                Some(Plan {
                    steps,
                    goal: rest.goal,
                })
            })
            .min_by_key(|p| p.steps.len())
    }

    /// Every plan from `from` that visits no node twice, depth first in file order: the
    /// alternatives an "or" or "both orders" structure allows.
    pub fn all_plans(&self, from: usize) -> Vec<Plan> {
        let mut out = Vec::new();
        let mut path = Vec::new();
        let mut on_path = vec![false; self.nodes.len()];
        self.dfs(from, &mut path, &mut on_path, &mut out);
        out
    }

    fn dfs(
        &self,
        node: usize,
        path: &mut Vec<PlanStep>,
        on_path: &mut [bool],
        out: &mut Vec<Plan>,
    ) {
        if self.is_goal(node) {
            out.push(Plan {
                steps: path.clone(),
                goal: node,
            });
        }
        on_path[node] = true;
        for e in self.out_edges(node) {
            let next = self.edge_target(e);
            if !on_path[next] {
                path.push(PlanStep { node, edge: e });
                self.dfs(next, path, on_path, out);
                path.pop();
            }
        }
        on_path[node] = false;
    }
}
