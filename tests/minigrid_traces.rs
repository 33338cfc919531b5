//! The `minigrid` rule set reproduces every step of 200 traces recorded with Python MiniGrid 3.3.0
//! (`tests/fixtures/minigrid/README.md`): pose, direction, carried object, reward, termination,
//! truncation and every changed cell.

use abil::babyai::level::Level;
use abil::babyai::{Action, RuleSet};
use serde::Deserialize;

#[derive(Deserialize)]
struct Step {
    agent_pos: [i32; 2],
    agent_dir: u8,
    carrying: Option<[u8; 3]>,
    reward: f64,
    terminated: bool,
    truncated: bool,
    changed: Vec<[u8; 5]>,
}

#[derive(Deserialize)]
struct Trace {
    env_id: String,
    seed: u64,
    actions: Vec<u8>,
    steps: Vec<Step>,
}

#[test]
fn minigrid_rules_reproduce_every_step_of_the_recorded_traces() {
    let text = include_str!("fixtures/minigrid/traces-visible.jsonl");
    let mut traces = 0;
    let mut steps = 0;
    for (line_no, line) in text.lines().enumerate() {
        let trace: Trace = serde_json::from_str(line).unwrap();
        let level =
            Level::from_json(line, &format!("traces-visible.jsonl:{}", line_no + 1)).unwrap();
        let mut world = level.to_world(RuleSet::Minigrid, "trace").unwrap();
        let mut prev = world.encode();
        assert_eq!(trace.actions.len(), trace.steps.len());
        for (t, (&id, want)) in trace.actions.iter().zip(&trace.steps).enumerate() {
            let ctx = format!(
                "{} seed {} step {t} (action {id})",
                trace.env_id, trace.seed
            );
            let action = Action::from_minigrid_id(id).unwrap();
            let out = world.step(action);
            assert_eq!(
                [world.agent_pos.x, world.agent_pos.y],
                want.agent_pos,
                "{ctx}: agent_pos"
            );
            assert_eq!(world.agent_dir.0, want.agent_dir, "{ctx}: agent_dir");
            assert_eq!(
                world.carrying.map(|c| c.encode()),
                want.carrying,
                "{ctx}: carrying"
            );
            // The fixture stores rewards rounded to a few decimals (0.397 for 1 - 0.9 * 67/100).
            assert!(
                (out.reward - want.reward).abs() < 1e-9,
                "{ctx}: reward {} != {}",
                out.reward,
                want.reward
            );
            assert_eq!(out.terminated, want.terminated, "{ctx}: terminated");
            assert_eq!(out.truncated, want.truncated, "{ctx}: truncated");
            let now = world.encode();
            let mut changed = Vec::new();
            for x in 0..world.width as usize {
                for y in 0..world.height as usize {
                    if prev[x][y] != now[x][y] {
                        changed.push([x as u8, y as u8, now[x][y][0], now[x][y][1], now[x][y][2]]);
                    }
                }
            }
            let mut expected = want.changed.clone();
            expected.sort();
            changed.sort();
            assert_eq!(changed, expected, "{ctx}: changed cells");
            prev = now;
            steps += 1;
        }
        traces += 1;
    }
    assert_eq!(traces, 200);
    assert!(steps > 1000, "only {steps} steps checked");
}

#[test]
fn abil_rules_differ_from_minigrid_on_the_traces_that_walk_through_doors_or_over_keys() {
    // A guard that the rule switch matters: some trace must diverge under the authors' rules.
    let text = include_str!("fixtures/minigrid/traces-visible.jsonl");
    let mut diverged = 0;
    for line in text.lines() {
        let trace: Trace = serde_json::from_str(line).unwrap();
        let level = Level::from_json(line, "trace").unwrap();
        let mut world = level.to_world(RuleSet::Abil, "trace").unwrap();
        for (&id, want) in trace.actions.iter().zip(&trace.steps) {
            world.step(Action::from_minigrid_id(id).unwrap());
            if [world.agent_pos.x, world.agent_pos.y] != want.agent_pos {
                diverged += 1;
                break;
            }
        }
    }
    assert!(diverged > 0);
}
