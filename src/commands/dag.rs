//! `pipeline dag`: the stage graph as Mermaid or Graphviz dot.

use crate::manifest::Plan;

pub fn dag(plan: &Plan, dot: bool) {
    let id = |i: usize| format!("s{i}");
    if dot {
        println!("digraph pipeline {{\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];");
        for &i in &plan.order {
            println!("  {} [label=\"{}\"];", id(i), plan.stages[i].name);
        }
        for &i in &plan.order {
            for (slot, ups) in &plan.stages[i].inputs {
                for &u in ups {
                    println!("  {} -> {} [label=\"{slot}\"];", id(u), id(i));
                }
            }
        }
        println!("}}");
    } else {
        println!("flowchart LR");
        for &i in &plan.order {
            println!("  {}[\"{}\"]", id(i), plan.stages[i].name);
        }
        for &i in &plan.order {
            for (slot, ups) in &plan.stages[i].inputs {
                for &u in ups {
                    println!("  {} -->|{slot}| {}", id(u), id(i));
                }
            }
        }
    }
}
