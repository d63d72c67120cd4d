//! The model data reader on mutated `data/gait2392_r.json`: an error, never a panic; every
//! model it accepts evaluates to finite outputs or an error.
use serde_json::Value;

use crate::support::common;
use crate::{no_panic, Rng, Tally};
use myofmu::model::Model;

/// A random node of the tree, reached by a random walk from the root (its path of keys).
fn pick_path(rng: &mut Rng, root: &Value) -> Vec<String> {
    let mut path = Vec::new();
    let mut v = root;
    loop {
        if rng.chance(0.15) {
            return path;
        }
        match v {
            Value::Object(o) if !o.is_empty() => {
                let (k, n) = o.iter().nth(rng.below(o.len())).unwrap();
                path.push(k.clone());
                v = n;
            }
            Value::Array(a) if !a.is_empty() => {
                let k = rng.below(a.len());
                path.push(k.to_string());
                v = &a[k];
            }
            _ => return path,
        }
    }
}

fn pick_node<'a>(rng: &mut Rng, root: &'a mut Value) -> (&'a mut Value, String) {
    let path = pick_path(rng, root);
    let pointer: String = path
        .iter()
        .map(|k| format!("/{}", k.replace('~', "~0").replace('/', "~1")))
        .collect();
    (
        root.pointer_mut(&pointer).expect("a path just walked"),
        pointer,
    )
}

/// Mutates one node; returns its JSON pointer and the new value (for the report).
fn mutate(rng: &mut Rng, v: &mut Value) -> String {
    let (node, at) = pick_node(rng, v);
    let numbers = [-1.0, 0.0, 1e300, -1e300, 1e-300, 12345.0, 0.5];
    match rng.below(7) {
        0 => *node = Value::Null,
        1 => *node = serde_json::json!(*rng.pick(&numbers)),
        2 => *node = Value::String("x".into()),
        3 => *node = Value::Array(vec![]),
        4 => {
            if let Value::Object(o) = node {
                if !o.is_empty() {
                    let k = o.keys().nth(rng.below(o.len())).unwrap().clone();
                    o.remove(&k);
                }
            }
        }
        5 => {
            if let Value::Array(a) = node {
                let n = rng.below(a.len() + 1);
                a.truncate(n);
            }
        }
        _ => {
            // An index far out of range, or a number's sign flipped.
            if let Some(x) = node.as_f64() {
                *node = if x.fract() == 0.0 && x >= 0.0 {
                    serde_json::json!(x as u64 + 1000)
                } else {
                    serde_json::json!(-x)
                };
            }
        }
    }
    let shown = node.to_string();
    format!("{at} = {}", &shown[..shown.len().min(60)])
}

#[test]
fn mutated_model_data_gives_errors_not_panics() {
    let text = std::fs::read_to_string(common::data("gait2392_r.json")).unwrap();
    let good: Value = serde_json::from_str(&text).unwrap();
    let mut rng = Rng::new(crate::seed() ^ 0x1507);
    let n = 300 * crate::scale();
    let mut tally = Tally::default();
    let t0 = std::time::Instant::now();
    for i in 0..n {
        let mut v = good.clone();
        let what: Vec<String> = (0..1 + rng.below(3))
            .map(|_| mutate(&mut rng, &mut v))
            .collect();
        let m = v.to_string();
        let read = no_panic("read", || Model::from_json(&m));
        tally.judge(&format!("mutation {i} ({})", what.join("; ")), read);
    }
    tally.report("model_json", "mutated model files", "read", t0);
}
