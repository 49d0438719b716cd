//! The plan: what an architecture means, as plain data. It is the compiler's one output, the
//! runtime's one input and the one thing snapshot-tested. It knows nothing of pest or spans.

use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::EdgeRef;
use petgraph::Direction;
use serde::{Deserialize, Serialize};

/// The version of the plan layout, bumped on any change a consumer could notice.
pub const PLAN_FORMAT_VERSION: u32 = 1;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub format_version: u32,
    pub architecture: String,
    pub robot: String,
    /// Action names in the robot's order; predicates and policies refer to them by index.
    pub actions: Vec<String>,
    pub forward_action: usize,
    /// Raw state bit names in the robot's order; sensor predicates refer to them by index.
    pub state_bits: Vec<String>,
    pub behaviors: Vec<BehaviorPlan>,
    pub wiring: Wiring,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BehaviorPlan {
    pub name: String,
    /// When the behavior wants control (subsumption only; `true` under an FSM).
    pub applicable: Predicate,
    /// `applicable` as the file writes it, with its `let` names (`always` when not written).
    #[serde(default)]
    pub applicable_written: String,
    /// Steps the behavior keeps control after `applicable` stops holding, or, under an FSM,
    /// the counter it starts with on entry.
    pub history: u32,
    /// Moves without an unblocked `forward` after which the robot makes one random move.
    pub stall_limit: Option<u32>,
    /// Reward cases, first match wins; the last one always holds (`otherwise`). Empty only for
    /// a fixed policy with no reward list, which is then not measured for reward.
    pub reward: Vec<RewardCase>,
    pub control: Control,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RewardCase {
    pub reward: f64,
    pub when: Predicate,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Control {
    Learned(LearnerSettings),
    /// A uniformly random action every step.
    RandomPolicy,
    /// Fixed rules, first match wins; the last one always holds.
    RulePolicy(Vec<PolicyRule>),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyRule {
    pub action: usize,
    pub when: Predicate,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerSettings {
    pub method: Method,
    pub beta: f64,
    pub gamma: f64,
    pub explore: f64,
    pub generalize: Generalize,
    pub backup: u32,
    pub table: TableStorage,
    /// Which similar states an update spreads to.
    pub spread: Spread,
    /// Whose earlier moves an update's reward percolates to.
    pub percolate: Percolate,
    /// How the greedy choice breaks a tie between equal values.
    pub ties: Ties,
}

impl Default for LearnerSettings {
    /// The defaults of a `learner` field that no block sets.
    fn default() -> LearnerSettings {
        LearnerSettings {
            method: Method::Q,
            // chosen: neither paper gives the rates, both in (0, 1). The learning rate is the
            // middle of its range, and the discount keeps a
            // reward five moves ahead (the depth of [M97]'s "five levels of recursion") at 0.59
            // of its value, so percolation's reach and the discount's agree.
            beta: 0.5,
            gamma: 0.9,
            // [M97]'s learner picks the greedy action ("if every value in the row is 0 ... pick
            // forward"); [MC91]'s random 10% is set in its own architectures.
            explore: 0.0,
            generalize: Generalize::None,
            // Off unless an architecture asks for it ([M97]'s architectures set `backup = 5`).
            backup: 0,
            table: TableStorage::Dense,
            // chosen: [M97] updates "the other sensor states in the same table" whose bits differ
            // by k or less, its tables being B+ trees that hold only states written so far. A
            // check, not the reason: its entries per state reached never exceed about 4, which
            // only this reading gives.
            spread: Spread::Existing,
            // chosen: [M97] "percolation of reward values back in time, five levels of recursion"
            // is a recursion over one learning table's earlier state-action pairs, and each
            // behavior has its own table: the previous (up to) five moves of the same behavior.
            // Reaching other behaviors' tables (Section 7's "past actions ... summarily
            // punished") is the reading `percolate-across` (the error) or `percolate-reward`.
            percolate: Percolate::Own,
            // chosen: the one tie rule either paper states is [M97]'s, "forward" on a row never
            // seen; [MC91] states none, and a plain argmax over its action list (forward first)
            // gives the same. Random among the tied actions is the reading `ties-random`.
            ties: Ties::Forward,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Method {
    Q,
    Clustering { epsilon: f64, delta: f64, rho: f64 },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Generalize {
    None,
    Hamming { radius: u32 },
    WeightedHamming { radius: u32, bump: u32, stuck: u32, near: u32, other: u32 },
}

/// Where structural generalisation sends an update. [M97] keeps tables as B+ trees that grow a
/// leaf when a state is first updated; whether spreading creates leaves is not said, so both
/// readings are offered: `All` neighbours (the literal one), or only `Existing` states, those
/// already updated in their own right.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Spread {
    All,
    Existing,
}

/// Where reward percolation (`backup = d`) reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Percolate {
    /// The behavior's own previous `d` moves are replayed, newest first, as one-step updates
    /// with their own rewards, whenever they were made (other behaviors' moves in between do not
    /// cut the chain).
    Own,
    /// The update's temporal-difference error reaches the robot's previous `d` moves, whichever
    /// behavior made them, discounted by gamma per move, in the maker's table: [M97] Section 7
    /// has "the past actions ... summarily punished" after another behavior takes over.
    Across,
    /// The reward itself (not the error) reaches the robot's previous `d` moves, whichever
    /// behavior made them, discounted by gamma per move, added to the maker's value: the
    /// additive reading of "summarily punished", where a later -3 is charged to every move that
    /// led there however well it was already predicted.
    Reward,
}

/// How the greedy action is chosen among equal values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Ties {
    /// The first largest value in the robot profile's action order, and the forward action on
    /// a row that is all zero ([M97]).
    Forward,
    /// Uniformly at random among the largest values (all actions on a row that is all zero),
    /// from the agent's stream of draws.
    Random,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TableStorage {
    Dense,
    Sparse,
}

/// Which percept a sensor test reads: the state after the latest move (`Now`) or the one
/// before it (`Before`, written `prev.` in the language).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Moment {
    Now,
    Before,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BitTest {
    AnyOn,
    AllOn,
}

/// A truth value over the latest transition (state before, action, state after).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Predicate {
    Const(bool),
    Sensor {
        test: BitTest,
        moment: Moment,
        bits: Vec<usize>,
    },
    /// The latest action is one of these.
    Action {
        actions: Vec<usize>,
    },
    Not(Box<Predicate>),
    And(Vec<Predicate>),
    Or(Vec<Predicate>),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Wiring {
    Subsumption(SubsumptionNetwork),
    Fsm(StateMachine),
}

/// Suppressor wiring: behaviors, one node per suppressor, and the motor output.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SubsumptionNetwork {
    pub graph: DiGraph<SubsumptionNode, SuppressorInput>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SubsumptionNode {
    Behavior(usize),
    Suppressor,
    Motor,
}

/// How a command enters a node: from above (it overrides), from the side (it is overridden),
/// or as the only input of the motor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SuppressorInput {
    Top,
    Side,
    Output,
}

impl SubsumptionNetwork {
    /// Behaviors from the highest priority to the lowest, read off the graph by walking back
    /// from the motor: at each suppressor, the top input outranks everything on the side.
    pub fn priority(&self) -> Vec<usize> {
        let mut order = Vec::new();
        let Some(motor) = self.graph.node_indices().find(|node| self.graph[*node] == SubsumptionNode::Motor) else {
            return order;
        };
        let mut current = self.graph.edges_directed(motor, Direction::Incoming).next().map(|edge| edge.source());
        while let Some(node) = current {
            match self.graph[node] {
                SubsumptionNode::Behavior(behavior) => {
                    order.push(behavior);
                    current = None;
                }
                SubsumptionNode::Suppressor => {
                    let input = |kind: SuppressorInput| {
                        self.graph
                            .edges_directed(node, Direction::Incoming)
                            .find(|edge| *edge.weight() == kind)
                            .map(|edge| edge.source())
                    };
                    if let Some(top) = input(SuppressorInput::Top) {
                        if let SubsumptionNode::Behavior(behavior) = self.graph[top] {
                            order.push(behavior);
                        }
                    }
                    current = input(SuppressorInput::Side);
                }
                SubsumptionNode::Motor => current = None,
            }
        }
        order
    }
}

impl PartialEq for SubsumptionNetwork {
    fn eq(&self, other: &SubsumptionNetwork) -> bool {
        graphs_equal(&self.graph, &other.graph)
    }
}

/// A finite-state machine: one node per behavior, one for `from any`, one edge per rule.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StateMachine {
    pub start: usize,
    pub graph: DiGraph<FsmNode, Transition>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FsmNode {
    /// The source of `from any` rules, tried before the current state's own.
    AnyState,
    Behavior(usize),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// The rule's place in the file; lower is tried first within its block.
    pub order: usize,
    pub guard: Guard,
    /// The guard as the file writes it, with its `let` names, for labels (`guard` is what runs).
    #[serde(default)]
    pub written: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Guard {
    When(Predicate),
    /// Fires when the state's history counter has run down to zero.
    Expired,
}

impl StateMachine {
    pub fn node_of(&self, fsm_node: FsmNode) -> Option<NodeIndex> {
        self.graph.node_indices().find(|node| self.graph[*node] == fsm_node)
    }

    /// The rules tried when `state` is active, in order: `from any` first, then the state's own,
    /// each block in file order. Each entry is (guard, target behavior).
    pub fn rules_for(&self, state: usize) -> Vec<(Guard, usize)> {
        self.described_rules_for(state).into_iter().map(|(_, transition, target)| (transition.guard, target)).collect()
    }

    /// The rules tried in `state`, in order, each with the state it is written under: `None`
    /// for a `from any` rule.
    pub fn described_rules_for(&self, state: usize) -> Vec<(Option<usize>, Transition, usize)> {
        let mut rules = Vec::new();
        for source in [FsmNode::AnyState, FsmNode::Behavior(state)] {
            rules.extend(self.rules_written_under(source));
        }
        rules
    }

    /// Every rule once: `from any` first, then each state's, in file order within each.
    pub fn described_rules(&self) -> Vec<(Option<usize>, Transition, usize)> {
        let mut sources = vec![FsmNode::AnyState];
        let mut states: Vec<usize> = self
            .graph
            .node_weights()
            .filter_map(|node| match node {
                FsmNode::Behavior(state) => Some(*state),
                FsmNode::AnyState => None,
            })
            .collect();
        states.sort_unstable();
        sources.extend(states.into_iter().map(FsmNode::Behavior));
        sources.into_iter().flat_map(|source| self.rules_written_under(source)).collect()
    }

    fn rules_written_under(&self, source: FsmNode) -> Vec<(Option<usize>, Transition, usize)> {
        let from = match source {
            FsmNode::AnyState => None,
            FsmNode::Behavior(state) => Some(state),
        };
        let Some(node) = self.node_of(source) else { return Vec::new() };
        let mut edges: Vec<_> = self.graph.edges_directed(node, Direction::Outgoing).collect();
        edges.sort_by_key(|edge| edge.weight().order);
        edges
            .into_iter()
            .filter_map(|edge| match self.graph[edge.target()] {
                FsmNode::Behavior(target) => Some((from, edge.weight().clone(), target)),
                FsmNode::AnyState => None,
            })
            .collect()
    }
}

impl PartialEq for StateMachine {
    fn eq(&self, other: &StateMachine) -> bool {
        self.start == other.start && graphs_equal(&self.graph, &other.graph)
    }
}

fn graphs_equal<N: PartialEq, E: PartialEq>(left: &DiGraph<N, E>, right: &DiGraph<N, E>) -> bool {
    left.node_weights().eq(right.node_weights())
        && left.raw_edges().len() == right.raw_edges().len()
        && left
            .raw_edges()
            .iter()
            .zip(right.raw_edges())
            .all(|(a, b)| a.source() == b.source() && a.target() == b.target() && a.weight == b.weight)
}

impl Plan {
    pub fn behavior_index(&self, name: &str) -> Option<usize> {
        self.behaviors.iter().position(|behavior| behavior.name == name)
    }
}
